#pragma once
// Desired trajectory x_d(t) and its first two derivatives.
#include "ofbtune/model/scenario.h"

namespace ofbtune {

class Trajectory {
 public:
  explicit Trajectory(const TrajectorySpec& spec);
  int dof() const { return static_cast<int>(amplitude_.size()); }
  /// x_d, xd_d, xdd_d at t (arrays of length n; any pointer may be null).
  void Evaluate(double t, double* x_d, double* xd_d, double* xdd_d) const;

 private:
  bool ramped_;
  std::vector<double> amplitude_;
  double frequency_, ramp_;
};

}  // namespace ofbtune
