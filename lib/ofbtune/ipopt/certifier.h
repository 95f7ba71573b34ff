#pragma once
// The Ipopt certifier (issue 3): maximises the margin of (21) over (omega, psi) with the infima
// in epigraph form. No Ipopt header here: the adapter's .cc files include them.
// INTERFACE CONTRACT shared by ofbverify and ofbtune tune: extend, do not rename.
#include <optional>
#include <string>

#include "ofbtune/certificate.h"

namespace ofbtune {

/// Bounds for the ultimate-bound part of design.md §3 (all must be given to get lambda).
struct UltimateBoundInputs {
  double W_bar = 0.0, epsilon_bar = 0.0, d_bar = 0.0, xdd_bar = 0.0;
  int hidden_neurons = 5;  ///< sigma_bar = sqrt(N + 1)
};

struct CertificateSummary {
  enum class Status { kCertified, kNotCertified, kSolverFailed };
  Status status = Status::kSolverFailed;
  std::string solver_status;   ///< Ipopt's own return status
  std::string reason;          ///< human sentence
  double margin = 0.0;
  double omega = 0.0, psi = 0.0;
  ConditionTerms terms;        ///< at the optimum (zeta1, zeta3, worst-case delays, binding term)
  double beta = 0.0;           ///< (28)
  double beta2 = 0.0;          ///< after (31)
  std::optional<double> lambda;          ///< (zeta2^2 + zeta4^2)/(4 k3), when bounds are given
  std::optional<double> ultimate_bound;  ///< sqrt(2 lambda / beta2), (32)
  bool certified() const { return status == Status::kCertified; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

/// Certifies `gains` over `set`. Serialised internally (Ipopt 3.11 + MUMPS is not thread-safe).
/// An Ipopt failure is kSolverFailed, never kCertified.
CertificateSummary Certify(const Gains& gains, const DelaySet& set, const CertificateOptions& options = {},
                           const std::optional<UltimateBoundInputs>& bounds = std::nullopt);

}  // namespace ofbtune
