#pragma once
// The paper's planar two-link arm (Sec. VI): M(q) = [p1 + 2 p3 c2, p2 + p3 c2; p2 + p3 c2, p2],
// Vm(q, qd) = [-p3 s2 qd2, -p3 s2 (qd1 + qd2); p3 s2 qd1, 0], F = diag(fd1, fd2),
// tau_d = amplitude sin(frequency t).
#include "ofbtune/model/plant.h"

namespace ofbtune {

/// The registry entry "two_link_arm": parameters p (p1, p2, p3, kg m^2), friction (fd1, fd2,
/// N m s), disturbance_amplitude (N m), disturbance_frequency (rad/s); defaults: the paper's.
PlantModel TwoLinkArmModel();
/// Its perturb hook: friction_scale per joint; mass_scale and inertia_scale only as one common
/// factor s on every link (p1, p2, p3 scaled by s exactly); a payload or any other combination is
/// an InputError (the model has no link geometry; a URDF plant has).
PlantParameters PerturbTwoLinkArm(const PlantParameters& nominal, const PlantPerturbation& perturbation,
                                  const std::string& where);

class TwoLinkArm final : public Plant {
 public:
  /// `resolved`: the parameters of TwoLinkArmModel(), validated.
  explicit TwoLinkArm(const PlantParameters& resolved);
  int dof() const override { return 2; }
  void InertiaMatrix(const double* q, double* M) const override;
  void SolveInertia(const double* q, const double* v, double* out) const override;
  void Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const override;
  void Disturbance(double t, double* tau_d) const override;
  double Energy(const double* q, const double* qd) const override;

 private:
  // cos q2, sin q2 of the last q2 seen: M(q), M^-1 and Vm are evaluated several times per
  // right-hand side at the same q. (One plant object per simulation; not shared across threads.)
  void Trig(double q2) const;
  mutable double last_q2_ = 0.0, c2_ = 1.0, s2_ = 0.0;
  double p1_, p2_, p3_, fd1_, fd2_, d1_, d2_, dfreq_;
};

}  // namespace ofbtune
