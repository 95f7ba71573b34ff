#pragma once
// A one-link pendulum: m l^2 qdd + b qd + m g l sin q + tau_d = tau — a second model so that the
// Plant interface is really general (n = 1, gravity, no Coriolis) — with an optional payload point
// mass (plant uncertainty).
#include "ofbtune/model/plant.h"

namespace ofbtune {

/// The registry entry "pendulum": parameters mass (kg), length (m), gravity (m/s^2), friction
/// (b, N m s), disturbance_amplitude (N m), disturbance_frequency (rad/s), payload_mass (kg, a
/// point mass besides the tip's, default 0) and payload_offset ([along, across] the link from
/// the tip, m).
PlantModel PendulumModel();
/// Its perturb hook: mass_scale (the tip mass), friction_scale, a payload with its offset along
/// and across the link; inertia_scale other than 1 is an InputError (a point mass has none).
PlantParameters PerturbPendulum(const PlantParameters& nominal, const PlantPerturbation& perturbation,
                                const std::string& where);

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
  double inertia_, friction_, mgl_, mgc_, d_, dfreq_;
};

}  // namespace ofbtune
