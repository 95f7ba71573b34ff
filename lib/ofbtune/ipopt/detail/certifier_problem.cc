#include "ofbtune/ipopt/detail/certifier_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ofbtune/certificate/condition_terms.h"

namespace ofbtune {
namespace {

/// Gradient and Hessian diagonal, in (log omega, log psi), of the term of constraint row r.
model::TermDerivatives TermDerivativesAt(const Gains& gains, const CertifierProblem::Row& r,
                                         const std::vector<DelayPoint>& points, double lo, double lp) {
  model::TermDerivatives d;
  if (r.term == 1) d = model::T1Derivatives(gains, lo, points[r.point]);
  if (r.term == 2) d = model::T2Derivatives(gains, lp);
  if (r.term == 3) d = model::T3Derivatives(lo, lp, points[r.point]);
  return d;
}

}  // namespace

CertifierProblem::CertifierProblem(const Gains& gains, const DelaySet& set, const CertificateOptions& options)
    : gains_(gains),
      omega_fixed_(options.omega_fixed),
      log_omega_min_(std::log(options.omega_min)),
      log_omega_max_(std::log(options.omega_max)),
      log_psi_min_(std::log(options.psi_min)),
      log_psi_max_(std::log(options.psi_max)) {
  if (set.kind == DelaySet::Kind::kBox) {
    const int n = options.box_grid;
    for (int i = n - 1; i >= 0; --i)      // tau from phi1 down to 0
      for (int j = n - 1; j >= 0; --j) {  // tau_dot from +phi2 down to -phi2
        const double tau = set.phi1_s * i / (n - 1);
        const double rate = set.phi2 * (2.0 * j / (n - 1) - 1.0);
        points_.push_back({tau, rate});
      }
    rows_.push_back({2, -1});
    for (int p = 0; p < static_cast<int>(points_.size()); ++p) rows_.push_back({1, p});
    for (int p = 0; p < static_cast<int>(points_.size()); ++p)
      if (points_[p].tau_s > 0.0) rows_.push_back({3, p});
  } else {
    // A curve: drop only constraints that another one implies for EVERY gain set and (omega,
    // psi), so the NLP has the optimum of the full epigraph problem. T1 at p is
    // k1 - K/2 - (K/2)(|tau_dot_p| + tau_p x), x = 4 K omega: only points on the upper envelope of
    // those lines can bind (T1EnvelopeIndices). T3 = omega c_p - 1/(2 psi^2) with
    // c_p = (1 - tau_dot_p)/(2 tau_p): only the smallest c_p can bind (T3WorstIndex).
    points_ = set.points;
    t1_candidates_ = T1EnvelopeIndices(points_);
    t3_point_ = T3WorstIndex(points_);
    RestrictT1(t1_candidates_);
    return;
  }
  CountNonzeros();
}

void CertifierProblem::RestrictT1(const std::vector<int>& t1_points) {
  rows_.clear();
  rows_.push_back({2, -1});
  for (int p : t1_points) rows_.push_back({1, p});
  if (t3_point_ >= 0) rows_.push_back({3, t3_point_});
  CountNonzeros();
}

void CertifierProblem::CountNonzeros() {
  jacobian_nonzeros_ = 0;
  for (const auto& r : rows_) {
    // T2: (log psi, m); T1: (log omega, m) or (m); T3: (log omega, log psi, m) or (log psi, m).
    if (r.term == 2) jacobian_nonzeros_ += 2;
    if (r.term == 1) jacobian_nonzeros_ += omega_fixed_ ? 1 : 2;
    if (r.term == 3) jacobian_nonzeros_ += omega_fixed_ ? 2 : 3;
  }
}

double CertifierProblem::log_omega(const double* x) const {
  return omega_fixed_ ? std::log(*omega_fixed_) : x[omega_index()];
}
double CertifierProblem::omega_at(const double* x) const {
  return omega_fixed_ ? *omega_fixed_ : std::exp(log_omega(x));
}
double CertifierProblem::psi_at(const double* x) const { return std::exp(x[psi_index()]); }

void CertifierProblem::Bounds(double infinity, double* xl, double* xu, double* gl, double* gu) const {
  if (!omega_fixed_) xl[omega_index()] = log_omega_min_, xu[omega_index()] = log_omega_max_;
  xl[psi_index()] = log_psi_min_, xu[psi_index()] = log_psi_max_;
  xl[m_index()] = -infinity, xu[m_index()] = infinity;
  for (int j = 0; j < num_constraints(); ++j) gl[j] = 0.0, gu[j] = infinity;
}

void CertifierProblem::StartPoint(double omega0, double psi0, double* x) const {
  if (!omega_fixed_) x[omega_index()] = std::clamp(std::log(omega0), log_omega_min_, log_omega_max_);
  x[psi_index()] = std::clamp(std::log(psi0), log_psi_min_, log_psi_max_);
  x[m_index()] = 0.0;
  std::vector<double> g(num_constraints());
  Constraints(x, g.data());
  const double lowest = *std::min_element(g.begin(), g.end());
  x[m_index()] = lowest - 1e-3 * (1.0 + std::abs(lowest));  // strictly inside every constraint
}

void CertifierProblem::ObjectiveGradient(const double*, double* grad) const {
  for (int i = 0; i < num_variables(); ++i) grad[i] = 0.0;
  grad[m_index()] = -1.0;  // f = -m
}

void CertifierProblem::Constraints(const double* x, double* g) const {
  const double lo = log_omega(x), lp = x[psi_index()], m = x[m_index()];
  const double omega = std::exp(lo), psi = std::exp(lp);
  for (int j = 0; j < num_constraints(); ++j) {
    const Row& r = rows_[j];
    double term = 0.0;
    if (r.term == 1) term = model::T1(gains_, omega, points_[r.point]);       // (21) T1
    if (r.term == 2) term = model::T2(gains_, psi);                           // (21) T2
    if (r.term == 3) term = model::T3(omega, psi, points_[r.point]);          // (21) T3
    g[j] = term / scale_ - m;  // m is the scaled epigraph variable
  }
}

void CertifierProblem::JacobianStructure(int* rows, int* cols) const {
  int k = 0;
  for (int j = 0; j < num_constraints(); ++j) {
    const Row& r = rows_[j];
    if (r.term != 2 && !omega_fixed_) rows[k] = j, cols[k++] = omega_index();
    if (r.term != 1) rows[k] = j, cols[k++] = psi_index();
    rows[k] = j, cols[k++] = m_index();
  }
}

void CertifierProblem::JacobianValues(const double* x, double* values) const {
  const double lo = log_omega(x), lp = x[psi_index()];
  int k = 0;
  for (int j = 0; j < num_constraints(); ++j) {
    const Row& r = rows_[j];
    const model::TermDerivatives d = TermDerivativesAt(gains_, r, points_, lo, lp);
    if (r.term != 2 && !omega_fixed_) values[k++] = d.gradient[0] / scale_;
    if (r.term != 1) values[k++] = d.gradient[1] / scale_;
    values[k++] = -1.0;  // d(-m)/dm
  }
}

void CertifierProblem::HessianStructure(int* rows, int* cols) const {
  int k = 0;
  if (!omega_fixed_) rows[k] = cols[k] = omega_index(), ++k;
  rows[k] = cols[k] = psi_index();
}

void CertifierProblem::HessianValues(const double* x, const double* lambda, double* values) const {
  const double lo = log_omega(x), lp = x[psi_index()];
  double h_omega = 0.0, h_psi = 0.0;  // f = -m is linear: no sigma term
  for (int j = 0; j < num_constraints(); ++j) {
    const Row& r = rows_[j];
    const model::TermDerivatives d = TermDerivativesAt(gains_, r, points_, lo, lp);
    h_omega += lambda[j] * d.hessian_diagonal[0] / scale_;
    h_psi += lambda[j] * d.hessian_diagonal[1] / scale_;
  }
  int k = 0;
  if (!omega_fixed_) values[k++] = h_omega;
  values[k] = h_psi;
}

}  // namespace ofbtune
