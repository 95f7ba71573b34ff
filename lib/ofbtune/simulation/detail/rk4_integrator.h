#pragma once
// Fixed-step classical RK4 for the closed loop, with the time-only terms computed once per
// distinct stage time (t, t + h/2, t + h) and the RMS samples taken from the step's cubic
// Hermite dense output (O(h^4), like RK4 itself). The step must not exceed the smallest positive
// delay, so t - tau(t) of every stage lies in the stored history.
#include <vector>

#include "ofbtune/simulation/detail/closed_loop.h"
#include "ofbtune/simulation/detail/integration_result.h"
#include "ofbtune/simulation/detail/run_monitor.h"
#include "ofbtune/simulation/detail/run_recorder.h"

namespace ofbtune {

/// One RK4 run over [0, duration_s] on the uniform grid h = duration_s / ceil(duration_s /
/// step_s), resumable: Advance(until_step) takes the steps up to that index and a later call
/// continues from the state it left, so a run advanced in pieces gives the same figures, bit for
/// bit, as one call to the end. The loop, history, recorder and monitor must outlive it and be
/// set up for the whole run.
class Rk4Integrator {
 public:
  /// Takes y(0), f(y(0)) (k1 of the first step) and pushes the history point at t = 0.
  Rk4Integrator(ClosedLoop& loop, double duration_s, double step_s, InputHistory& history, RunRecorder& recorder,
                RunMonitor& monitor);
  /// Takes steps until min(until_step, steps()) have been taken or the run stops (divergence,
  /// a joint limit, the cancel flag: result().status says which).
  void Advance(long until_step);
  long steps() const { return steps_; }   ///< of the whole run
  double step_s() const { return h_; }    ///< the uniform step h
  long taken() const { return result_.steps; }
  bool stopped() const { return result_.status != SimulationStatus::kCompleted; }
  const IntegrationResult& result() const { return result_; }

 private:
  bool Step();  // one step from taken() to taken() + 1; false when the run stops there

  ClosedLoop& loop_;
  InputHistory& history_;
  RunRecorder& recorder_;
  RunMonitor& monitor_;
  int m_, dense_;  // state size; the entries the samples read (q, qd, xhat, xhatdot, p, nu, U)
  long steps_;
  double h_;
  std::vector<double> y_, y_new_, stage_, k1_, k2_, k3_, k4_, y_sample_;  // k1_ = f(y_) (FSAL)
  TimeTerms t_mid_, t1_;
  LoopOutputs out_;
  WeightNorms norms_;
  IntegrationResult result_;
};

}  // namespace ofbtune
