// Simulation benchmark (issue 2): median wall time of one 20 s simulation of Table I row 2
// (N = 5) on one core at the default settings the tuner uses, and how far its RMS figures are
// from converged references (CVODE rtol 1e-9 and RK4 at 0.1 ms).
//   build/bin/simulation-bench [--repeats 31] [--scenario FILE]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ofbtune/io/scenario_file.h"
#include "ofbtune/simulation/simulator.h"

using namespace ofbtune;

namespace {
std::vector<double> Figures(const SimulationSummary& r) {
  std::vector<double> v;
  for (const auto* f : {&r.rms_tracking_deg, &r.rms_estimation_deg_per_s, &r.rms_torque_Nm}) v.insert(v.end(), f->begin(), f->end());
  return v;
}
double MaxRelative(const SimulationSummary& a, const SimulationSummary& b) {
  auto x = Figures(a), y = Figures(b);
  double worst = 0.0;
  for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - y[i]) / std::abs(y[i]));
  return worst;
}
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double MedianTime(const Scenario& s, int repeats, SimulationSummary* last) {
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    *last = Simulate(s);
    times.push_back(last->wall_time_s);
  }
  return Median(times);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Median wall time of one simulation and its distance from converged references"};
  int repeats = 31;
  std::string file = std::string(OFBTUNE_SOURCE_DIR) + "/scenarios/paper/table1-row2.toml";
  app.add_option("--repeats", repeats, "Runs per configuration (median reported)")->check(CLI::PositiveNumber);
  app.add_option("--scenario", file, "Scenario file")->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  Scenario base = LoadScenarioFile(file);

  Scenario cvode_ref = base;
  cvode_ref.integrator.method = IntegratorMethod::kCvode;
  cvode_ref.integrator.rtol = 1e-9;
  cvode_ref.integrator.atol = 1e-11;
  SimulationSummary ref_cvode;
  double t_cvode = MedianTime(cvode_ref, std::max(1, repeats / 10), &ref_cvode);
  Scenario rk4_ref = base;
  rk4_ref.integrator.step_s = 1e-4;
  SimulationSummary ref_rk4;
  double t_rk4_fine = MedianTime(rk4_ref, 1, &ref_rk4);

  std::printf("scenario %s (N = %d, %.0f s, samples at %.0f Hz), %d repeats, one thread\n\n", base.name.c_str(),
              base.observer.hidden_neurons, base.duration_s, base.sample_rate_hz, repeats);
  std::printf("%-34s %10s %8s %12s %14s %14s\n", "configuration", "median ms", "steps", "ns per rhs", "vs CVODE 1e-9", "vs RK4 0.1 ms");
  auto row = [&](const char* name, const Scenario& s, int reps) {
    SimulationSummary r;
    double t = MedianTime(s, reps, &r);
    std::printf("%-34s %10.3f %8ld %12.1f %14.2e %14.2e\n", name, t * 1e3, r.steps, t / r.rhs_evaluations * 1e9,
                MaxRelative(r, ref_cvode), MaxRelative(r, ref_rk4));
  };
  row("rk4, default step (tuner)", base, repeats);
  Scenario s = base;
  s.integrator.step_s = 1e-3;
  row("rk4, 1 ms", s, repeats);
  std::printf("%-34s %10.3f %8ld %12s %14s %14.2e\n", "cvode rtol 1e-9 (reference)", t_cvode * 1e3, ref_cvode.steps, "-", "0",
              MaxRelative(ref_cvode, ref_rk4));
  std::printf("%-34s %10.3f %8ld %12s %14.2e %14s\n", "rk4 0.1 ms (reference)", t_rk4_fine * 1e3, ref_rk4.steps, "-",
              MaxRelative(ref_rk4, ref_cvode), "0");
  std::printf("\ndefault step: %.4g ms (min delay %.3g ms, k + 3 alpha = %.4g 1/s)\n", DefaultStep(base) * 1e3,
              base.delay_controller.MinValue(base.duration_s) * 1e3, base.gains.k() + 3 * base.gains.alpha);
  return 0;
}
