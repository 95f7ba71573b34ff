#pragma once
// The thin Ipopt 3.11 adapter for CertifierProblem. No Ipopt header here. Every solve holds one
// global mutex: Ipopt 3.11 with MUMPS is not thread-safe.
#include <string>
#include <vector>

#include "ofbtune/ipopt/detail/certifier_problem.h"

namespace ofbtune {

/// Ipopt settings of a certifier solve (each field documents its default).
struct IpoptSettings {
  double tol = 1e-10;                ///< Ipopt "tol" (default 1e-10)
  double constr_viol_tol = 1e-10;    ///< Ipopt "constr_viol_tol" (default 1e-10)
  /// Ipopt "acceptable_tol" (default 1e-9, Ipopt's own is 1e-6): Solved_To_Acceptable_Level is
  /// accepted as solved, so it must be tight enough for the 1e-6 agreement with the evaluator.
  double acceptable_tol = 1e-9;
  int max_iter = 500;                ///< Ipopt "max_iter" (default 500)
  /// "exact" (hand-derived diagonal Hessian, default) or "limited-memory".
  std::string hessian_approximation = "exact";
  /// Ipopt "mu_strategy": "adaptive" (default) or "monotone" (Certify's last retry).
  std::string mu_strategy = "adaptive";
  /// "" (default: none), "first-order" or "second-order": Ipopt's derivative checker.
  std::string derivative_test;
  double derivative_test_tol = 1e-4;  ///< Ipopt "derivative_test_tol" (default 1e-4)
  /// Ipopt "point_perturbation_radius": the derivative test runs at the start perturbed by up to
  /// this much in each variable, here log omega and log psi (default 1, a factor e; Ipopt's own
  /// default 10 reaches psi ~ 1e-4 where finite differences of T3 ~ 1e8 lose the m-column).
  double point_perturbation_radius = 1.0;
  /// Ipopt's log, e.g. for the derivative checker's report ("" = none, the default).
  std::string output_file;
  int file_print_level = 5;           ///< print level of output_file (default 5)
  /// Exchange method of a long curve (Certify): rounds of adding violated points before it falls
  /// back to one solve with every candidate (said in the report). Default 20, >= 0.
  int exchange_max_rounds = 20;

  /// Throws InputError naming the field, its value and the rule: tolerances > 0, max_iter >= 0,
  /// hessian_approximation "exact" | "limited-memory", derivative_test "" | "first-order" |
  /// "second-order", point_perturbation_radius >= 0, file_print_level in [0, 12],
  /// exchange_max_rounds >= 0.
  void Validate() const;
};

struct IpoptSolveResult {
  bool solved = false;        ///< Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;         ///< Ipopt's return status, e.g. "Solve_Succeeded"
  int iterations = -1;
  std::vector<double> x;      ///< final point (empty if Ipopt never reached finalize_solution)
  std::vector<double> g;      ///< constraint values at x
  std::vector<double> lambda; ///< constraint multipliers at x
};

/// Solves `problem` from `x0` (size problem.num_variables()).
IpoptSolveResult SolveWithIpopt(const CertifierProblem& problem, const std::vector<double>& x0,
                                const IpoptSettings& settings = {});

}  // namespace ofbtune
