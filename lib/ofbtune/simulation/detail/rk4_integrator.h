#pragma once
// Fixed-step classical RK4 for the closed loop, with the time-only terms computed once per
// distinct stage time (t, t + h/2, t + h) and the RMS samples taken from the step's cubic
// Hermite dense output (O(h^4), like RK4 itself). The step must not exceed the smallest positive
// delay, so t - tau(t) of every stage lies in the stored history.
#include "ofbtune/simulation/detail/closed_loop.h"
#include "ofbtune/simulation/detail/integration_result.h"
#include "ofbtune/simulation/detail/run_monitor.h"
#include "ofbtune/simulation/detail/run_recorder.h"

namespace ofbtune {

IntegrationResult IntegrateRk4(ClosedLoop& loop, double duration_s, double step_s, InputHistory& history,
                               RunRecorder& recorder, RunMonitor& monitor);

}  // namespace ofbtune
