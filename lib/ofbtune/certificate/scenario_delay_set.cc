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

}  // namespace ofbtune
