#pragma once
// The admissible delay signals of a falsification, parameterised so that every point
// of the search box [0, 1]^dimension is admissible: no penalty, no rejection.
//  - tau_c(t): phi0 <= tau_c <= phi1 and |d tau_c/dt| <= phi2 (Assumption 3's box, with a floor);
//  - tau_p(t) = tau_c(t) + d(t): the plant's delay within a mismatch envelope |d| <= W around the
//    controller's, with |d d/dt| <= the mismatch rate bound, and tau_p >= 0.
// Both are tables (model/delay_profile.h) through the same K control points: at t_i = i T / (K - 1)
// (fixed), or at searched times 0 = t_0 < t_1 < ... < t_{K-1} = T at least h_min apart.
#include <string>
#include <vector>

#include "ofbtune/model/delay_profile.h"

namespace ofbtune {

/// How the control points are joined.
enum class Interpolation {
  /// "linear": piecewise linear; every bound and both rate bounds hold at every time.
  kLinear,
  /// "constant": piecewise constant. A true jump has an infinite rate (and tau_dot >= 1 means the
  /// input arrives before it is sent), so each jump is a ramp at SignalSpec::jump_rate that ends
  /// at its knot (the value v_i holds from t_i until the ramp towards v_{i+1} starts); the rate
  /// bounds phi2 and the mismatch rate are NOT applied in this mode (the values range over the
  /// whole band at every control point); the band bounds hold at every time.
  kConstant,
};
const char* ToString(Interpolation interpolation);
/// "linear" or "constant"; throws InputError naming `where` and the allowed names.
Interpolation ParseInterpolation(const std::string& text, const std::string& where);

/// Where the control points sit in time.
enum class KnotTiming {
  /// "fixed": t_i = i T / (K - 1).
  kFixed,
  /// "searched": t_0 = 0 and t_{K-1} = T, the K - 2 inner times are search coordinates, ordered
  /// and at least SignalSpec::MinSpacing() apart.
  kSearched,
};
const char* ToString(KnotTiming timing);
/// "fixed" or "searched"; throws InputError naming `where` and the allowed names.
KnotTiming ParseKnotTiming(const std::string& text, const std::string& where);

struct SignalSpec {
  double min_s = 0.0;       ///< phi0: tau_c >= phi0, s
  double max_s = 0.0;       ///< phi1: tau_c <= phi1, s
  double max_rate = 0.0;    ///< phi2: |d tau_c/dt| <= phi2 (linear mode)
  double mismatch_s = 0.0;  ///< W < phi0: |tau_p - tau_c| <= W; 0 = tau_p = tau_c
  double mismatch_rate = 0.0;  ///< |d (tau_p - tau_c)/dt| <= this (linear mode)
  int control_points = 6;      ///< K >= 2
  Interpolation interpolation = Interpolation::kLinear;
  double duration_s = 20.0;    ///< T: the knots span [0, T]; the tables hold their last value after
  double jump_rate = 0.5;      ///< constant mode: the slope of a jump's ramp, in (0, 1)
  KnotTiming knot_timing = KnotTiming::kFixed;
  /// Searched times: the least spacing h_min of two knots, s, in (0, T/(K-1)]; 0 (default) = a
  /// quarter of the fixed spacing, T / (4 (K - 1)).
  double min_spacing_s = 0.0;

  /// Throws InputError naming the field, its value and the rule: 0 <= phi0 <= phi1, phi2 >= 0,
  /// phi2 < 1 and with W > 0 phi2 + mismatch rate < 1 (the input never arrives before it is
  /// sent), K in 2..1000, W = 0 or 0 <= W < phi0,
  /// searched times with K >= 3 and h_min in (0, T/(K-1)], and in constant mode every ramp
  /// shorter than the least knot spacing.
  void Validate() const;
  /// The value coordinates: K, or 2K with a mismatch envelope (W > 0).
  int value_dimension() const { return mismatch_s > 0.0 ? 2 * control_points : control_points; }
  /// The time coordinates: K - 2 when searched, else 0.
  int time_dimension() const { return knot_timing == KnotTiming::kSearched ? control_points - 2 : 0; }
  /// theta = [values of tau_c (K), of d (K, with W > 0), inner times (K - 2, searched)].
  int dimension() const { return value_dimension() + time_dimension(); }
  /// The least knot spacing: h_min when searched (its default resolved), else T / (K - 1).
  double MinSpacing() const;
  /// The knot times: fixed, or from the time coordinates `time_theta` (time_dimension() of them,
  /// clamped to [0, 1]) when searched.
  std::vector<double> KnotTimes(const double* time_theta = nullptr) const;
  /// The lower bound of d: -W (tau_p = tau_c + d > 0, since W < phi0).
  double mismatch_min_s() const;
  /// e.g. "tau_c in [8, 12] ms, |rate| <= 0.0002; |tau_p - tau_c| <= 3 ms, |rate| <= 0.0002; 6 linear points".
  std::string Describe() const;
};

struct DelaySignals {
  DelayProfile controller = DelayProfile::Constant(0.0);  ///< tau_c(t)
  DelayProfile plant = DelayProfile::Constant(0.0);       ///< tau_p(t)
  std::vector<double> knot_times_s;   ///< t_i
  std::vector<double> controller_s;   ///< tau_c(t_i)
  std::vector<double> plant_s;        ///< tau_p(t_i)
};

/// The signals of a point theta of [0, 1]^spec.dimension() (entries outside are clamped).
/// theta[0..K) drive tau_c, theta[K..2K) the mismatch d, the last K - 2 the searched times.
DelaySignals MakeDelaySignals(const SignalSpec& spec, const std::vector<double>& theta);

}  // namespace ofbtune
