#pragma once
// The certifier's NLP, solver-independent (ifopt style: the problem is defined here,
// the thin Ipopt adapter is ipopt_solve.h/.cc). Epigraph form of the max-min (21):
//
//   maximise m  over y = (log omega, log psi) [log omega absent when omega is fixed], m
//   subject to  m <= T2(psi)                                   (21) T2
//               m <= T1(omega; tau_p, tau_dot_p)  for every delay point p      (21) T1
//               m <= T3(omega, psi; tau_p, tau_dot_p) for every point with tau_p > 0  (21) T3
//
// so that the optimum m* = max min(inf T1, T2, inf T3) and margin = m*/2 - rhs. Ipopt minimises
// f = -m. Delay points: a box_grid x box_grid grid of a box (corners included), so the solver
// places the worst case itself; or a curve's points, keeping only the constraints no other one
// implies for every (omega, psi) (T1: T1EnvelopeIndices; T3: T3WorstIndex) -- the same optimum
// as the full problem, fewer rows.
#include <vector>

#include "ofbtune/certificate/certificate.h"

namespace ofbtune {

class CertifierProblem {
 public:
  /// One constraint row: which term, at which delay point (T2: point = -1).
  struct Row {
    int term = 2;
    int point = -1;
  };

  CertifierProblem(const Gains& gains, const DelaySet& set, const CertificateOptions& options);

  int num_variables() const { return omega_fixed_ ? 2 : 3; }
  int num_constraints() const { return static_cast<int>(rows_.size()); }
  int omega_index() const { return omega_fixed_ ? -1 : 0; }  ///< log omega
  int psi_index() const { return omega_fixed_ ? 0 : 1; }     ///< log psi
  int m_index() const { return omega_fixed_ ? 1 : 2; }       ///< epigraph variable m

  const std::vector<DelayPoint>& points() const { return points_; }
  const std::vector<Row>& rows() const { return rows_; }

  /// Curve only: indices of the points whose T1 constraint no other implies (T1EnvelopeIndices,
  /// by increasing tau). Empty for a box.
  const std::vector<int>& t1_candidates() const { return t1_candidates_; }
  /// Curve only: keep the T1 rows of these points only (a relaxation; the exchange method of
  /// Certify adds violated points until the solution satisfies every candidate).
  void RestrictT1(const std::vector<int>& t1_points);

  /// Variable bounds (m unbounded: +-infinity as given) and constraint bounds g in [0, +inf).
  void Bounds(double infinity, double* x_lower, double* x_upper, double* g_lower, double* g_upper) const;
  /// Start at (omega0, psi0) with m a little below the smallest term there.
  void StartPoint(double omega0, double psi0, double* x) const;

  double Objective(const double* x) const { return -x[m_index()]; }
  void ObjectiveGradient(const double* x, double* grad) const;
  /// g_j = term_j(x) - m >= 0.
  void Constraints(const double* x, double* g) const;
  /// Jacobian sparsity: (row, col) of every structural non-zero, in the order of JacobianValues.
  void JacobianStructure(int* rows, int* cols) const;
  int jacobian_nonzeros() const { return jacobian_nonzeros_; }
  void JacobianValues(const double* x, double* values) const;
  /// Hessian of the Lagrangian sigma f + sum lambda_j g_j: diagonal in (log omega, log psi) only
  /// (f and the m-part are linear). Lower triangle, in the order of HessianStructure.
  int hessian_nonzeros() const { return omega_fixed_ ? 1 : 2; }
  void HessianStructure(int* rows, int* cols) const;
  void HessianValues(const double* x, const double* lambda, double* values) const;

  /// Scale of the terms (default 1): the NLP uses term / scale and m / scale, so that a certifier
  /// solve sees O(1) numbers whatever the size of the gains. Certify sets it to max(1, |m*|) of
  /// the fast evaluator.
  void set_scale(double scale) { scale_ = scale; }
  double m_at(const double* x) const { return x[m_index()] * scale_; }  ///< unscaled epigraph m

  double omega_at(const double* x) const;
  double psi_at(const double* x) const;

 private:
  double log_omega(const double* x) const;

  Gains gains_;
  std::optional<double> omega_fixed_;
  double log_omega_min_, log_omega_max_, log_psi_min_, log_psi_max_;
  std::vector<DelayPoint> points_;
  std::vector<Row> rows_;
  std::vector<int> t1_candidates_;
  int t3_point_ = -1;
  double scale_ = 1.0;
  int jacobian_nonzeros_ = 0;
  void CountNonzeros();
};

}  // namespace ofbtune
