#pragma once
// Control-affine second-order plants M(q) qdd + C(q, qd) qd + F qd + G(q) + tau_d(t) = tau,
// i.e. xdd = f(x, xd) + B(x) tau + d(t) with B = M^-1 (paper eq. (1) with the known inertia of
// Sec. VI). Raw arrays of length n (matrices n x n row-major) keep the right-hand side free of
// heap allocation.
#include <memory>

#include "ofbtune/model/scenario.h"

namespace ofbtune {

class Plant {
 public:
  virtual ~Plant() = default;
  virtual int dof() const = 0;
  /// M(q), n x n row-major.
  virtual void InertiaMatrix(const double* q, double* M) const = 0;
  /// out = M(q)^-1 v.
  virtual void SolveInertia(const double* q, const double* v, double* out) const = 0;
  /// qdd = M(q)^-1 (tau - C(q, qd) qd - F qd - G(q)); tau already includes -tau_d(t).
  virtual void Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const = 0;
  /// tau_d(t), the exogenous disturbance torque (enters with a minus sign).
  virtual void Disturbance(double t, double* tau_d) const = 0;
  /// Kinetic + potential energy (for conservation tests).
  virtual double Energy(const double* q, const double* qd) const = 0;
};

/// The plant of a PlantSpec: "two_link_arm" or "pendulum". Throws InputError for others.
std::unique_ptr<Plant> MakePlant(const PlantSpec& spec);
/// Degrees of freedom of a plant model name; throws InputError for an unknown model.
int PlantDof(const std::string& model);

}  // namespace ofbtune
