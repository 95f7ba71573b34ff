#pragma once
// SUNDIALS CVODE (6.4; BDF, Newton with a dense direct solver) for the closed loop, as the
// adaptive, error-controlled reference: one-step mode with max step <= the smallest delay (so
// t - tau(t) never reaches into the step being taken), the history pushed at each accepted step,
// stop times (and a restart) at the delay-induced breakpoints t - tau(t) = 0, their first two
// descendants, table-delay kinks and sensor sample instants. RMS samples come from CVodeGetDky.
// One CVODE instance (and SUNContext) per thread, created once and reused with CVodeReInit.
#include "ofbtune/simulation/detail/closed_loop.h"
#include "ofbtune/simulation/detail/integration_result.h"
#include "ofbtune/simulation/detail/run_monitor.h"
#include "ofbtune/simulation/detail/run_recorder.h"

namespace ofbtune {

IntegrationResult IntegrateCvode(ClosedLoop& loop, double duration_s, double max_step_s, double rtol, double atol,
                                 InputHistory& history, RunRecorder& recorder, RunMonitor& monitor);

/// The breakpoints of a run: times in (0, duration) where the delayed inputs or the sensor can
/// be non-smooth (sorted, unique).
std::vector<double> Breakpoints(const ClosedLoop& loop, double duration_s);

}  // namespace ofbtune
