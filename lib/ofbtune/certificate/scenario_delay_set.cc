#include "ofbtune/certificate/scenario_delay_set.h"

#include "ofbtune/error.h"

namespace ofbtune {

DelaySet ScenarioDelaySet(const Scenario& s, bool curve, const std::string& where) {
  Require(s.has_delay_section, where + ": the scenario has no [delay.controller] section, so it sets no "
                                       "delay bounds to certify; give --delay-max-ms and --delay-rate-max");
  if (curve) return DelaySet::Curve(s.delay_controller, s.duration_s);
  const double phi1 = s.delay_controller.MaxValue(s.duration_s), phi2 = s.delay_controller.MaxAbsRate(s.duration_s);
  try {
    return DelaySet::Box(phi1, phi2);
  } catch (const InputError& e) {
    throw InputError(where + ": controller delay " + s.delay_controller.Describe() + ": " + e.what());
  }
}

}  // namespace ofbtune
