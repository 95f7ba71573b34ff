// tune-bench: speed of `ofbtune tune` on a multi-scenario set (Table I row 2 with the Table II
// mismatch set: 4 scenarios), 1 versus N threads. Prints the best of `repeats` wall times (the
// machine is shared; the minimum is the least disturbed run) and checks that the gains agree.
//   build/bin/tune-bench [--scenario FILE] [--evaluations N] [--threads N] [--repeats R]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "ofbtune/nlopt/tuner.h"
#include "ofbtune/io/scenario_file.h"

using namespace ofbtune;

namespace {

double Seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tune-bench: speed of ofbtune tune, 1 versus N threads"};
  std::vector<std::string> scenarios{"scenarios/paper/table1-row2.toml"};  // run from the repository root
  int evaluations = 100, threads = 2, repeats = 3;
  double mismatch = 0.3;
  app.add_option("--scenario", scenarios, "Base scenario(s) (default Table I row 2)");
  app.add_option("--evaluations", evaluations, "Budget per tune");
  app.add_option("--threads", threads, "Threads to compare with 1");
  app.add_option("--repeats", repeats, "Repeats (the minimum wall time is reported)");
  app.add_option("--mismatch", mismatch, "Table II mismatch fraction (magnitude -F, +F, offset +F)");
  std::vector<double> extra_offsets;
  bool certify = false;
  app.add_option("--extra-offsets", extra_offsets, "More plant-delay offset variants (fractions)");
  app.add_flag("--certify", certify, "Certified mode (the fast evaluator only: no Ipopt here)");
  CLI11_PARSE(app, argc, argv);

  std::vector<Scenario> base;
  for (const auto& f : scenarios) base.push_back(LoadScenarioFile(f));
  const size_t set_size = base.size() * (3 + extra_offsets.size() + 1);
  TuningOptions o;
  o.magnitude_variants = {-mismatch, mismatch};
  o.offset_variants = {mismatch};
  o.max_evaluations = evaluations;
  o.certify = certify;
  for (double f : extra_offsets) o.offset_variants.push_back(f);

  // 1) Candidate evaluations only (no search): the parallel part alone.
  std::vector<std::vector<double>> candidates;
  for (int i = 0; i < 20; ++i)
    candidates.push_back({std::log(5.0 + 2.0 * i), std::log(100.0 + 10.0 * i)});
  auto time_evaluations = [&](int t) {
    TuningOptions to = o;
    to.threads = t;
    TuningProblem p(base, to);
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      for (const auto& x : candidates) p.Evaluate(x, t);
      best = std::min(best, Seconds(std::chrono::steady_clock::now() - t0));
    }
    return best;
  };
  double e1 = time_evaluations(1), eN = time_evaluations(threads);
  std::printf("candidate evaluations (%zu candidates x %zu scenarios): 1 thread %.3f s, %d threads %.3f s, speedup %.2fx\n",
              candidates.size(), set_size, e1, threads, eN, e1 / eN);

  // 2) Whole tunes (search + final re-simulation + no certifier), alternating thread counts.
  // The host's speed drifts (shared VM), so report the minimum and the median of the pairwise
  // ratios of back-to-back runs.
  double w1 = 1e300, wN = 1e300;
  std::vector<double> ratios;
  TuningSummary s1, sN;
  for (int r = 0; r < repeats; ++r) {
    double pair[2] = {0.0, 0.0};
    for (int t : {1, threads}) {
      TuningOptions to = o;
      to.threads = t;
      TuningProblem p(base, to);
      auto t0 = std::chrono::steady_clock::now();
      TuningSummary s = Tune(p);
      double w = Seconds(std::chrono::steady_clock::now() - t0);
      pair[t == 1 ? 0 : 1] = w;
      if (t == 1) w1 = std::min(w1, w), s1 = s;
      else wN = std::min(wN, w), sN = s;
    }
    ratios.push_back(pair[0] / pair[1]);
  }
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios.size() % 2 ? ratios[ratios.size() / 2]
                                          : 0.5 * (ratios[ratios.size() / 2 - 1] + ratios[ratios.size() / 2]);
  std::printf("tune (%d evaluations, %zu scenarios, %d pairs): best 1 thread %.2f s, best %d threads %.2f s, "
              "ratio of bests %.2fx, median pairwise speedup %.2fx; same gains: %s (alpha %.6g, k %.6g, cost %.6g)\n",
              evaluations, s1.scenarios.size(), repeats, w1, threads, wN, w1 / wN, median,
              s1.gains.alpha == sN.gains.alpha && s1.gains.k1 == sN.gains.k1 && s1.cost_after == sN.cost_after ? "yes" : "NO",
              s1.gains.alpha, s1.gains.k(), s1.cost_after);
  return 0;
}
