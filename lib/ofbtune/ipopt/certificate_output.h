#pragma once
// The Ipopt certificate in the forms its users need: the JSON object of `ofbverify check --json`
// (also what the Python module's certify() returns) and the tuner's CertificateRecord.
#include <nlohmann/json.hpp>

#include "ofbtune/ipopt/certifier.h"

namespace ofbtune {
struct CertificateRecord;  // tuning/summary.h
struct TuningOptions;      // tuning/options.h
}  // namespace ofbtune

namespace ofbtune {

/// certified, status, reason, margin, terms [T1, T2, T3], rhs, zeta1, zeta3, omega, omega_fixed,
/// psi, worst_delay_s and worst_delay_rate [T1, null, T3], binding_term, active_terms, beta,
/// beta2, lambda, ultimate_bound, solver_status, solver_iterations, fast_margin and delay_set
/// {kind, phi1_s, phi2, points, description}. Non-finite numbers are null (JSON has no infinity).
nlohmann::json CertificateJson(const CertificateSummary& certificate, const DelaySet& set);

/// The certifier of `ofbtune tune` (TuningCallbacks::certifier): certifies `gains` over `set` with
/// the tuner's certificate options (CertificateOptionsFor), starting Ipopt from the gains' omega,
/// psi, and reports it as the summary's CertificateRecord.
CertificateRecord CertifyForTuning(const Gains& gains, const DelaySet& set, const TuningOptions& options);

}  // namespace ofbtune
