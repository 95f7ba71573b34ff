#include "ofbtune/model/trajectory.h"

#include <cmath>

namespace ofbtune {

Trajectory::Trajectory(const TrajectorySpec& s)
    : ramped_(s.kind == TrajectoryKind::kPaper), amplitude_(s.amplitude_rad), frequency_(s.frequency), ramp_(s.ramp) {}

void Trajectory::Evaluate(double t, double* x, double* xd, double* xdd) const {
  double w = frequency_, s = std::sin(w * t), c = std::cos(w * t);
  // Sec. VI: x_d = A sin(w t) g(t), g = 1 - exp(-r t^3) ("paper"), or g = 1 ("sinusoid")
  double g = 1.0, g1 = 0.0, g2 = 0.0;
  const double rt3 = ramp_ * t * t * t;
  if (ramped_ && rt3 < 50.0) {  // beyond, exp(-r t^3) < 2e-22: g = 1 exactly
    double ex = std::exp(-rt3);
    g = 1.0 - ex;
    g1 = 3.0 * ramp_ * t * t * ex;
    if (xdd) g2 = (6.0 * ramp_ * t - 9.0 * ramp_ * ramp_ * t * t * t * t) * ex;
  }
  for (size_t i = 0; i < amplitude_.size(); ++i) {
    double a = amplitude_[i];
    if (x) x[i] = a * s * g;
    if (xd) xd[i] = a * (w * c * g + s * g1);
    if (xdd) xdd[i] = a * (-w * w * s * g + 2.0 * w * c * g1 + s * g2);
  }
}

}  // namespace ofbtune
