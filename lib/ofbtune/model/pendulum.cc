#include "ofbtune/model/pendulum.h"

#include <cmath>

namespace ofbtune {

Pendulum::Pendulum(const PlantSpec& s)
    : inertia_(s.mass * s.length * s.length), friction_(s.friction[0]), mgl_(s.mass * s.gravity * s.length),
      d_(s.disturbance_amplitude[0]), dfreq_(s.disturbance_frequency) {}

void Pendulum::InertiaMatrix(const double*, double* M) const { M[0] = inertia_; }
void Pendulum::SolveInertia(const double*, const double* v, double* out) const { out[0] = v[0] / inertia_; }
void Pendulum::Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const {
  qdd[0] = (tau[0] - friction_ * qd[0] - mgl_ * std::sin(q[0])) / inertia_;
}
void Pendulum::Disturbance(double t, double* tau_d) const { tau_d[0] = d_ * std::sin(dfreq_ * t); }
double Pendulum::Energy(const double* q, const double* qd) const {
  return 0.5 * inertia_ * qd[0] * qd[0] + mgl_ * (1.0 - std::cos(q[0]));
}

}  // namespace ofbtune
