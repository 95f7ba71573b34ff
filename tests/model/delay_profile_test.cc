#include <catch2/catch.hpp>
#include <cmath>

#include "ofbtune/model/delay_profile.h"
#include "ofbtune/error.h"

using namespace ofbtune;

TEST_CASE("sinusoid delay: value, rate and bounds over a run", "[delay]") {
  auto d = DelayProfile::Sinusoid(2e-3, 0.1, 10e-3);  // paper Table I row 2
  CHECK(d.Value(0.0) == Approx(10e-3));
  CHECK(d.Rate(0.0) == Approx(2e-4));
  CHECK(d.Value(5 * M_PI) == Approx(12e-3));       // sin(pi/2) peak at t = 5 pi
  CHECK(d.MaxValue(20.0) == Approx(12e-3));         // 0.1 * 20 = 2 rad > pi/2
  CHECK(d.MaxValue(10.0) == Approx(10e-3 + 2e-3 * std::sin(1.0)));  // peak not reached
  CHECK(d.MinValue(20.0) == Approx(10e-3));         // sin stays >= 0 up to 2 rad
  CHECK(d.MinValue(100.0) == Approx(8e-3));
  CHECK(d.MaxAbsRate(20.0) == Approx(2e-4));
  // A numerical derivative of Value matches Rate.
  for (double t : {0.3, 7.0, 19.0})
    CHECK((d.Value(t + 1e-6) - d.Value(t - 1e-6)) / 2e-6 == Approx(d.Rate(t)).epsilon(1e-6));
}

TEST_CASE("table delay: piecewise linear, held outside, kinks", "[delay]") {
  auto d = DelayProfile::Table({0.0, 1.0, 3.0}, {5e-3, 7e-3, 3e-3});
  CHECK(d.Value(0.5) == Approx(6e-3));
  CHECK(d.Value(2.0) == Approx(5e-3));
  CHECK(d.Value(10.0) == Approx(3e-3));
  CHECK(d.Rate(0.5) == Approx(2e-3));
  CHECK(d.Rate(2.0) == Approx(-2e-3));
  CHECK(d.Rate(5.0) == 0.0);
  CHECK(d.MaxValue(10.0) == Approx(7e-3));
  CHECK(d.MinValue(10.0) == Approx(3e-3));
  CHECK(d.MaxAbsRate(10.0) == Approx(2e-3));
  REQUIRE(d.Kinks(10.0) == std::vector<double>{1.0, 3.0});
  CHECK_THROWS_AS(DelayProfile::Table({0.0, 0.0}, {1e-3, 1e-3}), InputError);
}

TEST_CASE("delays that go negative or reach rate 1 are rejected", "[delay][bad-input]") {
  CHECK_THROWS_WITH(DelayProfile::Sinusoid(5e-3, 0.1, 2e-3).Validate(100.0, "x"), Catch::Contains("negative"));
  CHECK_THROWS_WITH(DelayProfile::Sinusoid(1e-3, 1000.0, 5e-3).Validate(1.0, "x"), Catch::Contains("< 1"));
  CHECK_THROWS_WITH(DelayProfile::Table({0.0, 0.01}, {0.0, 0.02}).Validate(1.0, "x"), Catch::Contains("< 1"));
  CHECK_THROWS_AS(DelayProfile::Constant(-1e-3).Validate(1.0, "x"), InputError);
  CHECK_THROWS_AS(DelayProfile::Constant(std::nan("")).Validate(1.0, "x"), InputError);
  CHECK_NOTHROW(DelayProfile::Sinusoid(2e-3, 0.1, 10e-3).Validate(20.0, "x"));
  // A fast decreasing delay (rate <= -1) is causal and allowed.
  CHECK_NOTHROW(DelayProfile::Table({0.0, 0.01}, {0.02, 0.0}).Validate(1.0, "x"));
}

TEST_CASE("Table II mismatch scales magnitude and offset", "[delay]") {
  auto d = DelayProfile::Sinusoid(2e-3, 0.1, 10e-3).Scaled(0.3, 0.1);
  CHECK(d.amplitude_s() == Approx(2.6e-3));
  CHECK(d.offset_s() == Approx(11e-3));
  CHECK(d.frequency_rad_s() == Approx(0.1));
}

TEST_CASE("a sinusoid without amplitude or frequency is a constant, huge frequencies answer at once", "[delay]") {
  for (const auto& p : {ofbtune::DelayProfile::Sinusoid(0.0, 1e300, 0.01), ofbtune::DelayProfile::Sinusoid(0.002, 0.0, 0.01)}) {
    CHECK(p.kind() == ofbtune::DelayProfile::Kind::kConstant);
    CHECK(p.Value(3.0) == 0.01);
    CHECK(p.MaxAbsRate(20.0) == 0.0);
  }
  // 1e300 rad/s over 20 s: a whole period many times over, so the extremes are +-amplitude (the
  // loop over the critical points never ended here).
  const auto fast = ofbtune::DelayProfile::Sinusoid(0.002, 1e300, 0.01);
  CHECK(fast.MinValue(20.0) == Approx(0.008));
  CHECK(fast.MaxValue(20.0) == Approx(0.012));
  CHECK(fast.MaxAbsRate(20.0) == Approx(2e297));
}
