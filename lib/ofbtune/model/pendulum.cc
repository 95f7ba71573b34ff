#include "ofbtune/model/pendulum.h"

#include <cmath>

#include "ofbtune/error.h"

namespace ofbtune {

PlantModel PendulumModel() {
  PlantModel m;
  m.name = "pendulum";
  m.dof = 1;
  m.parameters = {{"mass", {1.0}, true},     {"length", {1.0}, true},
                  {"gravity", {9.81}, true}, {"friction", {0.1}, false},
                  {"disturbance_amplitude", {0.05}, false}, {"disturbance_frequency", {0.25}, true}};
  m.validate = [](const PlantParameters& r, const std::string& where) {
    RequirePlantValues(r, "mass", 1, 0.0, true, where);
    RequirePlantValues(r, "length", 1, 0.0, true, where);
    RequirePlantValues(r, "friction", 1, 0.0, false, where);
    RequirePlantValues(r, "disturbance_amplitude", 1, -INFINITY, false, where);
  };
  m.make = [](const PlantParameters& r) { return std::make_unique<Pendulum>(r); };
  return m;
}

Pendulum::Pendulum(const PlantParameters& r)
    : inertia_(r.at("mass")[0] * r.at("length")[0] * r.at("length")[0]), friction_(r.at("friction")[0]),
      mgl_(r.at("mass")[0] * r.at("gravity")[0] * r.at("length")[0]), d_(r.at("disturbance_amplitude")[0]),
      dfreq_(r.at("disturbance_frequency")[0]) {}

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
