#include "ofbtune/certificate/scenario_delay_set.h"

#include <optional>

#include "ofbtune/error.h"

namespace ofbtune {

DelaySet ScenarioDelaySet(const Scenario& s, bool curve, bool run_window_only, const std::string& where) {
  Require(s.has_delay_section, where + ": the scenario has no [delay.controller] section, so it sets no "
                                       "delay bounds to certify; give the delay flags instead");
  // The profile's whole range (design.md §3), or the run's window when asked for explicitly.
  const std::optional<double> window = run_window_only ? std::optional<double>(s.duration_s) : std::nullopt;
  try {
    return curve ? DelaySet::ProfileCurve(s.delay_controller, window) : DelaySet::ProfileBox(s.delay_controller, window);
  } catch (const InputError& e) {
    throw InputError(where + ": controller delay " + s.delay_controller.Describe() + ": " + e.what());
  }
}

namespace {
const char* const kUncertaintyNote =
    "the certificate does not cover the scenario's [uncertainty] plant samples (Theorem 1 is for the known M)";
}  // namespace

std::string CertificateScopeText(const Scenario* scenario, const std::string& source) {
  // Condition (21) has no n in it: the verdict is the same for any number of joints.
  std::string out = "condition (21) does not depend on the number of joints";
  if (scenario) out += " (n = " + std::to_string(scenario->dof()) + " in " + source + ")";
  out += "\n";
  if (scenario && scenario->uncertainty) out += std::string(kUncertaintyNote) + "\n";
  return out;
}

void AddCertificateScope(const Scenario* scenario, nlohmann::json* j) {
  (*j)["joints"] = scenario ? nlohmann::json(scenario->dof()) : nlohmann::json(nullptr);
  (*j)["depends_on_joints"] = false;
  if (scenario && scenario->uncertainty) (*j)["plant_uncertainty_note"] = kUncertaintyNote;
}

}  // namespace ofbtune
