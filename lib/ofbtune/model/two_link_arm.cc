#include "ofbtune/model/two_link_arm.h"

#include <cmath>

#include "ofbtune/error.h"

namespace ofbtune {

PlantModel TwoLinkArmModel() {
  PlantModel m;
  m.name = "two_link_arm";
  m.dof = 2;
  m.parameters = {{"p", {3.473, 0.196, 0.242}, false},  // Sec. VI: p1, p2, p3, kg m^2
                  {"friction", {5.3, 1.1}, false},      // Sec. VI: fd1, fd2, N m s
                  {"disturbance_amplitude", {0.2, 0.1}, false},  // Sec. VI: tau_d = [0.2, 0.1] sin(t/4)
                  {"disturbance_frequency", {0.25}, true}};
  m.validate = [](const PlantParameters& r, const std::string& where) {
    Require(r.at("p").size() == 3, where + "plant.p must have 3 entries (p1, p2, p3)");
    RequirePlantValues(r, "p", 0, 0.0, true, where);
    // M(q) of (1) is positive definite for every q2 iff p2 > 0 and
    // det M = p1 p2 - p2^2 - p3^2 cos^2 q2 > 0 at cos^2 q2 = 1: p2 (p1 - p2) > p3^2.
    const std::vector<double>& p = r.at("p");
    Require(p[1] * (p[0] - p[1]) > p[2] * p[2],
            where + "plant.p = [" + FormatNumber(p[0]) + ", " + FormatNumber(p[1]) + ", " + FormatNumber(p[2]) +
                "] gives an inertia matrix M(q) that is not positive definite for every q2 (det M = p1 p2 - p2^2 - "
                "p3^2 cos^2 q2): it must hold that p2 (p1 - p2) > p3^2");
    RequirePlantValues(r, "friction", 2, 0.0, false, where);
    RequirePlantValues(r, "disturbance_amplitude", 2, -INFINITY, false, where);
  };
  m.make = [](const PlantParameters& r) { return std::make_unique<TwoLinkArm>(r); };
  m.perturb = PerturbTwoLinkArm;
  return m;
}

PlantParameters PerturbTwoLinkArm(const PlantParameters& nominal, const PlantPerturbation& d, const std::string& where) {
  const std::string no_geometry =
      " (two_link_arm knows only p1, p2, p3, not its links' lengths, masses and centres: use a URDF plant, "
      "[plant] model = \"urdf\", for a payload or per-link factors)";
  Require(d.payload_mass_kg == 0.0, where + "payload_mass_kg = " + FormatNumber(d.payload_mass_kg) +
                                        ": a payload cannot be placed on this model" + no_geometry);
  const std::string common_rule =
      "only one common factor on every link's mass and inertia scales M (p1, p2, p3) exactly" + no_geometry;
  const double sm = CommonScaleFactor(d.mass_scale, "mass_scale", common_rule, where);
  const double si = CommonScaleFactor(d.inertia_scale, "inertia_scale", common_rule, where);
  Require(d.mass_scale.empty() == d.inertia_scale.empty() && sm == si,
          where + "mass_scale (" + FormatNumber(sm) + ") and inertia_scale (" + FormatNumber(si) + ") differ: " +
              common_rule + "; [uncertainty] scale = [lo, hi] draws one such factor");
  PlantParameters r = nominal;
  // p1, p2, p3 are sums of (mass x length^2) and link inertias: one factor s scales them all by s.
  for (double& p : r.at("p")) p *= sm;
  std::vector<double>& friction = r.at("friction");
  for (size_t j = 0; j < friction.size(); ++j)
    friction[j] *= ScaleFactor(d.friction_scale, j, friction.size(), "friction_scale", where);
  return r;
}

TwoLinkArm::TwoLinkArm(const PlantParameters& r)
    : p1_(r.at("p")[0]), p2_(r.at("p")[1]), p3_(r.at("p")[2]), fd1_(r.at("friction")[0]), fd2_(r.at("friction")[1]),
      d1_(r.at("disturbance_amplitude")[0]), d2_(r.at("disturbance_amplitude")[1]),
      dfreq_(r.at("disturbance_frequency")[0]) {}

void TwoLinkArm::Trig(double q2) const {
  if (q2 == last_q2_) return;
  last_q2_ = q2;
  c2_ = std::cos(q2);
  s2_ = std::sin(q2);
}

void TwoLinkArm::InertiaMatrix(const double* q, double* M) const {
  Trig(q[1]);
  double c2 = c2_;  // Sec. VI M(q)
  M[0] = p1_ + 2 * p3_ * c2;
  M[1] = M[2] = p2_ + p3_ * c2;
  M[3] = p2_;
}

void TwoLinkArm::SolveInertia(const double* q, const double* v, double* out) const {
  double M[4];
  InertiaMatrix(q, M);
  double inv_det = 1.0 / (M[0] * M[3] - M[1] * M[2]);
  double a = (M[3] * v[0] - M[1] * v[1]) * inv_det;
  double b = (-M[2] * v[0] + M[0] * v[1]) * inv_det;
  out[0] = a;
  out[1] = b;
}

void TwoLinkArm::Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const {
  Trig(q[1]);
  double s2 = s2_;
  // Sec. VI: Vm(q, qd) qd + F qd
  double c0 = -p3_ * s2 * qd[1] * qd[0] - p3_ * s2 * (qd[0] + qd[1]) * qd[1] + fd1_ * qd[0];
  double c1 = p3_ * s2 * qd[0] * qd[0] + fd2_ * qd[1];
  double rhs[2] = {tau[0] - c0, tau[1] - c1};
  SolveInertia(q, rhs, qdd);
}

void TwoLinkArm::Disturbance(double t, double* tau_d) const {
  double s = std::sin(dfreq_ * t);  // Sec. VI: tau_d = [0.2, 0.1] sin(t/4)
  tau_d[0] = d1_ * s;
  tau_d[1] = d2_ * s;
}

double TwoLinkArm::Energy(const double* q, const double* qd) const {
  double M[4];
  InertiaMatrix(q, M);
  return 0.5 * (qd[0] * (M[0] * qd[0] + M[1] * qd[1]) + qd[1] * (M[2] * qd[0] + M[3] * qd[1]));
}

}  // namespace ofbtune
