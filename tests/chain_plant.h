#pragma once
// A test plant of 1..kMaxDof joints for the n-joint tests: a chain of pendulums coupled through a
// constant inertia matrix M = diag(I_j) + c (ones - identity), I_j = 1 + 0.1 j kg m^2, c = 0.05,
// so that C(q, qd) = 0 (M is constant) and M is SPD (diagonally dominant up to 8 joints):
//   M qdd + b qd + m_j g l sin q_j + tau_d = tau,  m_j g l = 2 (1 + 0.1 j) N m.
// Registered as "test_chain<n>". Its perturb hook takes mass_scale (on I_j and the gravity term)
// and friction_scale per joint; a payload or inertia_scale is refused.
#include <cmath>
#include <memory>
#include <string>

#include "ofbtune/error.h"
#include "ofbtune/model/detail/cholesky.h"
#include "ofbtune/model/plant.h"

namespace ofbtune::testing {

class ChainPlant final : public Plant {
 public:
  ChainPlant(int n, const PlantParameters& r) : n_(n) {
    for (int j = 0; j < n; ++j) {
      const double mass = r.at("mass_scale")[j];
      diagonal_[j] = mass * (1.0 + 0.1 * j);
      gravity_[j] = mass * r.at("gravity")[0] / 9.81 * 2.0 * (1.0 + 0.1 * j);
      friction_[j] = r.at("friction")[j];
      disturbance_[j] = r.at("disturbance_amplitude")[j];
    }
  }
  int dof() const override { return n_; }
  void InertiaMatrix(const double*, double* M) const override {
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j) M[i * n_ + j] = i == j ? diagonal_[i] : kCoupling;
  }
  void SolveInertia(const double* q, const double* v, double* out) const override {
    double M[kMaxJoints * kMaxJoints], L[kMaxJoints * kMaxJoints];
    InertiaMatrix(q, M);
    CholeskyFactor(M, n_, L);
    for (int j = 0; j < n_; ++j) out[j] = v[j];
    CholeskySolve(L, n_, out);
  }
  void Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const override {
    double rhs[kMaxJoints];
    for (int j = 0; j < n_; ++j) rhs[j] = tau[j] - friction_[j] * qd[j] - gravity_[j] * std::sin(q[j]);
    SolveInertia(q, rhs, qdd);
  }
  void Disturbance(double t, double* tau_d) const override {
    for (int j = 0; j < n_; ++j) tau_d[j] = disturbance_[j] * std::sin(0.25 * t);
  }
  double Energy(const double* q, const double* qd) const override {
    double M[kMaxJoints * kMaxJoints], e = 0.0;
    InertiaMatrix(q, M);
    for (int i = 0; i < n_; ++i) {
      for (int j = 0; j < n_; ++j) e += 0.5 * qd[i] * M[i * n_ + j] * qd[j];
      e += gravity_[i] * (1.0 - std::cos(q[i]));
    }
    return e;
  }

 private:
  static constexpr int kMaxJoints = 8;
  static constexpr double kCoupling = 0.05;
  int n_;
  double diagonal_[kMaxJoints], gravity_[kMaxJoints], friction_[kMaxJoints], disturbance_[kMaxJoints];
};

/// The registry entry "test_chain<n>".
inline PlantModel ChainPlantModel(int n) {
  PlantModel m;
  m.name = "test_chain" + std::to_string(n);
  m.dof = n;
  const std::vector<double> zeros(n, 0.0);
  m.parameters = {{"friction", std::vector<double>(n, 0.5), false},
                  {"gravity", {9.81}, true},
                  {"mass_scale", std::vector<double>(n, 1.0), false},
                  {"disturbance_amplitude", zeros, false}};
  m.validate = [n](const PlantParameters& r, const std::string& where) {
    RequirePlantValues(r, "friction", n, 0.0, false, where);
    RequirePlantValues(r, "mass_scale", n, 0.0, true, where);
    RequirePlantValues(r, "disturbance_amplitude", n, -INFINITY, false, where);
  };
  m.make = [n](const PlantParameters& r) { return std::make_unique<ChainPlant>(n, r); };
  m.perturb = [n](const PlantParameters& nominal, const PlantPerturbation& d, const std::string& where) {
    Require(d.payload_mass_kg == 0.0, where + "payload_mass_kg: the test chain has no tip frame");
    Require(d.inertia_scale.empty(), where + "inertia_scale: the test chain's links are point masses");
    PlantParameters r = nominal;
    for (int j = 0; j < n; ++j) {
      r.at("mass_scale")[j] *= ScaleFactor(d.mass_scale, j, n, "mass_scale", where);
      r.at("friction")[j] *= ScaleFactor(d.friction_scale, j, n, "friction_scale", where);
    }
    return r;
  };
  return m;
}

/// Registers test_chain3 and test_chain7 once per process.
inline void RegisterChainPlants() {
  static const bool done = [] {
    RegisterPlant(ChainPlantModel(3));
    RegisterPlant(ChainPlantModel(7));
    return true;
  }();
  (void)done;
}

}  // namespace ofbtune::testing
