#pragma once
// sin and cos of one angle together, for the joint rotations of the right-hand side: about a
// third of the instructions of the C library's sincos, within 2.3e-16 of sin and cos for |x| <=
// kSinCosRange (tests/model/sincos_test.cc); the library's functions beyond (and for NaN or inf).
// Method: x = k pi/2 + r with |r| <= pi/4 by a three-part Cody-Waite reduction (the parts of
// pi/2 have 33 bits, so k * part is exact for |k| < 2^20), then the Taylor series of sin r to
// r^15 and of cos r to r^16 (the first terms left out are below 7e-17 at |r| = pi/4), then the
// quadrant k mod 4.
#include <cmath>

namespace ofbtune {

constexpr double kSinCosRange = 1.0e5;  ///< |x| beyond this goes to std::sin / std::cos

inline void SinCos(double x, double* sin_x, double* cos_x) {
  if (!(std::abs(x) <= kSinCosRange)) {
    *sin_x = std::sin(x);
    *cos_x = std::cos(x);
    return;
  }
  // fdlibm's pio2_1, pio2_2, pio2_3 (33 bits each) and 2 / pi.
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kPio2_1 = 1.57079632673412561417e+00, kPio2_2 = 6.07710050650619224932e-11,
                   kPio2_3 = 2.02226624871116645580e-21;
  const double k = std::nearbyint(x * kTwoOverPi);
  const double r = ((x - k * kPio2_1) - k * kPio2_2) - k * kPio2_3;
  const double z = r * r;
  // sin r = r (1 - z/3! + z^2/5! - ... - z^7/15!), cos r = 1 - z/2! + ... + z^8/16! (Horner).
  const double s =
      r + r * z *
              (-1.0 / 6.0 +
               z * (1.0 / 120.0 +
                    z * (-1.0 / 5040.0 +
                         z * (1.0 / 362880.0 +
                              z * (-1.0 / 39916800.0 + z * (1.0 / 6227020800.0 + z * (-1.0 / 1307674368000.0)))))));
  const double c =
      1.0 - 0.5 * z +
      z * z *
          (1.0 / 24.0 +
           z * (-1.0 / 720.0 +
                z * (1.0 / 40320.0 +
                     z * (-1.0 / 3628800.0 +
                          z * (1.0 / 479001600.0 + z * (-1.0 / 87178291200.0 + z * (1.0 / 20922789888000.0)))))));
  switch (static_cast<long>(k) & 3) {
    case 0: *sin_x = s, *cos_x = c; break;
    case 1: *sin_x = c, *cos_x = -s; break;
    case 2: *sin_x = -s, *cos_x = -c; break;
    default: *sin_x = -c, *cos_x = s; break;
  }
}

}  // namespace ofbtune
