#pragma once
// A one-link pendulum: m l^2 qdd + b qd + m g l sin q + tau_d = tau — a second model so that the
// Plant interface is really general (n = 1, gravity, no Coriolis).
#include "ofbtune/model/plant.h"

namespace ofbtune {

/// The registry entry "pendulum": parameters mass (kg), length (m), gravity (m/s^2), friction
/// (b, N m s), disturbance_amplitude (N m), disturbance_frequency (rad/s).
PlantModel PendulumModel();

class Pendulum final : public Plant {
 public:
  /// `resolved`: the parameters of PendulumModel(), validated.
  explicit Pendulum(const PlantParameters& resolved);
  int dof() const override { return 1; }
  void InertiaMatrix(const double* q, double* M) const override;
  void SolveInertia(const double* q, const double* v, double* out) const override;
  void Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const override;
  void Disturbance(double t, double* tau_d) const override;
  double Energy(const double* q, const double* qd) const override;

 private:
  double inertia_, friction_, mgl_, d_, dfreq_;
};

}  // namespace ofbtune
