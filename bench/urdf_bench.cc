// URDF plant benchmark (issue 9 §4): median wall time of one 20 s run of the PUMA 560 scenario
// (6 joints, N = 5, the default step) on one core; the URDF two-link arm against the built-in
// arm (the same Table I row 2 run, interleaved, one benchmark run); and the cost of the 6-joint
// plant's right-hand side pieces (M(q) with its Cholesky factor, C qd + G by RNE). Times are the
// calling thread's CPU time (Simulate runs in it), less disturbed than wall time on a shared
// machine; the wall-time medians are printed beside them.
//   build/bin/urdf-bench [--repeats 21]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "ofbtune/error.h"
#include "ofbtune/io/scenario_file.h"
#include "ofbtune/model/plant.h"
#include "ofbtune/simulation/simulator.h"

using namespace ofbtune;

namespace {
double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double ThreadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}
// One run: its thread CPU time, s; its wall time in *wall.
double Run(const Scenario& s, double* wall, long* steps = nullptr) {
  const double start = ThreadSeconds();
  SimulationSummary r = Simulate(s);
  const double cpu = ThreadSeconds() - start;
  *wall = r.wall_time_s;
  if (steps) *steps = r.steps;
  return cpu;
}
std::string Source(const std::string& relative) { return std::string(OFBTUNE_SOURCE_DIR) + "/" + relative; }

// Median microseconds of one Acceleration (new q each call: M, its factor and RNE) of a plant.
double AccelerationMicroseconds(const Plant& plant, int calls) {
  const int n = plant.dof();
  double q[8] = {}, qd[8], tau[8], qdd[8];
  for (int j = 0; j < n; ++j) qd[j] = 0.1 * (j + 1), tau[j] = 1.0;
  std::vector<double> times;
  for (int r = 0; r < 9; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) {
      q[i % n] += 1e-3;
      plant.Acceleration(q, qd, tau, qdd);
    }
    times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() / calls);
  }
  return Median(times);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"URDF plant benchmark: the PUMA 560 run, the URDF vs built-in two-link arm, the 6-joint RHS"};
  int repeats = 21;
  app.add_option("--repeats", repeats, "Runs per median (default 21)")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  try {
    const Scenario puma = LoadScenarioFile(Source("scenarios/robots/puma560.toml"));
    const Scenario urdf_arm = LoadScenarioFile(Source("scenarios/robots/two_link_arm.toml"));
    const Scenario arm = LoadScenarioFile(Source("scenarios/paper/table1-row2.toml"));
    std::vector<double> t_puma, t_urdf, t_arm, w_puma, w_urdf, w_arm;
    long steps = 0;
    double wall = 0.0;
    for (int i = 0; i < repeats; ++i) {
      t_puma.push_back(Run(puma, &wall, &steps));
      w_puma.push_back(wall);
      t_urdf.push_back(Run(urdf_arm, &wall));
      w_urdf.push_back(wall);
      t_arm.push_back(Run(arm, &wall));
      w_arm.push_back(wall);
    }
    std::printf("PUMA 560, 6 joints, N = %d, 20 s, RK4 %.2f ms step (%ld steps): median %.1f ms CPU, %.1f ms wall "
                "(target <= 60 ms)\n",
                puma.observer.hidden_neurons, StepFor(puma) * 1e3, steps, Median(t_puma) * 1e3, Median(w_puma) * 1e3);
    std::printf("two-link arm, Table I row 2: URDF %.1f ms, built-in %.1f ms CPU: ratio %.2f (wall %.1f / %.1f ms; "
                "target <= 3)\n",
                Median(t_urdf) * 1e3, Median(t_arm) * 1e3, Median(t_urdf) / Median(t_arm), Median(w_urdf) * 1e3,
                Median(w_arm) * 1e3);
    const auto plant = MakePlant(puma.plant);
    std::printf("PUMA 560 plant Acceleration (M(q) + Cholesky + RNE, new q each call): %.2f us\n",
                AccelerationMicroseconds(*plant, 20000));
  } catch (const InputError& e) {
    std::fprintf(stderr, "urdf-bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
