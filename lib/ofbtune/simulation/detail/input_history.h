#pragma once
// The buffer of past applied torque tau_u(t) and of U(t) = int_0^t u (design.md §1), read at
// t - tau(t). Both are zero before t = 0. Between stored points the read is a cubic Lagrange
// interpolation through the four nearest stored points (error O(h^4), so it does not lower RK4's
// order); with fewer than four points stored it uses all of them.
#include <vector>

namespace ofbtune {

class InputHistory {
 public:
  /// n joints; reserve room for `expected_points` pushes.
  InputHistory(int n, long expected_points);
  void Clear();
  /// Appends the values at time t (t strictly greater than the last pushed time).
  void Push(double t, const double* torque, const double* U);
  /// torque(s) and U(s) (either may be null); zero for s < 0. s beyond the last time
  /// extrapolates from the last four points (callers keep s <= last_time()).
  void Read(double s, double* torque, double* U) const;
  double last_time() const { return times_.empty() ? -1.0 : times_.back(); }
  long size() const { return static_cast<long>(times_.size()); }

 private:
  int n_;
  std::vector<double> times_;
  std::vector<double> values_;  // per point: torque[n], U[n]
  mutable long hint_ = 0;       // last interval found (reads move forward in time)
  bool uniform_ = true;         // equal spacing so far: closed-form weights, O(1) lookup
  double spacing_ = 0.0;
};

}  // namespace ofbtune
