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
                  {"disturbance_amplitude", {0.05}, false}, {"disturbance_frequency", {0.25}, true},
                  {"payload_mass", {0.0}, true},  {"payload_offset", {0.0, 0.0}, false}};
  m.validate = [](const PlantParameters& r, const std::string& where) {
    RequirePlantValues(r, "mass", 1, 0.0, true, where);
    RequirePlantValues(r, "length", 1, 0.0, true, where);
    RequirePlantValues(r, "friction", 1, 0.0, false, where);
    RequirePlantValues(r, "disturbance_amplitude", 1, -INFINITY, false, where);
    RequirePlantValues(r, "payload_mass", 1, 0.0, false, where);
    RequirePlantValues(r, "payload_offset", 2, -INFINITY, false, where);
  };
  m.make = [](const PlantParameters& r) { return std::make_unique<Pendulum>(r); };
  m.perturb = PerturbPendulum;
  return m;
}

PlantParameters PerturbPendulum(const PlantParameters& nominal, const PlantPerturbation& d, const std::string& where) {
  PlantParameters r = nominal;
  r.at("mass")[0] *= ScaleFactor(d.mass_scale, 0, 1, "mass_scale", where);
  CommonScaleFactor(d.inertia_scale, "inertia_scale", "", where);  // checks the entries
  for (double s : d.inertia_scale)
    Require(s == 1.0, where + "inertia_scale = " + FormatNumber(s) +
                          ": the pendulum's link is a point mass at its tip, with no rotational inertia to scale "
                          "(use mass_scale or a payload)");
  r.at("friction")[0] *= ScaleFactor(d.friction_scale, 0, 1, "friction_scale", where);
  if (d.payload_mass_kg != 0.0) {
    // A second point mass: the drawn payload replaces the nominal one (none by default). The
    // offset's third component is along the joint axis and does not change a point mass's dynamics.
    r.at("payload_mass") = {d.payload_mass_kg};
    r.at("payload_offset") = {d.payload_offset_m[0], d.payload_offset_m[1]};
  }
  return r;
}

Pendulum::Pendulum(const PlantParameters& r)
    : inertia_(r.at("mass")[0] * r.at("length")[0] * r.at("length")[0]), friction_(r.at("friction")[0]),
      mgl_(r.at("mass")[0] * r.at("gravity")[0] * r.at("length")[0]), mgc_(0.0), d_(r.at("disturbance_amplitude")[0]),
      dfreq_(r.at("disturbance_frequency")[0]) {
  // Payload m_p at (l + a) along and c across the link (tip frame): I += m_p ((l + a)^2 + c^2);
  // gravity torque += m_p g ((l + a) sin q + c cos q). With no payload the terms are exactly 0.
  const double mp = r.at("payload_mass")[0], g = r.at("gravity")[0];
  const double along = r.at("length")[0] + r.at("payload_offset")[0], across = r.at("payload_offset")[1];
  if (mp != 0.0) {
    inertia_ += mp * (along * along + across * across);
    mgl_ += mp * g * along;
    mgc_ = mp * g * across;
  }
}

void Pendulum::InertiaMatrix(const double*, double* M) const { M[0] = inertia_; }
void Pendulum::SolveInertia(const double*, const double* v, double* out) const { out[0] = v[0] / inertia_; }
void Pendulum::Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const {
  qdd[0] = (tau[0] - friction_ * qd[0] - mgl_ * std::sin(q[0]) - mgc_ * std::cos(q[0])) / inertia_;
}
void Pendulum::Disturbance(double t, double* tau_d) const { tau_d[0] = d_ * std::sin(dfreq_ * t); }
double Pendulum::Energy(const double* q, const double* qd) const {
  return 0.5 * inertia_ * qd[0] * qd[0] + mgl_ * (1.0 - std::cos(q[0])) + mgc_ * std::sin(q[0]);
}

}  // namespace ofbtune
