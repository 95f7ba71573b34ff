#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "ofbtune/model/plant.h"

using namespace ofbtune;

namespace {
// Free motion (no input, disturbance or friction) with classical RK4; returns the relative
// energy drift after duration_s.
double EnergyDrift(const Plant& plant, std::vector<double> q, std::vector<double> qd, double h, double duration_s) {
  const int n = plant.dof();
  std::vector<double> zero(n, 0.0);
  auto f = [&](const std::vector<double>& y, std::vector<double>& dy) {
    for (int j = 0; j < n; ++j) dy[j] = y[n + j];
    plant.Acceleration(y.data(), y.data() + n, zero.data(), dy.data() + n);
  };
  std::vector<double> y(2 * n), k1(2 * n), k2(2 * n), k3(2 * n), k4(2 * n), s(2 * n);
  for (int j = 0; j < n; ++j) y[j] = q[j], y[n + j] = qd[j];
  double e0 = plant.Energy(y.data(), y.data() + n);
  for (long i = 0; i * h < duration_s; ++i) {
    f(y, k1);
    for (int j = 0; j < 2 * n; ++j) s[j] = y[j] + 0.5 * h * k1[j];
    f(s, k2);
    for (int j = 0; j < 2 * n; ++j) s[j] = y[j] + 0.5 * h * k2[j];
    f(s, k3);
    for (int j = 0; j < 2 * n; ++j) s[j] = y[j] + h * k3[j];
    f(s, k4);
    for (int j = 0; j < 2 * n; ++j) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return std::abs(plant.Energy(y.data(), y.data() + n) - e0) / e0;
}
}  // namespace

TEST_CASE("two-link arm conserves energy without friction, input and disturbance", "[plant]") {
  PlantSpec spec;
  spec.parameters["friction"] = {0.0, 0.0};
  auto arm = MakePlant(spec);
  double drift_coarse = EnergyDrift(*arm, {0.3, -0.8}, {2.0, -3.0}, 4e-3, 10.0);
  double drift_fine = EnergyDrift(*arm, {0.3, -0.8}, {2.0, -3.0}, 2e-3, 10.0);
  UNSCOPED_INFO("drift ratio " << drift_coarse / drift_fine);
  CHECK(EnergyDrift(*arm, {0.3, -0.8}, {2.0, -3.0}, 1e-3, 10.0) < 1e-9);
  // ... to integrator accuracy: the drift shrinks with RK4's order (ratio 2^4 = 16 when halving h,
  // a little more before the asymptotic range).
  CHECK(drift_coarse / drift_fine > 12.0);
  CHECK(drift_coarse / drift_fine < 40.0);
  // With friction it does lose energy (the test can tell the difference).
  spec.parameters["friction"] = {5.3, 1.1};
  CHECK(EnergyDrift(*MakePlant(spec), {0.3, -0.8}, {2.0, -3.0}, 1e-3, 1.0) > 0.1);
}

TEST_CASE("pendulum conserves energy and obeys its linearisation", "[plant]") {
  PlantSpec spec;
  spec.model = "pendulum";
  spec.parameters["friction"] = {0.0};
  spec.parameters["disturbance_amplitude"] = {0.0};
  auto pendulum = MakePlant(spec);
  REQUIRE(pendulum->dof() == 1);
  CHECK(EnergyDrift(*pendulum, {1.0}, {0.5}, 1e-3, 10.0) < 1e-9);
  double q = 1e-4, qd = 0.0, tau = 0.0, qdd;
  pendulum->Acceleration(&q, &qd, &tau, &qdd);
  CHECK(qdd == Approx(-9.81 * q).epsilon(1e-6));  // g / l with m = l = 1
}

TEST_CASE("two-link arm inertia matches the paper and its inverse", "[plant]") {
  auto arm = MakePlant(PlantSpec{});
  double q[2] = {0.1, 0.0}, M[4];
  arm->InertiaMatrix(q, M);
  CHECK(M[0] == Approx(3.473 + 2 * 0.242));  // p1 + 2 p3 c2 at q2 = 0
  CHECK(M[1] == Approx(0.196 + 0.242));
  CHECK(M[3] == Approx(0.196));
  double v[2] = {1.0, -2.0}, x[2];
  arm->SolveInertia(q, v, x);
  CHECK(M[0] * x[0] + M[1] * x[1] == Approx(1.0));
  CHECK(M[2] * x[0] + M[3] * x[1] == Approx(-2.0));
}
