#include "ofbtune/simulation/detail/rk4_integrator.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace ofbtune {

Rk4Integrator::Rk4Integrator(ClosedLoop& loop, double duration_s, double step_s, InputHistory& history,
                             RunRecorder& recorder, RunMonitor& monitor)
    : loop_(loop), history_(history), recorder_(recorder), monitor_(monitor), m_(loop.state_size()),
      dense_(loop.U_at() + loop.n()),
      steps_(std::max(1L, static_cast<long>(std::ceil(duration_s / step_s - 1e-9)))),
      h_(duration_s / steps_),  // uniform steps ending exactly at duration_s
      y_(m_), y_new_(m_), stage_(m_), k1_(m_), k2_(m_), k3_(m_), k4_(m_), y_sample_(m_) {
  loop_.InitialState(y_.data());
  TimeTerms t0;
  loop_.ComputeTimeTerms(0.0, history_, &t0);
  loop_.Derivative(y_.data(), t0, k1_.data(), &out_);  // k1 of the first step; later reused (FSAL)
  ++result_.rhs_evaluations;
  history_.Push(0.0, out_.torque.data(), y_.data() + loop_.U_at());
}

void Rk4Integrator::Advance(long until_step) {
  until_step = std::min(until_step, steps_);
  while (!stopped() && result_.steps < until_step && Step()) {
  }
}

bool Rk4Integrator::Step() {
  const double h = h_;
  const long i = result_.steps;
  const double t = i * h, t_end = (i + 1) * h;
  double* y = y_.data();
  double* y_new = y_new_.data();
  double* stage = stage_.data();
  double *k1 = k1_.data(), *k2 = k2_.data(), *k3 = k3_.data(), *k4 = k4_.data();
  loop_.ComputeTimeTerms(t + 0.5 * h, history_, &t_mid_);
  loop_.ComputeTimeTerms(t_end, history_, &t1_);
  // Stage weights are kept on the projection ball too (a no-op while the weights are inside
  // it), so that huge adaptation gains cannot throw a stage far outside the bounds of (8).
  // ClampWeights leaves the weight norms of the stage for the right-hand side.
  for (int j = 0; j < m_; ++j) stage[j] = y[j] + 0.5 * h * k1[j];
  loop_.ClampWeights(stage, &norms_);
  loop_.Derivative(stage, t_mid_, norms_, k2, &out_);
  for (int j = 0; j < m_; ++j) stage[j] = y[j] + 0.5 * h * k2[j];
  loop_.ClampWeights(stage, &norms_);
  loop_.Derivative(stage, t_mid_, norms_, k3, &out_);
  for (int j = 0; j < m_; ++j) stage[j] = y[j] + h * k3[j];
  loop_.ClampWeights(stage, &norms_);
  loop_.Derivative(stage, t1_, norms_, k4, &out_);
  for (int j = 0; j < m_; ++j) y_new[j] = y[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  loop_.ClampWeights(y_new, &norms_);
  recorder_.Step(norms_);
  result_.rhs_evaluations += 3;
  result_.steps = i + 1;
  if (!loop_.WithinBounds(y_new, norms_)) {
    result_.status = SimulationStatus::kDiverged;
    result_.diverged_at_s = t_end;
    result_.message = "state left the divergence bound or became non-finite at t = " + std::to_string(t_end) + " s";
    return false;
  }
  if (std::string why = loop_.JointLimitViolation(y_new, t_end); !why.empty()) {
    result_.status = SimulationStatus::kDiverged;
    result_.diverged_at_s = t_end;
    result_.message = why;
    return false;
  }
  // f(y_new) is k1 of the next step and the end slope of the dense output.
  loop_.Derivative(y_new, t1_, norms_, k4, &out_);
  ++result_.rhs_evaluations;
  history_.Push(t_end, out_.torque.data(), y_new + loop_.U_at());
  while (recorder_.pending() && recorder_.next_time() <= t_end + 1e-12) {
    // Cubic Hermite dense output on [t, t_end].
    double th = (recorder_.next_time() - t) / h, th2 = th * th, th3 = th2 * th;
    double h00 = 2 * th3 - 3 * th2 + 1, h10 = th3 - 2 * th2 + th, h01 = -2 * th3 + 3 * th2, h11 = th3 - th2;
    for (int j = 0; j < dense_; ++j) y_sample_[j] = h00 * y[j] + h10 * h * k1[j] + h01 * y_new[j] + h11 * h * k4[j];
    recorder_.Record(y_sample_.data(), history_);
  }
  std::swap(y_, y_new_);
  std::swap(k1_, k4_);
  if (monitor_.ShouldStop(t_end)) {
    result_.status = SimulationStatus::kInterrupted;
    result_.message = "interrupted at t = " + std::to_string(t_end) + " s";
    return false;
  }
  return true;
}

}  // namespace ofbtune
