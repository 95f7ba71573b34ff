#pragma once
// A user-defined plant for the tests of the plant registry (tests/model) and of the scenario
// reader's handling of registered models (tests/io): m qdd + s q = tau, one joint.
#include <memory>
#include <string>

#include "ofbtune/model/plant.h"

namespace ofbtune::testing {

class Spring final : public Plant {
 public:
  explicit Spring(const PlantParameters& p) : m_(p.at("mass")[0]), s_(p.at("stiffness")[0]) {}
  int dof() const override { return 1; }
  void InertiaMatrix(const double*, double* M) const override { M[0] = m_; }
  void SolveInertia(const double*, const double* v, double* out) const override { out[0] = v[0] / m_; }
  void Acceleration(const double* q, const double*, const double* tau, double* qdd) const override {
    qdd[0] = (tau[0] - s_ * q[0]) / m_;
  }
  void Disturbance(double, double* tau_d) const override { tau_d[0] = 0.0; }
  double Energy(const double* q, const double* qd) const override { return 0.5 * (m_ * qd[0] * qd[0] + s_ * q[0] * q[0]); }

 private:
  double m_, s_;
};

/// The model `name`: keys mass (default 2, must be > 0) and stiffness (default 8).
inline PlantModel SpringModel(const std::string& name) {
  PlantModel m;
  m.name = name;
  m.dof = 1;
  m.parameters = {{"mass", {2.0}, true}, {"stiffness", {8.0}, true}};
  m.validate = [](const PlantParameters& p, const std::string& where) {
    RequirePlantValues(p, "mass", 1, 0.0, true, where);
  };
  m.make = [](const PlantParameters& p) { return std::make_unique<Spring>(p); };
  return m;
}

}  // namespace ofbtune::testing
