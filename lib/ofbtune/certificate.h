#pragma once
// Theorem 1's sufficient condition (21) (design.md §3): the terms T1, T2, T3, the constants
// zeta1, zeta3, the margin, and the fast best-margin evaluator used by the tuner. Solver-free;
// the Ipopt certifier that issues certificates is in ofbtune/ipopt/certifier.h.
// INTERFACE CONTRACT shared by ofbverify and ofbtune tune: extend, do not rename.
#include <optional>
#include <string>
#include <vector>

#include "ofbtune/delay_profile.h"
#include "ofbtune/gains.h"

namespace ofbtune {

/// One (tau, d tau/dt) pair of a delay set.
struct DelayPoint {
  double tau_s = 0.0;
  double rate = 0.0;
};

/// The set D of (tau, tau_dot) pairs the infima of (21) run over.
struct DelaySet {
  enum class Kind { kBox, kCurve };
  Kind kind = Kind::kBox;
  double phi1_s = 0.0;  ///< max tau (box: 0 <= tau <= phi1)
  double phi2 = 0.0;    ///< max |tau_dot| (box: |tau_dot| <= phi2 < 1/3, Assumption 3)
  std::vector<DelayPoint> points;  ///< curve: the reachable pairs (tau(t), tau_dot(t))

  /// {0 <= tau <= phi1, |tau_dot| <= phi2}; throws InputError if phi1 < 0, phi2 < 0 or
  /// phi2 >= 1/3 (Assumption 3), or either is not finite.
  static DelaySet Box(double phi1_s, double phi2);
  /// The curve {(tau(t), tau_dot(t))} of a profile over one period (sinusoid) or [0, duration_s]
  /// (table, constant), sampled at `samples` points; phi1, phi2 are its bounds.
  static DelaySet Curve(const DelayProfile& profile, double duration_s, int samples = 2001);
};

/// Analysis constants of (21) beyond the gains.
struct CertificateOptions {
  std::optional<double> omega_fixed;  ///< fix omega (else it is optimised with psi)
  double L1 = 0.0;                    ///< optional additions to zeta1, zeta3 (design.md §3)
  double L3 = 0.0;
};

/// (21) evaluated at given gains, omega, psi over a delay set.
struct ConditionTerms {
  double T1 = 0.0, T2 = 0.0, T3 = 0.0;  ///< infima over D of T1, T3; T2 as is
  double rhs = 0.0;                     ///< (zeta1^2 + zeta3^2) / (4 k2)
  double zeta1 = 0.0, zeta3 = 0.0;
  double margin = 0.0;                  ///< 1/2 min(T1, T2, T3) - rhs
  int binding_term = 0;                 ///< 1, 2 or 3: the smallest of T1, T2, T3
  DelayPoint worst_T1, worst_T3;        ///< where the infima are attained
};

/// Evaluates (21) for fixed omega, psi (design.md §3 formulas, exactly).
ConditionTerms EvaluateCondition(const Gains& gains, double omega, double psi, const DelaySet& set,
                                 const CertificateOptions& options = {});

/// The best margin over (omega, psi) (or psi alone when options.omega_fixed): the fast evaluator
/// the tuner calls thousands of times (microseconds, thread-safe, no solver).
struct BestMargin {
  double margin = 0.0;
  bool certified = false;  ///< margin > 0
  double omega = 0.0, psi = 0.0;
  ConditionTerms terms;    ///< at (omega, psi)
};
BestMargin ComputeBestMargin(const Gains& gains, const DelaySet& set, const CertificateOptions& options = {});

}  // namespace ofbtune
