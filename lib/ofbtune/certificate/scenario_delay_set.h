#pragma once
// The delay set a scenario stands for in a certificate (`ofbverify check --scenario`, the Python
// module's certify(scenario=...)): the box of its controller delay over the run, or its curve.
#include <string>

#include "ofbtune/certificate/certificate.h"
#include "ofbtune/model/scenario.h"

namespace ofbtune {

/// Box {0 <= tau <= phi1, |tau_dot| <= phi2} with phi1 = max tau_c, phi2 = max |d tau_c/dt| over
/// the run, or (curve) the pairs (tau_c(t), d tau_c/dt(t)) of DelaySet::Curve. Throws InputError
/// naming `where` if the scenario has no [delay.controller] section or the delay breaks
/// Assumption 3.
DelaySet ScenarioDelaySet(const Scenario& scenario, bool curve, const std::string& where);

}  // namespace ofbtune
