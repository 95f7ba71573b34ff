#pragma once
// The delay margin phi1* confirmed by the Ipopt certifier: the fast evaluator's bisection
// (certificate/delay_margin.h), then Certify() just below phi1* (must certify) and just above
// the bracket (must not). What `ofbverify margin` and the Python delay_margin() report.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "ofbtune/certificate/delay_margin.h"
#include "ofbtune/ipopt/certifier.h"

namespace ofbtune {

/// One Ipopt certificate of the box {0 <= tau <= phi1_s, |tau_dot| <= phi2}.
struct MarginConfirmation {
  double phi1_s = 0.0;
  CertificateSummary summary;
};

struct ConfirmedDelayMargin {
  DelayMarginResult bisection;
  double phi2 = 0.0;
  /// Just below phi1* (unless kNoneAtZeroDelay): must be certified.
  std::optional<MarginConfirmation> below;
  /// Just above the bracket (kFound), or at phi1 = 0 (kNoneAtZeroDelay): must not be certified.
  std::optional<MarginConfirmation> above;
  /// Empty when Ipopt agrees with the bisection; else why not (Ipopt failed, or disagrees).
  std::string failure;

  bool confirmed() const { return failure.empty(); }
  /// phi1* > 0 was found (kFound or kAboveCap) and Ipopt confirms it.
  bool positive() const;
};

/// How far beyond the bisection bracket the Ipopt certifier confirms it (relative).
inline constexpr double kMarginConfirmOffset = 1e-6;

/// The bisection of ComputeDelayMargin, confirmed with Certify (serialised: Ipopt is not
/// thread-safe). Throws InputError for invalid options.
ConfirmedDelayMargin ComputeConfirmedDelayMargin(const Gains& gains, const DelayMarginOptions& options);

/// status ("solver_failed" when not confirmed), certifiable, phi1_star_ms, phi1_rejected_ms,
/// delay_rate_max, margin_at_zero_delay, evaluations, method, reason, confirm_below and
/// confirm_above ({phi1_ms, status, margin, solver_status} or null): the fields of
/// `ofbverify margin --json` but its delay_rate_source, window_s and gains_file.
nlohmann::json DelayMarginJson(const ConfirmedDelayMargin& margin);

}  // namespace ofbtune
