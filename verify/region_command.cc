// ofbverify region: the map of (alpha, k) the theorem can certify for a delay box.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "ofbtune/io/files.h"
#include "ofbtune/certificate/region.h"
#include "ofbtune/falsification/empirical_margin.h"
#include "ofbtune/io/scenario_file.h"
#include "ofbtune/error.h"
#include "ofbtune_cli/exit_status.h"
#include "ofbtune_cli/gnuplot.h"
#include "ofbtune_cli/interrupt.h"
#include "region_plot.h"

namespace ofbverify {

using ofbtune::FormatNumber;
using ofbtune::Require;

namespace {

nlohmann::json PointJson(const ofbtune::RegionPoint& p) {
  return {{"alpha", p.alpha}, {"k", p.k},         {"k1", p.k1},   {"k2", p.k2},
          {"k3", p.k3},       {"margin", JsonNumber(p.margin)}, {"certified", p.certified},
          {"omega", p.omega}, {"psi", p.psi},     {"binding_term", ofbtune::TermName(p.binding_term)}};
}

// '#' certifiable, '.' not (with --simulate: '#' certifiable and stable in simulation, 'o' stable
// only, '.' neither, 'x' certifiable but diverged); k grows upwards, alpha to the right.
void PrintMap(const ofbtune::RegionResult& r, const std::vector<char>& stable, std::ostream& out) {
  out << (stable.empty() ? "  map ('#' certifiable, '.' not; alpha -> right, k ^ up):\n"
                         : "  map ('#' certifiable + stable in simulation, 'o' stable only, '.' neither, 'x' certifiable "
                           "but diverged; alpha -> right, k ^ up):\n");
  for (int i = r.k_n - 1; i >= 0; --i) {
    const double k = r.points[i * r.alpha_n].k;
    char label_buffer[32];
    std::snprintf(label_buffer, sizeof label_buffer, "%.4g", k);
    const std::string label = label_buffer;
    out << "  " << std::string(label.size() < 10 ? 10 - label.size() : 0, ' ') << label << " |";
    for (int j = 0; j < r.alpha_n; ++j) {
      const int at = i * r.alpha_n + j;
      const bool c = r.points[at].certified;
      out << (stable.empty() ? (c ? '#' : '.') : stable[at] ? (c ? '#' : 'o') : (c ? 'x' : '.'));
    }
    out << "\n";
  }
  out << "              alpha " << FormatNumber(r.points.front().alpha) << " .. " << FormatNumber(r.points.back().alpha)
      << "\n";
}

}  // namespace

int RunRegion(const RegionArgs& a) {
  Require(std::isfinite(a.delay_max_ms) && a.delay_max_ms >= 0.0,
          "--delay-max-ms = " + FormatNumber(a.delay_max_ms) + " is not allowed: phi1 must be >= 0 ms");
  Require(std::isfinite(a.delay_rate_max) && a.delay_rate_max >= 0.0,
          "--delay-rate-max = " + FormatNumber(a.delay_rate_max) + " is not allowed: phi2 must be >= 0");
  ofbtune::RegionOptions options;
  options.alpha = ofbtune::GridAxis::Parse(a.alpha, "--alpha");
  options.k = ofbtune::GridAxis::Parse(a.k, "--k");
  options.phi1_s = a.delay_max_ms * 1e-3;
  options.phi2 = a.delay_rate_max;
  options.Validate();
  // Outputs are checked before the work starts and written together after it (all or none).
  ofbtune::OutputSet outputs;
  outputs.Add(a.csv_file, "--csv");
  if (!a.plot_file.empty()) {
    Require(options.alpha.n >= 2 && options.k.n >= 2, "--plot needs a grid of at least 2 x 2 points");
    Require(ofbtune::GnuplotAvailable(), "--plot needs gnuplot, which is not installed (sudo apt-get install gnuplot-nox)");
    outputs.Add(a.plot_file, "--plot");
  }
  // A large grid (up to Limits::kMaxGridPoints, ~10 s) reports progress on stderr about once a
  // second and stops on Ctrl-C / SIGTERM (exit 130, nothing written).
  ofbtune::InterruptGuard interrupt_guard;
  auto last_report = std::chrono::steady_clock::now();
  const ofbtune::RegionResult r = ofbtune::ComputeRegion(options, [&](long done, long total) {
    if (ofbtune::Interrupted()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report >= std::chrono::seconds(1)) {
      last_report = now;
      std::fprintf(stderr, "region: %ld of %ld grid points (%.0f %%), Ctrl-C stops\n", done, total, 100.0 * done / total);
    }
    return true;
  });
  if (!r.complete || ofbtune::Interrupted()) {
    std::cerr << "ofbverify region: interrupted after " << r.points.size() << " grid points; nothing written\n";
    return ofbtune::kExitInterrupted;
  }
  // --simulate: every grid point's best split, on the scenario's plant at tau = phi1 (constant).
  std::vector<char> stable;
  ofbtune::EmpiricalMarginOptions simulate_options;
  if (a.simulate) {
    Require(!a.scenario_file.empty(), "--simulate needs --scenario (the plant, trajectory and run to simulate)");
    const ofbtune::Scenario base = ofbtune::LoadScenarioFile(a.scenario_file);
    std::vector<ofbtune::Gains> gains;
    for (const auto& p : r.points) {
      ofbtune::Gains g = base.gains;
      g.alpha = p.alpha, g.k1 = p.k1, g.k2 = p.k2, g.k3 = p.k3, g.omega = p.omega, g.psi = p.psi;
      gains.push_back(g);
    }
    std::fprintf(stderr, "region: simulating %zu grid points (%g x %g s each), Ctrl-C stops\n", gains.size(),
                 simulate_options.duration_factor, base.duration_s);
    stable = ofbtune::SimulatedStable(base, gains, options.phi1_s, simulate_options, &ofbtune::InterruptFlag());
    if (stable.empty()) {
      std::cerr << "ofbverify region: interrupted while simulating; nothing written\n";
      return ofbtune::kExitInterrupted;
    }
  }
  int stable_count = 0, certified_unstable = 0;
  for (size_t i = 0; i < stable.size(); ++i) {
    stable_count += stable[i];
    certified_unstable += r.points[i].certified && !stable[i];
  }
  if (!a.csv_file.empty()) outputs.Stage(a.csv_file, r.Csv());
  const std::string title = "Certified region of Theorem 1, (21): tau <= " + FormatNumber(a.delay_max_ms) +
                            " ms, |tau_dot| <= " + FormatNumber(a.delay_rate_max);
  // (The key may have no room for one more title: the title says what the rings are.)
  const std::string plot_title = a.simulate ? title + "\\nblue rings: stable in simulation at tau = phi1 (constant), " +
                                                  FormatNumber(simulate_options.duration_factor) + " x duration_s"
                                            : title;
  if (!a.plot_file.empty())
    outputs.StageWith(a.plot_file, [&](const std::string& temp) { WriteRegionPlot(r, plot_title, temp, stable); });
  outputs.Commit();

  if (a.json) {
    nlohmann::json points = nlohmann::json::array();
    for (size_t i = 0; i < r.points.size(); ++i) {
      points.push_back(PointJson(r.points[i]));
      if (!stable.empty()) points.back()["stable_in_simulation"] = static_cast<bool>(stable[i]);
    }
    nlohmann::json j = {{"delay_max_ms", a.delay_max_ms},
                        {"delay_rate_max", a.delay_rate_max},
                        {"alpha", {{"lo", options.alpha.lo}, {"hi", options.alpha.hi}, {"n", options.alpha.n}}},
                        {"k", {{"lo", options.k.lo}, {"hi", options.k.hi}, {"n", options.k.n}}},
                        {"k3_fraction", options.k3_fraction},
                        {"certified_count", r.certified_count},
                        {"point_count", r.points.size()},
                        {"best", PointJson(r.best)},
                        {"points", points}};
    if (a.simulate) {
      j["simulated"] = {{"rule", "constant delay tau_c = tau_p = phi1, a run of duration_factor x duration_s completes"},
                        {"duration_factor", simulate_options.duration_factor},
                        {"stable_count", stable_count},
                        {"certified_but_diverged", certified_unstable}};
    }
    if (!a.csv_file.empty()) j["csv"] = a.csv_file;
    if (!a.plot_file.empty()) j["plot"] = a.plot_file;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << title << "\n  " << r.BriefReport() << "\n"
              << "  split: k3 = " << FormatNumber(options.k3_fraction) << " k, k1 : k2 chosen for the best margin\n";
    if (a.simulate)
      std::cout << "  simulated: " << stable_count << " of " << r.points.size() << " points stable at tau = phi1 = "
                << FormatNumber(a.delay_max_ms) << " ms (constant) over " << FormatNumber(simulate_options.duration_factor)
                << " x duration_s; " << certified_unstable << " certified point(s) diverged\n";
    if (r.alpha_n <= 100 && r.k_n <= 100) PrintMap(r, stable, std::cout);
    if (!a.csv_file.empty()) std::cout << "  wrote " << a.csv_file << "\n";
    if (!a.plot_file.empty()) std::cout << "  wrote " << a.plot_file << "\n";
  }
  return r.certified_count > 0 ? kExitCertified : kExitNotCertified;
}

}  // namespace ofbverify
