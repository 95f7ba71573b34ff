#pragma once
// The delay margin of a gain set: the largest phi1 (max delay) for which some
// (omega, psi) satisfies condition (21) over the box {0 <= tau <= phi1, |tau_dot| <= phi2}.
// Computed by BISECTION ON phi1 WITH THE FAST EVALUATOR (ComputeBestMargin, which agrees with
// the Ipopt certifier to 1e-6, see tests/ipopt); `ofbverify margin` then confirms the bracket
// with the Ipopt certifier just below and just above phi1*. The best margin is continuous and
// strictly decreasing in phi1 (inf T1 and inf T3 both fall as phi1 grows), so the certified
// phi1 form the interval [0, phi1*).
#include <string>

#include "ofbtune/certificate/certificate.h"

namespace ofbtune {

struct DelayMarginOptions {
  double phi2 = 0.0;                 ///< |tau_dot| bound of the box; 0 <= phi2 < 1/3 (default 0)
  double phi1_max_s = 10.0;          ///< search cap in seconds (default 10 s); > 0
  double relative_tolerance = 1e-9;  ///< stop when bracket width <= tol * phi1* (default 1e-9); in (0, 0.1]
  CertificateOptions certificate;    ///< L1, L3, omega_fixed, ranges (defaults of CertificateOptions)

  /// Throws InputError naming the field, its value and the rule.
  void Validate() const;
};

struct DelayMarginResult {
  enum class Status {
    kFound,             ///< 0 < phi1* < phi1_max_s
    kNoneAtZeroDelay,   ///< (21) fails even with phi1 = 0: phi1* = 0
    kAboveCap,          ///< still certified at phi1_max_s: phi1* >= phi1_max_s
    kOnlyZeroDelay,     ///< certified at phi1 = 0 but at no phi1 > 0 down to the smallest double: phi1* = 0
  };
  Status status = Status::kNoneAtZeroDelay;
  std::string reason;
  double phi1_star_s = 0.0;       ///< the delay margin (lower end of the final bracket)
  double phi1_certified_s = 0.0;  ///< largest phi1 evaluated with margin > 0 (= phi1_star_s)
  double phi1_rejected_s = 0.0;   ///< smallest phi1 evaluated with margin <= 0
  double margin_at_zero = 0.0;    ///< best margin with phi1 = 0
  int evaluations = 0;
  std::string BriefReport() const;
};

/// "found", "none_at_zero_delay", "above_cap" or "only_zero_delay" (the `status` of the JSON).
const char* StatusName(DelayMarginResult::Status status);

DelayMarginResult ComputeDelayMargin(const Gains& gains, const DelayMarginOptions& options);

}  // namespace ofbtune
