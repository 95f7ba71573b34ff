#include "ofbtune/simulation/detail/run_recorder.h"

#include <algorithm>
#include <cmath>

namespace ofbtune {

RunRecorder::RunRecorder(const ClosedLoop& loop, const Scenario& s, const SimulationOptions& options)
    : loop_(loop), rate_(s.sample_rate_hz), count_(static_cast<long>(std::floor(s.duration_s * s.sample_rate_hz + 1e-9))),
      record_(options.record_series || options.record_state), record_state_(options.record_state), n_(loop.n()), sum_e2_(n_), sum_est2_(n_), sum_torque2_(n_), peak_torque_(n_), peak_tracking_(n_),
      peak_tracking_from_s_(options.peak_tracking_from_s) {
  if (record_) series_.reserve(std::min(count_, 1000000L));  // a longer series grows as it goes
}

void RunRecorder::Record(const double* y, const InputHistory& history) {
  double t = next_time();
  TimeTerms& tt = tt_;
  loop_.ComputeOutputTimeTerms(t, history, &tt);
  LoopOutputs& out = out_;
  loop_.Outputs(y, tt, &out);
  const double* q = y + loop_.q_at();
  const double* qd = y + loop_.qd_at();
  const double* xhatdot = y + loop_.xhatdot_at();
  const bool settled = t >= peak_tracking_from_s_;
  for (int j = 0; j < n_; ++j) {
    double e = (q[j] - tt.x_d[j]) * kDegreesPerRadian;          // design.md §2 tracking, deg
    double est = (qd[j] - xhatdot[j]) * kDegreesPerRadian;      // design.md §2 estimation, deg/s
    sum_e2_[j] += e * e;
    sum_est2_[j] += est * est;
    sum_torque2_[j] += out.torque[j] * out.torque[j];
    peak_torque_[j] = std::max(peak_torque_[j], std::abs(out.torque[j]));
    if (settled) peak_tracking_[j] = std::max(peak_tracking_[j], std::abs(e));
  }
  ++taken_;
  if (record_) {
    TimeSeriesRow row;
    row.t = t;
    row.tau_c = tt.tau_c;
    row.tau_p = tt.tau_p;
    for (int j = 0; j < n_; ++j) {
      row.q.push_back(q[j]);
      row.x_d.push_back(tt.x_d[j]);
      row.xhat.push_back(y[loop_.xhat_at() + j]);
      row.xhatdot.push_back(xhatdot[j]);
      row.qdot.push_back(qd[j]);
      row.u.push_back(out.u[j]);
      row.torque.push_back(out.torque[j]);
    }
    if (record_state_) row.state.assign(y, y + loop_.U_at() + n_);
    series_.push_back(std::move(row));
  }
  ++next_;
}

void RunRecorder::Step(const double* y) {
  const int at[3] = {loop_.W_at(), loop_.V1_at(), loop_.V2_at()};
  const int size[3] = {(loop_.hidden() + 1) * n_, n_ * loop_.hidden(), n_ * loop_.hidden()};
  for (int b = 0; b < 3; ++b) {
    double norm2 = 0.0;
    for (int i = 0; i < size[b]; ++i) norm2 += y[at[b] + i] * y[at[b] + i];
    max_weight_norms_[b] = std::max(max_weight_norms_[b], std::sqrt(norm2));
  }
}

void RunRecorder::Step(const WeightNorms& norms) {
  const double norm2[3] = {norms.W, norms.V1, norms.V2};
  for (int b = 0; b < 3; ++b) max_weight_norms_[b] = std::max(max_weight_norms_[b], std::sqrt(norm2[b]));
}

void RunRecorder::Finish(SimulationSummary* s) {
  s->max_weight_norms = max_weight_norms_;
  double inv = taken_ > 0 ? 1.0 / taken_ : 0.0;
  s->rms_tracking_deg.assign(n_, 0.0);
  s->rms_estimation_deg_per_s.assign(n_, 0.0);
  s->rms_torque_Nm.assign(n_, 0.0);
  s->peak_torque_Nm = peak_torque_;
  s->peak_tracking_deg = peak_tracking_;
  for (int j = 0; j < n_; ++j) {
    s->rms_tracking_deg[j] = std::sqrt(sum_e2_[j] * inv);
    s->rms_estimation_deg_per_s[j] = std::sqrt(sum_est2_[j] * inv);
    s->rms_torque_Nm[j] = std::sqrt(sum_torque2_[j] * inv);
  }
  s->series = std::move(series_);
}

}  // namespace ofbtune
