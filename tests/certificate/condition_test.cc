// Condition (21) model, delay sets and the fast evaluator (the solver-free parts of the certificate).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "ofbtune/certificate/certificate.h"
#include "ofbtune/certificate/condition_terms.h"
#include "ofbtune/error.h"
#include "../verify_util.h"

using namespace ofbtune;
using ofbtune::testing::MakeGains;

namespace {

// The hand cases below share alpha = 2, k1 = 110, k2 = 38, k3 = 2 (k = 150, K = k + alpha = 152),
// psi = 1, and the box phi1 = 12 ms, phi2 = 2e-4 (worst corner tau = 0.012, tau_dot = 0.0002):
//   zeta1 = sqrt((4-2)^2 + 2) = sqrt(6), zeta3 = sqrt((4-2)^2 + 5*4 + 2) = sqrt(26),
//   rhs = (6 + 26)/(4*38) = 32/152 = 0.21052631578947...
//   T2 = alpha - psi^2/2 = 2 - 0.5 = 1.5
//   T1(omega) = 110 - 152*((0.0002+1)/2 + 2*omega*0.012*152) = 110 - 152*(0.5001 + 3.648*omega)
//   T3(omega) = omega*(1-0.0002)/(2*0.012) - 1/2 = 41.658333...*omega - 0.5
const Gains kHand = MakeGains(2.0, 110.0, 38.0, 2.0);
const DelaySet kHandBox = DelaySet::Box(0.012, 2e-4);
constexpr double kHandRhs = 32.0 / 152.0;

}  // namespace

TEST_CASE("hand case: certified, T2 binds (omega = 0.05, psi = 1)") {
  // T1 = 110 - 152*(0.5001 + 0.1824) = 110 - 103.74 = 6.26
  // T3 = 0.05*0.9998/0.024 - 0.5 = 2.0829166... - 0.5 = 1.5829166...
  // min = T2 = 1.5; margin = 0.75 - 0.2105263... = 0.5394736842...
  const ConditionTerms t = EvaluateCondition(kHand, 0.05, 1.0, kHandBox);
  CHECK(t.T1 == Approx(6.26).epsilon(1e-12));
  CHECK(t.T2 == Approx(1.5).epsilon(1e-12));
  CHECK(t.T3 == Approx(0.05 * 0.9998 / 0.024 - 0.5).epsilon(1e-12));
  CHECK(t.zeta1 == Approx(std::sqrt(6.0)).epsilon(1e-14));
  CHECK(t.zeta3 == Approx(std::sqrt(26.0)).epsilon(1e-14));
  CHECK(t.rhs == Approx(kHandRhs).epsilon(1e-14));
  CHECK(t.margin == Approx(0.75 - kHandRhs).epsilon(1e-12));
  CHECK(t.margin > 0.0);
  CHECK(t.binding_term == 2);
  CHECK(t.active_mask == 2);
}

TEST_CASE("hand case: not certified, T1 binds (omega = 0.2, psi = 1)") {
  // T1 = 110 - 152*(0.5001 + 0.7296) = 110 - 186.9144 = -76.9144
  // T3 = 0.2*0.9998/0.024 - 0.5 = 7.8316666...; T2 = 1.5
  // margin = -76.9144/2 - 0.2105263... = -38.6677263...
  const ConditionTerms t = EvaluateCondition(kHand, 0.2, 1.0, kHandBox);
  CHECK(t.T1 == Approx(-76.9144).epsilon(1e-12));
  CHECK(t.T3 == Approx(0.2 * 0.9998 / 0.024 - 0.5).epsilon(1e-12));
  CHECK(t.margin == Approx(-76.9144 / 2 - kHandRhs).epsilon(1e-12));
  CHECK(t.binding_term == 1);
  CHECK(t.margin < 0.0);
}

TEST_CASE("hand case: T3 binds (omega = 0.01, psi = 1)") {
  // T1 = 110 - 152*(0.5001 + 0.03648) = 110 - 81.56016 = 28.43984
  // T3 = 0.01*0.9998/0.024 - 0.5 = 0.41658333... - 0.5 = -0.08341666...
  // margin = -0.0417083... - 0.2105263... = -0.2522346...
  const ConditionTerms t = EvaluateCondition(kHand, 0.01, 1.0, kHandBox);
  CHECK(t.T1 == Approx(28.43984).epsilon(1e-12));
  CHECK(t.T3 == Approx(0.01 * 0.9998 / 0.024 - 0.5).epsilon(1e-12));
  CHECK(t.binding_term == 3);
  CHECK(t.margin == Approx((0.01 * 0.9998 / 0.024 - 0.5) / 2 - kHandRhs).epsilon(1e-12));
}

TEST_CASE("box infima sit at the corner (phi1, phi2): a dense grid of the box never goes lower") {
  const Gains g = MakeGains(3.0, 200.0, 60.0, 1.0);
  const double phi1 = 0.015, phi2 = 0.05, omega = 0.02, psi = 0.7;
  const ConditionTerms corner = EvaluateCondition(g, omega, psi, DelaySet::Box(phi1, phi2));
  CHECK(corner.worst_T1.tau_s == phi1);
  CHECK(corner.worst_T1.rate == phi2);
  CHECK(corner.worst_T3.tau_s == phi1);
  CHECK(corner.worst_T3.rate == phi2);
  DelaySet grid;
  grid.kind = DelaySet::Kind::kCurve;
  grid.phi1_s = phi1;
  grid.phi2 = phi2;
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j) grid.points.push_back({phi1 * i / 40, phi2 * (2.0 * j / 40 - 1.0)});
  const ConditionTerms dense = EvaluateCondition(g, omega, psi, grid);
  CHECK(dense.T1 == Approx(corner.T1).epsilon(1e-14));
  CHECK(dense.T3 == Approx(corner.T3).epsilon(1e-14));
  CHECK(dense.worst_T1.tau_s == phi1);
  CHECK(std::abs(dense.worst_T1.rate) == phi2);
  CHECK(dense.worst_T3.tau_s == phi1);
  CHECK(dense.worst_T3.rate == phi2);
}

TEST_CASE("delay sets reject what Assumption 3 and the signs forbid") {
  CHECK_THROWS_WITH(DelaySet::Box(0.01, 1.0 / 3.0), Catch::Contains("Assumption 3"));
  CHECK_THROWS_WITH(DelaySet::Box(0.01, 0.5), Catch::Contains("Assumption 3"));
  CHECK_THROWS_WITH(DelaySet::Box(-0.001, 0.0), Catch::Contains("negative"));
  CHECK_THROWS_WITH(DelaySet::Box(0.01, -0.1), Catch::Contains("negative"));
  CHECK_THROWS_AS(DelaySet::Box(NAN, 0.0), InputError);
  CHECK_NOTHROW(DelaySet::Box(0.0, 0.0));
  CHECK_NOTHROW(DelaySet::Box(0.01, 0.333));
  // A sinusoid with rate amplitude 0.4 >= 1/3.
  CHECK_THROWS_WITH(DelaySet::ProfileCurve(DelayProfile::Sinusoid(0.004, 100.0, 0.01), 10.0), Catch::Contains("Assumption 3"));
}

TEST_CASE("curve of a sinusoid: one period, bounds of the run, exact table pieces") {
  const DelayProfile sine = DelayProfile::Sinusoid(0.002, 0.5, 0.010);  // period 12.57 s
  const DelaySet curve = DelaySet::ProfileCurve(sine, 100.0, 2001);
  REQUIRE(curve.points.size() >= 2001);
  CHECK(curve.phi1_s == Approx(0.012).epsilon(1e-14));  // exact peak added
  CHECK(curve.phi2 == Approx(0.001).epsilon(1e-6));
  CHECK(curve.phi1_s <= sine.MaxValue(100.0));
  // A table: 0 -> 10 ms over 1 s, then held: pieces (0, 0.01), the end points are exact.
  const DelayProfile table = DelayProfile::Table({0.0, 1.0, 3.0}, {0.0, 0.010, 0.004});
  const DelaySet tc = DelaySet::ProfileCurve(table, 5.0);
  CHECK(tc.phi1_s == Approx(0.010).epsilon(1e-15));
  CHECK(tc.phi2 == Approx(0.010).epsilon(1e-15));  // 10 ms per second
  bool has_peak_with_rising_rate = false;
  for (const auto& p : tc.points) has_peak_with_rising_rate |= (p.tau_s == 0.010 && p.rate == Approx(0.010));
  CHECK(has_peak_with_rising_rate);
}

TEST_CASE("AutoDiff gradients match central finite differences") {
  const Gains g = MakeGains(4.0, 300.0, 80.0, 2.0);
  const DelayPoint p{0.011, -0.03};
  for (double lo : {-4.0, -1.0, 0.5})
    for (double lp : {-1.0, 0.0, 0.7}) {
      const double h = 1e-6;
      const auto d1 = model::T1Derivatives(g, lo, p);
      const auto d2 = model::T2Derivatives(g, lp);
      const auto d3 = model::T3Derivatives(lo, lp, p);
      auto t1 = [&](double y) { return model::T1(g, std::exp(y), p); };
      auto t2 = [&](double y) { return model::T2(g, std::exp(y)); };
      auto t3 = [&](double y1, double y2) { return model::T3(std::exp(y1), std::exp(y2), p); };
      CHECK(d1.value == Approx(t1(lo)).epsilon(1e-14));
      CHECK(d1.gradient[0] == Approx((t1(lo + h) - t1(lo - h)) / (2 * h)).epsilon(1e-6));
      CHECK(d1.hessian_diagonal[0] == Approx((t1(lo + 1e-4) - 2 * t1(lo) + t1(lo - 1e-4)) / 1e-8).epsilon(1e-4));
      CHECK(d2.gradient[1] == Approx((t2(lp + h) - t2(lp - h)) / (2 * h)).epsilon(1e-6));
      CHECK(d2.hessian_diagonal[1] == Approx((t2(lp + 1e-4) - 2 * t2(lp) + t2(lp - 1e-4)) / 1e-8).epsilon(1e-4));
      CHECK(d3.gradient[0] == Approx((t3(lo + h, lp) - t3(lo - h, lp)) / (2 * h)).epsilon(1e-6));
      CHECK(d3.gradient[1] == Approx((t3(lo, lp + h) - t3(lo, lp - h)) / (2 * h)).epsilon(1e-6));
      CHECK(d3.hessian_diagonal[1] ==
            Approx((t3(lo, lp + 1e-4) - 2 * t3(lo, lp) + t3(lo, lp - 1e-4)) / 1e-8).epsilon(1e-4));
    }
}

TEST_CASE("fast evaluator: fixed omega gives the psi that equalises T2 and T3 (hand formula)") {
  // omega = 0.05: c3 omega = 0.05*0.9998/0.024 = 2.0829166..., d = c3 omega - alpha = 0.0829166...
  // s = psi^2 solves s^2 + 2 d s - 1 = 0: s = -d + sqrt(d^2 + 1) = 0.92051...; T2 = T3 = 2 - s/2 = 1.5397...
  // T1 = 6.26 > T2, so margin = (2 - s/2)/2 - 32/152.
  CertificateOptions fixed;
  fixed.omega_fixed = 0.05;
  const BestMargin b = ComputeBestMargin(kHand, kHandBox, fixed);
  const double d = 0.05 * 0.9998 / 0.024 - 2.0;
  const double s = -d + std::sqrt(d * d + 1.0);
  CHECK(b.omega == 0.05);
  CHECK(b.psi * b.psi == Approx(s).epsilon(1e-12));
  CHECK(b.margin == Approx((2.0 - s / 2.0) / 2.0 - kHandRhs).epsilon(1e-12));
  CHECK(b.terms.T2 == Approx(b.terms.T3).epsilon(1e-12));
  // Free omega is never worse, and brute force over a fine (omega, psi) grid never beats it.
  const BestMargin free = ComputeBestMargin(kHand, kHandBox);
  CHECK(free.margin >= b.margin);
  // Coarse grid in (log omega, log psi), then a fine grid around its best point.
  double brute = -1e300, best_lo = 0, best_lp = 0;
  for (double lo = -6.0; lo <= 2.0; lo += 0.01)
    for (double lp = -3.0; lp <= 2.0; lp += 0.01) {
      const double m = EvaluateCondition(kHand, std::exp(lo), std::exp(lp), kHandBox).margin;
      if (m > brute) brute = m, best_lo = lo, best_lp = lp;
    }
  for (double lo = best_lo - 0.02; lo <= best_lo + 0.02; lo += 1e-4)
    for (double lp = best_lp - 0.02; lp <= best_lp + 0.02; lp += 1e-4)
      brute = std::max(brute, EvaluateCondition(kHand, std::exp(lo), std::exp(lp), kHandBox).margin);
  CHECK(free.margin >= brute);
  CHECK(free.margin - brute < 1e-4);
}

TEST_CASE("fast evaluator: monotone in phi1 and phi2, and a curve never worse than its box") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Gains g = MakeGains(0.5 + 5 * u(rng), 20 + 400 * u(rng), 10 + 100 * u(rng), 0.1 + 5 * u(rng));
    const double phi2 = 0.3 * u(rng);
    double previous = 1e300;
    for (double phi1 = 0.0; phi1 <= 0.05; phi1 += 0.0025) {
      const double m = ComputeBestMargin(g, DelaySet::Box(phi1, phi2)).margin;
      CHECK(m <= previous + 1e-12 * std::abs(previous));
      previous = m;
    }
    const double phi1 = 0.05 * u(rng);
    previous = 1e300;
    for (double r = 0.0; r < 0.333; r += 0.02) {
      const double m = ComputeBestMargin(g, DelaySet::Box(phi1, r)).margin;
      CHECK(m <= previous + 1e-12 * std::abs(previous));
      previous = m;
    }
    const DelayProfile sine = DelayProfile::Sinusoid(0.005 * u(rng), 0.05 + 5 * u(rng), 0.005 + 0.01 * u(rng));
    if (sine.MaxAbsRate(30.0) >= 1.0 / 3.0) continue;
    const double box = ComputeBestMargin(g, DelaySet::Box(sine.MaxValue(30.0), sine.MaxAbsRate(30.0))).margin;
    const double curve = ComputeBestMargin(g, DelaySet::ProfileCurve(sine, 30.0)).margin;
    CHECK(curve >= box - 1e-12 * std::abs(box));
  }
}

TEST_CASE("zero delay: T3 is +inf and the best psi sits at psi_min") {
  const BestMargin b = ComputeBestMargin(kHand, DelaySet::Box(0.0, 0.0));
  CHECK(std::isinf(b.terms.T3));
  CHECK(b.psi == Approx(CertificateOptions{}.psi_min));
  // T1 = 110 - 152/2 = 34 > T2 = 2 - 5e-13: margin = 1 - 32/152 (to 1e-12).
  CHECK(b.margin == Approx(1.0 - kHandRhs).epsilon(1e-12));
  CHECK(b.terms.binding_term == 2);
}

TEST_CASE("options validation names the field") {
  CertificateOptions o;
  o.omega_min = -1;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("omega_min"));
  o = {};
  o.box_grid = 1;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("box_grid"));
  o = {};
  o.L1 = -0.5;
  CHECK_THROWS_WITH(o.Validate(), Catch::Contains("L1"));
  Gains bad = kHand;
  bad.k2 = 0.0;
  CHECK_THROWS_WITH(ComputeBestMargin(bad, kHandBox), Catch::Contains("k2"));
}

TEST_CASE("fast evaluator: the box closed form equals the general bisection path") {
  // A curve holding only the corner (phi1, phi2) has the box's infima but takes the bisection path.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const double k = 5.0 * std::pow(400.0, u(rng)), f1 = 0.05 + 0.9 * u(rng);
    const Gains g = MakeGains(0.2 * std::pow(100.0, u(rng)), f1 * 0.99 * k, (1 - f1) * 0.99 * k, 0.01 * k);
    const double phi1 = 1e-4 * std::pow(500.0, u(rng)), phi2 = 0.33 * u(rng);
    DelaySet corner;
    corner.kind = DelaySet::Kind::kCurve;
    corner.phi1_s = phi1;
    corner.phi2 = phi2;
    corner.points = {{phi1, phi2}};
    const BestMargin closed = ComputeBestMargin(g, DelaySet::Box(phi1, phi2));
    const BestMargin bisect = ComputeBestMargin(g, corner);
    INFO("trial " << trial << ": " << closed.margin << " vs " << bisect.margin);
    CHECK(closed.margin == Approx(bisect.margin).epsilon(1e-10).margin(1e-12));
  }
}

TEST_CASE("T1 envelope and T3 worst point: same infima as every point, for any omega") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<DelayPoint> pts;
    const int n = 1 + static_cast<int>(200 * u(rng));
    for (int i = 0; i < n; ++i) pts.push_back({0.02 * u(rng) * (i % 7 ? 1.0 : 0.0), 0.3 * (2 * u(rng) - 1)});
    const std::vector<int> env = T1EnvelopeIndices(pts);
    REQUIRE(!env.empty());
    for (double x : {0.0, 1e-3, 0.1, 1.0, 10.0, 1e3, 1e6}) {
      double all = -1e300, hull = -1e300;
      for (const auto& p : pts) all = std::max(all, std::abs(p.rate) + p.tau_s * x);
      for (int i : env) hull = std::max(hull, std::abs(pts[i].rate) + pts[i].tau_s * x);
      CHECK(hull == all);
    }
    const int t3 = T3WorstIndex(pts);
    for (const auto& p : pts)
      if (p.tau_s > 0.0) CHECK((1 - pts[t3].rate) / (2 * pts[t3].tau_s) <= (1 - p.rate) / (2 * p.tau_s));
  }
  // A curve's worst-case index gives exactly the terms of all its points.
  const DelaySet curve = DelaySet::ProfileCurve(DelayProfile::Sinusoid(0.003, 0.7, 0.008), 30.0);
  DelaySet all = curve;
  all.worst_case = {};
  for (double omega : {1e-6, 0.001, 0.01, 0.03, 0.1, 1.0, 100.0}) {
    const ConditionTerms a = EvaluateCondition(kHand, omega, 0.9, curve), b = EvaluateCondition(kHand, omega, 0.9, all);
    CHECK(a.T1 == Approx(b.T1).epsilon(1e-14));
    CHECK(a.T3 == b.T3);
  }
  CHECK(ComputeBestMargin(kHand, curve).margin == Approx(ComputeBestMargin(kHand, all).margin).epsilon(1e-12));
  DelaySet stale = curve;
  stale.points.resize(3);
  CHECK_THROWS_WITH(stale.Validate(), Catch::Contains("worst_case"));
  stale.IndexWorstCases();
  CHECK_NOTHROW(stale.Validate());
}
