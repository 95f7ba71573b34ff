// ofbverify check: certify one gain set over a delay box or a scenario's delay curve.
#include <cmath>
#include <iostream>

#include "bounds_file.h"
#include "commands.h"
#include "ofbtune/error.h"
#include "ofbtune/model/gains.h"
#include "ofbtune/ipopt/certifier.h"
#include "ofbtune/io/scenario_file.h"

namespace ofbverify {

using ofbtune::InputError;
using ofbtune::Require;

nlohmann::json JsonNumber(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

ofbtune::DelaySet ScenarioDelaySet(const std::string& scenario_file, bool curve, bool run_window_only) {
  const ofbtune::Scenario s = ofbtune::LoadScenarioFile(scenario_file);
  Require(s.has_delay_section, scenario_file + ": the scenario has no [delay.controller] section, so it sets no "
                                               "delay bounds to certify; give the delay flags instead");
  // The profile's whole range (design.md §3), or the run's window when asked for explicitly.
  const std::optional<double> window = run_window_only ? std::optional<double>(s.duration_s) : std::nullopt;
  try {
    return curve ? ofbtune::DelaySet::ProfileCurve(s.delay_controller, window)
                 : ofbtune::DelaySet::ProfileBox(s.delay_controller, window);
  } catch (const InputError& e) {
    throw InputError(scenario_file + ": controller delay " + s.delay_controller.Describe() + ": " + e.what());
  }
}

namespace {

ofbtune::DelaySet DelaySetFromArgs(const CheckArgs& a) {
  if (!a.scenario_file.empty()) {
    Require(!a.delay_max_ms && !a.delay_rate_max,
            "give either --scenario or --delay-max-ms with --delay-rate-max, not both");
    return ScenarioDelaySet(a.scenario_file, a.profile, a.run_window_only);
  }
  Require(!a.run_window_only, "--run-window-only needs --scenario (the window is the scenario's duration_s)");
  Require(!a.profile, "--profile needs --scenario (the delay curve comes from the scenario's controller delay)");
  Require(a.delay_max_ms && a.delay_rate_max,
          "give the delay set: --scenario S.toml, or both --delay-max-ms X and --delay-rate-max Y");
  Require(std::isfinite(*a.delay_max_ms) && *a.delay_max_ms >= 0.0,
          "--delay-max-ms = " + ofbtune::FormatNumber(*a.delay_max_ms) + " is not allowed: phi1 must be >= 0 ms");
  Require(std::isfinite(*a.delay_rate_max) && *a.delay_rate_max >= 0.0,
          "--delay-rate-max = " + ofbtune::FormatNumber(*a.delay_rate_max) + " is not allowed: phi2 must be >= 0");
  return ofbtune::DelaySet::Box(*a.delay_max_ms * 1e-3, *a.delay_rate_max);
}

nlohmann::json ActiveTerms(int mask) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 1; i <= 3; ++i)
    if (mask & (1 << (i - 1))) a.push_back(ofbtune::TermName(i));
  return a;
}

}  // namespace

int RunCheck(const CheckArgs& a) {
  const ofbtune::Gains gains = ofbtune::ReadGainsFile(a.gains_file);
  const ofbtune::DelaySet set = DelaySetFromArgs(a);
  std::optional<ofbtune::UltimateBoundInputs> bounds;
  if (!a.bounds_file.empty()) bounds = ReadBoundsFile(a.bounds_file);
  ofbtune::CertificateOptions options;
  options.omega_start = gains.omega;  // the gains file's omega, psi are the start (issue 3)
  options.psi_start = gains.psi;
  if (a.omega_fixed) options.omega_fixed = gains.omega;
  const ofbtune::CertificateSummary c = ofbtune::Certify(gains, set, options, bounds);

  if (a.json) {
    const auto& t = c.terms;
    const bool t3_finite = std::isfinite(t.T3);
    nlohmann::json j = {
        {"certified", c.certified()},
        {"status", ofbtune::StatusName(c.status)},
        {"reason", c.reason},
        {"margin", JsonNumber(c.margin)},
        {"terms", {JsonNumber(t.T1), JsonNumber(t.T2), JsonNumber(t.T3)}},
        {"rhs", JsonNumber(t.rhs)},
        {"zeta1", JsonNumber(t.zeta1)},
        {"zeta3", JsonNumber(t.zeta3)},
        {"omega", JsonNumber(c.omega)},
        {"omega_fixed", c.omega_fixed},
        {"psi", JsonNumber(c.psi)},
        {"worst_delay_s", {t.worst_T1.tau_s, nullptr, t3_finite ? nlohmann::json(t.worst_T3.tau_s) : nlohmann::json()}},
        {"worst_delay_rate", {t.worst_T1.rate, nullptr, t3_finite ? nlohmann::json(t.worst_T3.rate) : nlohmann::json()}},
        {"binding_term", ofbtune::TermName(t.binding_term)},
        {"active_terms", ActiveTerms(t.active_mask)},
        {"beta", JsonNumber(c.beta)},
        {"beta2", JsonNumber(c.beta2)},
        {"lambda", c.lambda ? JsonNumber(*c.lambda) : nlohmann::json()},
        {"ultimate_bound", c.ultimate_bound ? JsonNumber(*c.ultimate_bound) : nlohmann::json()},
        {"solver_status", c.solver_status},
        {"solver_iterations", c.iterations},
        {"fast_margin", JsonNumber(c.fast_margin)},
        {"solve_note", c.solve_note},
        {"gains_file", a.gains_file},
        {"delay_set",
         {{"kind", ofbtune::ToString(set.kind)},
          {"phi1_s", set.phi1_s},
          {"phi2", set.phi2},
          {"points", set.points.size()},
          {"source", ofbtune::SourceName(set.source)},
          {"window_s", set.source == ofbtune::DelaySet::Source::kRunWindow ? nlohmann::json(set.window_s)
                                                                            : nlohmann::json()},
          {"description", c.delay_set}}},
    };
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << c.FullReport();
  }
  if (c.status == ofbtune::CertificateSummary::Status::kSolverFailed) return kExitError;
  return c.certified() ? kExitCertified : kExitNotCertified;
}

}  // namespace ofbverify
