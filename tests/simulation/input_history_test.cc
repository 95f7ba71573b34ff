#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "ofbtune/simulation/detail/input_history.h"
#include "../time_scale.h"

using namespace ofbtune;

namespace {
double Cubic(double t) { return 0.3 - 1.2 * t + 0.7 * t * t - 2.1 * t * t * t; }
double Quartic(double t) { return t * t * t * t; }
}  // namespace

TEST_CASE("history is zero before t = 0", "[history]") {
  InputHistory h(2, 8);
  double torque[2] = {1, 2}, U[2] = {3, 4};
  h.Push(0.0, torque, U);
  h.Push(0.1, torque, U);
  double a[2], b[2];
  h.Read(-1e-9, a, b);
  CHECK(a[0] == 0.0);
  CHECK(a[1] == 0.0);
  CHECK(b[0] == 0.0);
  CHECK(b[1] == 0.0);
}

TEST_CASE("cubic interpolation is exact for cubics, uniform and non-uniform nodes", "[history]") {
  for (bool uniform : {true, false}) {
    InputHistory h(1, 64);
    double t = 0.0;
    for (int i = 0; i < 30; ++i) {
      double v = Cubic(t), w = -Cubic(t);
      h.Push(t, &v, &w);
      t += uniform ? 0.05 : 0.03 + 0.02 * ((i * 7) % 5) / 4.0;
    }
    for (double s = 0.0; s <= h.last_time(); s += 0.0137) {
      double a, b;
      h.Read(s, &a, &b);
      CHECK(a == Approx(Cubic(s)).margin(1e-12));
      CHECK(b == Approx(-Cubic(s)).margin(1e-12));
    }
  }
}

TEST_CASE("interpolation error is fourth order in the spacing", "[history]") {
  // For t^4 the cubic Lagrange error scales like h^4: halving h divides it by ~16.
  auto max_error = [](double spacing) {
    InputHistory h(1, 4096);
    for (int i = 0; i * spacing <= 1.0 + 1e-12; ++i) {
      double v = Quartic(i * spacing), U = 0.0;
      h.Push(i * spacing, &v, &U);
    }
    double worst = 0.0;
    for (double s = 0.1; s < 0.9; s += 0.0007) {
      double a;
      h.Read(s, &a, nullptr);
      worst = std::max(worst, std::abs(a - Quartic(s)));
    }
    return worst;
  };
  double ratio = max_error(0.02) / max_error(0.01);
  CHECK(ratio == Approx(16.0).epsilon(0.1));
}

TEST_CASE("a windowed history keeps only its window and reads exactly as a whole one", "[history]") {
  for (bool uniform : {true, false}) {
    INFO("uniform " << uniform);
    const double window = 0.01;
    InputHistory whole(1, 16), windowed(1, 16, window);
    double t = 0.0;
    long most_stored = 0;
    for (int i = 0; i < 20000; ++i) {
      const double v = std::sin(37.0 * t), w = std::cos(11.0 * t);
      whole.Push(t, &v, &w);
      windowed.Push(t, &v, &w);
      most_stored = std::max(most_stored, windowed.stored());
      if (i > 10) {  // reads anywhere in the window, as the integrators make them, agree bit for bit
        for (double back : {0.0, 0.3 * window, window}) {
          const double s = std::max(0.0, t - back);
          double a, b, c, d;
          whole.Read(s, &a, &b);
          windowed.Read(s, &c, &d);
          REQUIRE(a == c);
          REQUIRE(b == d);
        }
      }
      t += uniform ? 1e-4 : 0.7e-4 + 0.6e-4 * ((i * 7) % 5) / 4.0;
    }
    CHECK(windowed.size() == 20000);
    // About window / spacing = 100 points (143 at the smallest non-uniform spacing), at most
    // twice that before a drop: never the whole run.
    CHECK(most_stored <= 2 * (143 + 5) + 64);
    CHECK(windowed.stored() < 400);
  }
}

TEST_CASE("reads that alternate between two delays cost a search, not a walk", "[history]") {
  // CVODE with tau_p != tau_c reads at t - tau_c and t - tau_p in turn, far apart in a window of
  // tiny non-uniform steps; walking from one place to the other made each read O(window)
  // (found by fuzz_simulate_property: 0.84 s of CPU for 0.07 s simulated).
  InputHistory h(1, 200000);
  double t = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double v = t, w = -t;
    h.Push(t, &v, &w);
    t += 1e-7 * (1.0 + 0.5 * (i % 3));
  }
  const auto start = std::chrono::steady_clock::now();
  double sum = 0.0;
  for (int k = 0; k < 20000; ++k) {
    double a, b;
    h.Read(0.001 + 1e-9 * k, &a, &b);        // near the start of the history
    sum += a;
    h.Read(h.last_time() - 1e-9 * k, &a, &b);  // near its end
    sum += a;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(std::isfinite(sum));
  CHECK(wall < 0.5 * ofbtune::testing::TimeScale());  // ~1 ms; walking the window took seconds
}
