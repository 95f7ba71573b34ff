#pragma once
// A simulation's figures as JSON: one object of `ofbtune simulate --json` (also the Python
// module's SimulationResult.to_dict()).
#include <nlohmann/json.hpp>

#include "ofbtune/simulation/simulator.h"

namespace ofbtune {

/// scenario, status, message, diverged, diverged_at_s (null if not), rms_tracking_deg,
/// rms_estimation_deg_per_s, rms_torque_Nm, peak_torque_Nm (null for a diverged or failed run:
/// the numbers before divergence would look good and mean nothing), integrator, step_s, steps,
/// rhs_evaluations, wall_time_s. No time series.
nlohmann::json SimulationSummaryJson(const SimulationSummary& summary);

}  // namespace ofbtune
