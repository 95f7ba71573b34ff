// The joint rotations' sin and cos (model/detail/sincos.h) against the C library, and the
// two-lane Cholesky factor (model/detail/cholesky.h) against the one-lane one.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "ofbtune/model/detail/cholesky.h"
#include "ofbtune/model/detail/sincos.h"

namespace ofbtune {
namespace {

TEST_CASE("SinCos: within 2.3e-16 of std::sin and std::cos over its range, the library's beyond it") {
  std::mt19937_64 rng(3);
  for (double range : {1e-6, 1.0, 4.0, 100.0, kSinCosRange}) {
    std::uniform_real_distribution<double> angle(-range, range);
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double x = angle(rng);
      double s, c;
      SinCos(x, &s, &c);
      worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
    }
    CAPTURE(range);
    REQUIRE(worst <= 2.3e-16);
  }
  // Quadrant boundaries, exact zeros and the ends of the range.
  for (double x : {0.0, -0.0, M_PI / 4, M_PI / 2, M_PI, -M_PI, 1.5 * M_PI, 2 * M_PI, kSinCosRange, -kSinCosRange}) {
    double s, c;
    SinCos(x, &s, &c);
    CAPTURE(x);
    REQUIRE(std::abs(s - std::sin(x)) <= 2.3e-16);
    REQUIRE(std::abs(c - std::cos(x)) <= 2.3e-16);
  }
  double s, c;
  SinCos(0.0, &s, &c);
  REQUIRE((s == 0.0 && c == 1.0));
  // Beyond the range and not finite: the library's values.
  for (double x : {2.0 * kSinCosRange, -1e300, std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()}) {
    SinCos(x, &s, &c);
    CAPTURE(x);
    if (std::isnan(std::sin(x))) {
      REQUIRE((std::isnan(s) && std::isnan(c)));
    } else {
      REQUIRE(s == std::sin(x));
      REQUIRE(c == std::cos(x));
    }
  }
}

TEST_CASE("CholeskyFactorPair: both factors equal CholeskyFactor's, and a non-positive pivot gives a NaN") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (int n = 1; n <= 8; ++n) {
    double A[64], B[64], La[64], Lb[64], L1[64], L2[64];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        A[i * n + j] = A[j * n + i] = value(rng) + (i == j ? 2.0 * n : 0.0);  // diagonally dominant
        B[i * n + j] = B[j * n + i] = value(rng) + (i == j ? 3.0 * n : 0.0);
      }
    CholeskyFactorPair(A, B, n, La, Lb);
    CholeskyFactor(A, n, L1);
    CholeskyFactor(B, n, L2);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        CAPTURE(n, i, j);
        REQUIRE(La[i * n + j] == Approx(L1[i * n + j]).epsilon(1e-15));
        REQUIRE(Lb[i * n + j] == Approx(L2[i * n + j]).epsilon(1e-15));
      }
    // L L^T x = b solved with the pair's factor.
    double x[8], b[8];
    for (int i = 0; i < n; ++i) x[i] = b[i] = value(rng);
    CholeskySolve(La, n, x);
    for (int i = 0; i < n; ++i) {
      double Ax = 0.0;
      for (int j = 0; j < n; ++j) Ax += A[i * n + j] * x[j];
      REQUIRE(Ax == Approx(b[i]).margin(1e-13));
    }
  }
  const double A[4] = {1.0, 2.0, 2.0, 1.0}, B[4] = {2.0, 0.0, 0.0, 2.0};  // A is indefinite: D_1 = -3
  double La[4], Lb[4];
  CholeskyFactorPair(A, B, 2, La, Lb);
  REQUIRE(std::isnan(La[3]));
  REQUIRE(Lb[3] == 0.5);  // 1 / D_1
}

}  // namespace
}  // namespace ofbtune
