#include "ofbtune/certificate/condition_terms.h"

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace ofbtune::model {
namespace {

using AD = Eigen::AutoDiffScalar<Eigen::Vector2d>;

// y = (log omega, log psi) as AutoDiff variables 0 and 1.
AD Var(double value, int index) { return AD(value, 2, index); }

}  // namespace

TermDerivatives T1Derivatives(const Gains& g, double log_omega, const DelayPoint& p) {
  const AD omega = exp(Var(log_omega, 0));
  const AD t1 = T1<AD>(g, omega, p);  // (21) T1
  TermDerivatives d;
  d.value = t1.value();
  d.gradient = t1.derivatives();
  const double K = KPlusAlpha(g);
  d.hessian_diagonal << -2.0 * K * K * p.tau_s * std::exp(log_omega), 0.0;  // d2/dy1^2 of -2K^2 tau e^y1
  return d;
}

TermDerivatives T2Derivatives(const Gains& g, double log_psi) {
  const AD psi = exp(Var(log_psi, 1));
  const AD t2 = T2<AD>(g, psi);  // (21) T2
  TermDerivatives d;
  d.value = t2.value();
  d.gradient = t2.derivatives();
  d.hessian_diagonal << 0.0, -2.0 * std::exp(2.0 * log_psi);  // d2/dy2^2 of -e^(2 y2)/2
  return d;
}

TermDerivatives T3Derivatives(double log_omega, double log_psi, const DelayPoint& p) {
  const AD omega = exp(Var(log_omega, 0));
  const AD psi = exp(Var(log_psi, 1));
  const AD t3 = T3<AD>(omega, psi, p);  // (21) T3
  TermDerivatives d;
  d.value = t3.value();
  d.gradient = t3.derivatives();
  d.hessian_diagonal << std::exp(log_omega) * (1.0 - p.rate) / (2.0 * p.tau_s),  // of c e^y1
      -2.0 * std::exp(-2.0 * log_psi);                                          // of -e^(-2 y2)/2
  return d;
}

}  // namespace ofbtune::model
