#pragma once
// The Ipopt certificate as JSON: the object `ofbverify check --json` prints (without its
// "gains_file"), also what the Python module's certify() returns.
#include <nlohmann/json.hpp>

#include "ofbtune/ipopt/certifier.h"

namespace ofbtune {

/// certified, status, reason, margin, terms [T1, T2, T3], rhs, zeta1, zeta3, omega, omega_fixed,
/// psi, worst_delay_s and worst_delay_rate [T1, null, T3], binding_term, active_terms, beta,
/// beta2, lambda, ultimate_bound, solver_status, solver_iterations, fast_margin, solve_note and
/// delay_set {kind, phi1_s, phi2, points, source, window_s (null unless a run window),
/// description}. Non-finite numbers are null (JSON has no infinity).
nlohmann::json CertificateJson(const CertificateSummary& certificate, const DelaySet& set);

}  // namespace ofbtune
