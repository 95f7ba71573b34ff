// `ofbtune simulate SCENARIO.toml... [--gains G.json] [--integrator rk4|cvode] [--step-s S]
//  [--json] [--csv FILE] [--plot FILE.png] [--threads N] [--baseline B.json | --write-baseline B.json]`
#include "simulate_command.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ofbtune/campaign/baseline.h"
#include "ofbtune/io/files.h"
#include "ofbtune/error.h"
#include "ofbtune_cli/exit_status.h"
#include "ofbtune_cli/gnuplot.h"
#include "ofbtune_cli/interrupt.h"
#include "ofbtune/io/scenario_file.h"
#include "ofbtune/simulation/simulator.h"
#include "ofbtune/simulation/summary_json.h"

namespace ofbtune {
namespace {

std::string Cells(const std::vector<double>& v, int width, int precision, bool invalid = false) {
  std::string out;
  char buffer[64];
  for (double x : v) {
    if (invalid)
      std::snprintf(buffer, sizeof buffer, "%*s", width, "-");  // no figures for a diverged run
    else
      std::snprintf(buffer, sizeof buffer, "%*.*f", width, precision, x);
    out += buffer;
  }
  return out;
}

const char* StatusCell(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted: return "ok";
    case SimulationStatus::kDiverged: return "DIVERGED";
    case SimulationStatus::kIntegratorFailed: return "FAILED";
    case SimulationStatus::kInterrupted: return "INTERRUPTED";
  }
  return "?";
}

std::string Table(const std::vector<SimulationSummary>& results) {
  std::ostringstream s;
  char line[768];
  int w = 8;
  for (const auto& r : results) w = std::max<int>(w, static_cast<int>(r.scenario.size()));
  std::snprintf(line, sizeof line, "%-*s %-10s %-19s %-19s %-19s %-19s %8s %9s\n", w, "scenario", "status",
                "rms track (deg)", "rms est (deg/s)", "rms torque (N m)", "peak torque (N m)", "steps", "time (ms)");
  s << line;
  for (const auto& r : results) {
    std::snprintf(line, sizeof line, "%-*s %-10s %-19s %-19s %-19s %-19s %8ld %9.2f\n", w, r.scenario.c_str(),
                  StatusCell(r.status),
                  Cells(r.rms_tracking_deg, 9, 4, r.diverged).c_str(), Cells(r.rms_estimation_deg_per_s, 9, 4, r.diverged).c_str(),
                  Cells(r.rms_torque_Nm, 9, 3, r.diverged).c_str(), Cells(r.peak_torque_Nm, 9, 3, r.diverged).c_str(), r.steps,
                  r.wall_time_s * 1e3);
    s << line;
    if (r.diverged) s << "    " << r.message << "\n";
  }
  return s.str();
}

std::string SeriesCsv(const SimulationSummary& r) {
  std::ostringstream s;
  s.precision(10);
  size_t n = r.rms_tracking_deg.size();
  s << "t_s";
  for (const char* name : {"q", "x_d", "xhat", "xhatdot", "qdot", "u", "tau_u"})
    for (size_t j = 1; j <= n; ++j) s << "," << name << j;
  s << ",tau_c_s,tau_p_s\n";
  for (const auto& row : r.series) {
    s << row.t;
    for (const auto* v : {&row.q, &row.x_d, &row.xhat, &row.xhatdot, &row.qdot, &row.u, &row.torque})
      for (double x : *v) s << "," << x;
    s << "," << row.tau_c << "," << row.tau_p << "\n";
  }
  return s.str();
}

// Draws the series into `png` (a temp path of the command's OutputSet); the data file beside it
// lives only while gnuplot runs.
void Plot(const SimulationSummary& r, const std::string& png) {
  const std::string data = png + ".data.csv";
  WriteFileAtomically(data, SeriesCsv(r));
  const size_t n = r.rms_tracking_deg.size();
  // Columns (1-based): 1 t, q 2.., x_d 2+n.., xhat 2+2n, xhatdot 2+3n, qdot 2+4n, u 2+5n, tau_u 2+6n, tau_c, tau_p.
  auto col = [&](int block, size_t j) { return std::to_string(2 + block * n + j); };
  std::ostringstream g;
  g << "set datafile separator ','\nset multiplot layout 4,1 title '" << r.scenario << "'\nset grid\nset key right top\n";
  g << "set ylabel 'q - x_d (deg)'\nplot ";
  for (size_t j = 0; j < n; ++j)
    g << (j ? ", " : "") << "'" << data << "' every ::1 using 1:(($" << col(0, j) << "-$" << col(1, j)
      << ")*57.29577951308232) with lines title 'joint " << j + 1 << "'";
  g << "\nset ylabel 'qdot - xhatdot (deg/s)'\nplot ";
  for (size_t j = 0; j < n; ++j)
    g << (j ? ", " : "") << "'" << data << "' every ::1 using 1:(($" << col(4, j) << "-$" << col(3, j)
      << ")*57.29577951308232) with lines title 'joint " << j + 1 << "'";
  g << "\nset ylabel 'tau_u (N m)'\nplot ";
  for (size_t j = 0; j < n; ++j)
    g << (j ? ", " : "") << "'" << data << "' every ::1 using 1:" << col(6, j) << " with lines title 'joint " << j + 1 << "'";
  g << "\nset ylabel 'delay (ms)'\nset xlabel 't (s)'\nplot '" << data << "' every ::1 using 1:($" << 2 + 7 * n
    << "*1e3) with lines title 'tau_c', '" << data << "' every ::1 using 1:($" << 3 + 7 * n
    << "*1e3) with lines dashtype 2 title 'tau_p'\nunset multiplot\n";
  try {
    RenderGnuplot(g.str(), png);
  } catch (...) {
    std::remove(data.c_str());
    throw;
  }
  std::remove(data.c_str());
}

}  // namespace

int RunSimulate(int argc, char** argv) {
  CLI::App app{"Simulate the paper's closed loop (DNN observer, filter, predictor-like PD controller, delayed "
               "input) for one or more scenario files and print RMS tracking, estimation and torque figures."};
  app.name("ofbtune simulate");
  std::vector<std::string> files;
  std::string gains_path, integrator, csv_path, plot_path, baseline_path, write_baseline_path;
  Tolerance tolerance;
  double step_s = 0.0;
  bool json = false, allow_long_runs = false;
  int threads = 1;
  app.add_option("scenarios", files, "Scenario TOML files (one row each)")->required()->check(CLI::ExistingFile);
  app.add_option("--gains", gains_path, "Gains JSON file (as exported by `ofbtune tune`); overrides [gains]");
  app.add_option("--integrator", integrator, "rk4 (fixed step, default) or cvode (adaptive reference)");
  app.add_option("--step-s", step_s, "RK4 step / CVODE max step in seconds (default: automatic)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--json", json, "Print JSON (one object, or an array for several scenarios)");
  app.add_option("--csv", csv_path, "Write the time series of the (single) scenario to this CSV file");
  app.add_option("--plot", plot_path, "Draw tracking error, estimation error, torque and delay to this PNG (gnuplot)");
  app.add_option("--threads", threads, "Threads for several scenarios (results do not depend on it)")
      ->check(CLI::Range(1, 256));
  app.add_option("--baseline", baseline_path,
                 "Compare every figure with this baseline (from --write-baseline); exit 1 on a regression");
  app.add_option("--write-baseline", write_baseline_path, "Store the runs' figures as a baseline JSON file");
  app.add_option("--abs-tol", tolerance.abs_tol, "Baseline: absolute tolerance per figure (default 1e-9)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rel-tol", tolerance.rel_tol, "Baseline: relative tolerance per figure (default 1e-6)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--allow-long-runs", allow_long_runs,
               "Run beyond the limits of 1e8 integration steps / samples per run and 1e7 recorded rows (README "
               "\"Limits\"); progress on stderr, Ctrl-C stops");
  app.footer("Exit status: 0 all runs completed, 1 a run diverged or its integrator failed or a --baseline regression, 2 bad input (nothing "
             "written), 70 internal error, 130 interrupted by Ctrl-C / SIGTERM (nothing written).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    Require(!app.count("--step-s") || (std::isfinite(step_s) && step_s > 0.0),
            "--step-s " + FormatNumber(step_s) + ": must be a finite number of seconds > 0");
    Require(csv_path.empty() || files.size() == 1, "--csv needs exactly one scenario file (got " + std::to_string(files.size()) + ")");
    Require(plot_path.empty() || files.size() == 1, "--plot needs exactly one scenario file (got " + std::to_string(files.size()) + ")");
    OutputSet outputs;  // all written after the runs, or none
    outputs.Add(csv_path, "--csv");
    outputs.Add(plot_path, "--plot");
    outputs.Add(write_baseline_path, "--write-baseline");
    std::vector<FigureRecord> baseline;
    if (!baseline_path.empty()) baseline = ParseBaselineJson(ReadFile(baseline_path), baseline_path);
    if (!plot_path.empty())
      Require(GnuplotAvailable(), "--plot needs gnuplot: sudo apt-get install gnuplot-nox (or ./scripts/install-deps.sh)");
    std::optional<IntegratorMethod> method;
    if (!integrator.empty()) method = ParseIntegratorMethod(integrator, "--integrator");
    std::vector<Scenario> scenarios;
    std::optional<Gains> gains;
    if (!gains_path.empty()) gains = ReadGainsFile(gains_path);
    for (const auto& f : files) {
      Scenario s = LoadScenarioFile(f);
      if (gains) s.gains = *gains;
      if (method) s.integrator.method = *method;
      if (step_s > 0.0) s.integrator.step_s = step_s;
      s.Validate();
      scenarios.push_back(std::move(s));
    }
    SimulationOptions options;
    options.record_series = !csv_path.empty() || !plot_path.empty();
    options.allow_long_runs = allow_long_runs;
    InterruptGuard interrupt_guard;  // Ctrl-C / SIGTERM: the runs stop, nothing is written
    options.cancel = &InterruptFlag();
    std::mutex progress_mutex;
    options.progress = [&](double t, double duration) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      std::fprintf(stderr, "simulate: t = %s of %s s (%.0f %%), Ctrl-C stops\n", FormatNumber(t).c_str(),
                   FormatNumber(duration).c_str(), 100.0 * t / duration);
    };
    auto results = SimulateBatch(scenarios, threads, options);
    bool interrupted = Interrupted();
    bool baseline_regressions = false;
    for (const auto& r : results) interrupted = interrupted || r.status == SimulationStatus::kInterrupted;
    if (!interrupted) {
      if (!csv_path.empty()) outputs.Stage(csv_path, SeriesCsv(results[0]));
      if (!plot_path.empty()) outputs.StageWith(plot_path, [&](const std::string& temp) { Plot(results[0], temp); });
      std::vector<FigureRecord> records;
      for (const auto& r : results) records.push_back(SimulationFigures(r));
      if (!write_baseline_path.empty()) outputs.Stage(write_baseline_path, BaselineJson(records).dump(2) + "\n");
      outputs.Commit();
      if (!baseline_path.empty()) {
        const BaselineComparison cmp = CompareWithBaseline(baseline, records, [&](const std::string&) { return tolerance; });
        std::cerr << "baseline " << baseline_path << ": " << cmp.compared << " run(s) compared, " << cmp.regressions.size()
                  << " regression(s)" << (cmp.missing_in_baseline ? ", " + std::to_string(cmp.missing_in_baseline) + " not in the baseline" : "")
                  << "\n" << FormatRegressions(cmp);
        baseline_regressions = !cmp.regressions.empty();
      }
    }
    if (json) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& r : results) out.push_back(SimulationSummaryJson(r));
      std::cout << (results.size() == 1 ? out[0] : out).dump(2) << "\n";
    } else {
      std::cout << Table(results);
    }
    if (interrupted) {
      std::cerr << "ofbtune simulate: interrupted; no output file written\n";
      return kExitInterrupted;
    }
    if (baseline_regressions) return 1;
    for (const auto& r : results)
      if (r.diverged) return 1;
    return 0;
  } catch (const InputError& e) {
    std::cerr << "ofbtune simulate: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace ofbtune
