#include "ofbtune/simulation/detail/rk4_integrator.h"

#include <cmath>
#include <vector>

namespace ofbtune {

IntegrationResult IntegrateRk4(ClosedLoop& loop, double duration_s, double step_s, InputHistory& history,
                               RunRecorder& recorder, RunMonitor& monitor) {
  IntegrationResult result;
  const int m = loop.state_size();
  const int dense = loop.U_at() + loop.n();  // q, qd, xhat, xhatdot, p, nu, U: what samples read
  const long steps = std::max(1L, static_cast<long>(std::ceil(duration_s / step_s - 1e-9)));
  const double h = duration_s / steps;  // uniform steps ending exactly at duration_s
  std::vector<double> y(m), y_new(m), stage(m), k1(m), k2(m), k3(m), k4(m), y_sample(m);
  loop.InitialState(y.data());
  TimeTerms t0, t_mid, t1;
  LoopOutputs out;
  WeightNorms norms;
  loop.ComputeTimeTerms(0.0, history, &t0);
  loop.Derivative(y.data(), t0, k1.data(), &out);  // k1 of the first step; later reused (FSAL)
  ++result.rhs_evaluations;
  history.Push(0.0, out.torque.data(), y.data() + loop.U_at());
  for (long i = 0; i < steps; ++i) {
    const double t = i * h, t_end = (i + 1) * h;
    loop.ComputeTimeTerms(t + 0.5 * h, history, &t_mid);
    loop.ComputeTimeTerms(t_end, history, &t1);
    // Stage weights are kept on the projection ball too (a no-op while the weights are inside
    // it), so that huge adaptation gains cannot throw a stage far outside the bounds of (8).
    // ClampWeights leaves the weight norms of the stage for the right-hand side.
    for (int j = 0; j < m; ++j) stage[j] = y[j] + 0.5 * h * k1[j];
    loop.ClampWeights(stage.data(), &norms);
    loop.Derivative(stage.data(), t_mid, norms, k2.data(), &out);
    for (int j = 0; j < m; ++j) stage[j] = y[j] + 0.5 * h * k2[j];
    loop.ClampWeights(stage.data(), &norms);
    loop.Derivative(stage.data(), t_mid, norms, k3.data(), &out);
    for (int j = 0; j < m; ++j) stage[j] = y[j] + h * k3[j];
    loop.ClampWeights(stage.data(), &norms);
    loop.Derivative(stage.data(), t1, norms, k4.data(), &out);
    for (int j = 0; j < m; ++j) y_new[j] = y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    loop.ClampWeights(y_new.data(), &norms);
    recorder.Step(norms);
    result.rhs_evaluations += 3;
    result.steps = i + 1;
    if (!loop.WithinBounds(y_new.data(), norms)) {
      result.status = SimulationStatus::kDiverged;
      result.diverged_at_s = t_end;
      result.message = "state left the divergence bound or became non-finite at t = " + std::to_string(t_end) + " s";
      return result;
    }
    if (std::string why = loop.JointLimitViolation(y_new.data(), t_end); !why.empty()) {
      result.status = SimulationStatus::kDiverged;
      result.diverged_at_s = t_end;
      result.message = why;
      return result;
    }
    // f(y_new) is k1 of the next step and the end slope of the dense output.
    loop.Derivative(y_new.data(), t1, norms, k4.data(), &out);
    ++result.rhs_evaluations;
    history.Push(t_end, out.torque.data(), y_new.data() + loop.U_at());
    while (recorder.pending() && recorder.next_time() <= t_end + 1e-12) {
      // Cubic Hermite dense output on [t, t_end].
      double th = (recorder.next_time() - t) / h, th2 = th * th, th3 = th2 * th;
      double h00 = 2 * th3 - 3 * th2 + 1, h10 = th3 - 2 * th2 + th, h01 = -2 * th3 + 3 * th2, h11 = th3 - th2;
      for (int j = 0; j < dense; ++j)
        y_sample[j] = h00 * y[j] + h10 * h * k1[j] + h01 * y_new[j] + h11 * h * k4[j];
      recorder.Record(y_sample.data(), history);
    }
    std::swap(y, y_new);
    std::swap(k1, k4);
    if (monitor.ShouldStop(t_end)) {
      result.status = SimulationStatus::kInterrupted;
      result.message = "interrupted at t = " + std::to_string(t_end) + " s";
      return result;
    }
  }
  return result;
}

}  // namespace ofbtune
