#include "ofbtune/certificate/delay_margin.h"

#include <cmath>

#include "ofbtune/error.h"

namespace ofbtune {

void DelayMarginOptions::Validate() const {
  DelaySet::Box(0.0, phi2);  // phi2 finite, >= 0, < 1/3 (Assumption 3)
  Require(std::isfinite(phi1_max_s) && phi1_max_s > 0.0,
          "delay margin options: phi1_max_s = " + FormatNumber(phi1_max_s) + " must be finite and > 0");
  Require(relative_tolerance > 0.0 && relative_tolerance <= 0.1,
          "delay margin options: relative_tolerance = " + FormatNumber(relative_tolerance) + " must be in (0, 0.1]");
  certificate.Validate();
}

DelayMarginResult ComputeDelayMargin(const Gains& gains, const DelayMarginOptions& options) {
  gains.Validate("gains");
  options.Validate();
  DelayMarginResult r;
  auto margin = [&](double phi1) {
    ++r.evaluations;
    return ComputeBestMargin(gains, DelaySet::Box(phi1, options.phi2), options.certificate).margin;
  };
  r.margin_at_zero = margin(0.0);
  if (!(r.margin_at_zero > 0.0)) {
    r.status = DelayMarginResult::Status::kNoneAtZeroDelay;
    r.reason = "condition (21) fails even without delay (best margin at phi1 = 0 is " +
               FormatNumber(r.margin_at_zero) + "): no delay can be certified";
    return r;
  }
  // Bracket [lo certified, hi not certified], then bisect.
  double lo = 0.0, hi = std::min(1e-3, options.phi1_max_s);
  while (margin(hi) > 0.0) {
    lo = hi;
    if (hi >= options.phi1_max_s) {
      r.status = DelayMarginResult::Status::kAboveCap;
      r.phi1_star_s = r.phi1_certified_s = hi;
      r.reason = "still certified at the search cap phi1 = " + FormatNumber(hi * 1e3) + " ms";
      return r;
    }
    hi = std::min(2.0 * hi, options.phi1_max_s);
  }
  while (hi - lo > options.relative_tolerance * hi) {
    const double mid = 0.5 * (lo + hi);
    // No double strictly inside [lo, hi] (lo = 0, hi the smallest denormal: no phi1 > 0
    // certifies, e.g. K^2 overflows): the bracket cannot shrink further, so stop, not loop forever.
    if (!(mid > lo && mid < hi)) break;
    (margin(mid) > 0.0 ? lo : hi) = mid;
  }
  if (!(lo > 0.0)) {
    r.status = DelayMarginResult::Status::kOnlyZeroDelay;
    r.phi1_star_s = r.phi1_certified_s = 0.0;
    r.phi1_rejected_s = hi;
    r.reason = "condition (21) holds at phi1 = 0 (margin " + FormatNumber(r.margin_at_zero) +
               ") but at no phi1 > 0, down to " + FormatNumber(hi) + " s (bisection on the fast evaluator, " +
               std::to_string(r.evaluations) + " evaluations)";
    return r;
  }
  r.status = DelayMarginResult::Status::kFound;
  r.phi1_star_s = r.phi1_certified_s = lo;
  r.phi1_rejected_s = hi;
  r.reason = "certified for phi1 < " + FormatNumber(lo * 1e3) + " ms at phi2 = " + FormatNumber(options.phi2) +
             " (bisection on the fast evaluator, " + std::to_string(r.evaluations) + " evaluations)";
  return r;
}

std::string DelayMarginResult::BriefReport() const {
  switch (status) {
    case Status::kFound: return "delay margin phi1* = " + FormatNumber(phi1_star_s * 1e3) + " ms: " + reason;
    case Status::kNoneAtZeroDelay: return "no delay margin: " + reason;
    case Status::kAboveCap: return "delay margin phi1* >= " + FormatNumber(phi1_star_s * 1e3) + " ms: " + reason;
    case Status::kOnlyZeroDelay: return "no delay margin, certified at zero delay only: " + reason;
  }
  return reason;
}

const char* StatusName(DelayMarginResult::Status status) {
  switch (status) {
    case DelayMarginResult::Status::kFound: return "found";
    case DelayMarginResult::Status::kNoneAtZeroDelay: return "none_at_zero_delay";
    case DelayMarginResult::Status::kAboveCap: return "above_cap";
    case DelayMarginResult::Status::kOnlyZeroDelay: return "only_zero_delay";
  }
  return "none_at_zero_delay";
}

}  // namespace ofbtune
