// `ofbtune tune [SCENARIO.toml...] [--delay SPEC] [--mismatch F] [--certify] [-o GAINS.json] ...`
// (issue 4; usage in README.md ("`ofbtune tune`")). Parses the command line into TuningOptions, builds the
// TuningProblem, runs the NLopt adapter with a progress line and the Ctrl-C / SIGTERM flag,
// certifies the result with the Ipopt certifier and writes the outputs (all or none, at the end;
// checked before the search).
#include "tune_command.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ofbtune/io/files.h"
#include "ofbtune/error.h"
#include "ofbtune_cli/gnuplot.h"
#include "ofbtune_cli/interrupt.h"
#include "ofbtune/ipopt/certifier.h"
#include "ofbtune/nlopt/tuner.h"
#include "ofbtune/io/number_list.h"
#include "ofbtune/io/scenario_file.h"
#include "ofbtune/tuning/options.h"
#include "ofbtune/tuning/problem.h"
#include "ofbtune/tuning/summary.h"

namespace ofbtune {
namespace {

/// "LO:HI" or "LO,HI" -> bounds (validated later by TuningOptions::Validate).
ParameterBounds ParseBounds(const std::string& text, const std::string& flag) {
  auto sep = text.find_first_of(":,");
  Require(sep != std::string::npos, flag + " '" + text + "': expected LO:HI (e.g. 0.5:60)");
  try {
    size_t used_lo = 0, used_hi = 0;
    std::string lo = text.substr(0, sep), hi = text.substr(sep + 1);
    ParameterBounds b{std::stod(lo, &used_lo), std::stod(hi, &used_hi)};
    Require(used_lo == lo.size() && used_hi == hi.size(), "");
    return b;
  } catch (const std::exception&) {
    throw InputError(flag + " '" + text + "': expected two numbers LO:HI (e.g. 0.5:60)");
  }
}

std::vector<double> ParseList(const std::string& text, const std::string& flag) {
  return ParseNumberList(text, [&](const std::string&) {
    return flag + " '" + text + "': expected comma-separated fractions (e.g. -0.3,0.3)";
  });
}

class Progress {
 public:
  Progress(bool quiet, double max_time_s)
      : quiet_(quiet), tty_(::isatty(::fileno(stderr)) == 1), max_time_s_(max_time_s), start_(Clock::now()) {}

  void Update(const EvaluationRecord& r, const TuningSummary& s) {
    if (quiet_) return;
    double elapsed = Seconds(Clock::now() - start_);
    bool last = r.index >= s.budget;
    if (!tty_) {
      // Plain periodic lines: every 10 % of the budget or every 10 s.
      int every = std::max(1, s.budget / 10);
      if (!(r.index % every == 0 || last || elapsed - last_print_ >= 10.0)) return;
      last_print_ = elapsed;
    }
    double eta = r.index > 0 ? elapsed / r.index * (s.budget - r.index) : 0.0;
    if (max_time_s_ > 0.0) eta = std::min(eta, std::max(0.0, max_time_s_ - elapsed));
    char line[256];
    std::snprintf(line, sizeof line, "tune: %d/%d evaluations (%s), best cost %s, elapsed %.1f s, ETA %.0f s",
                  r.index, s.budget, r.stage.c_str(),
                  std::isfinite(r.best_cost) ? FormatNumber(r.best_cost).c_str() : "none yet", elapsed, eta);
    if (tty_) {
      std::fprintf(stderr, "\r%-110s", line);
      dirty_ = true;
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
  }
  void Finish() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }
  void Note(const std::string& text) {
    if (quiet_) return;
    Finish();
    std::fprintf(stderr, "tune: %s\n", text.c_str());
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }
  bool quiet_, tty_;
  double max_time_s_;
  Clock::time_point start_;
  double last_print_ = -1e9;
  bool dirty_ = false;
};

std::string PlotScript(const TuningSummary& s) {
  std::ostringstream d;
  d.precision(12);
  d << "$history << EOD\n";
  for (const auto& r : s.history)
    if (std::isfinite(r.best_cost)) d << r.index << " " << r.best_cost << " " << r.cost << "\n";
  d << "EOD\n";
  d << "set title 'ofbtune tune: best cost vs evaluations (" << ToString(s.aggregation) << " over the set)'\n"
    << "set xlabel 'evaluation'\nset ylabel 'cost'\nset logscale y\nset grid\n"
    << "plot $history using 1:3 with points pt 7 ps 0.5 lc rgb '#999999' title 'candidate', "
    << "$history using 1:2 with steps lw 2 lc rgb '#c00000' title 'best so far'\n";
  return d.str();
}

/// The size limit applies to the option file that CLI11 reads itself (--config FILE).
void CheckConfigFile(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) CheckInputFileSize(argv[i + 1], "--config");
    if (a.rfind("--config=", 0) == 0) CheckInputFileSize(a.substr(9), "--config");
  }
}

/// weakly_canonical, with its failures (e.g. a name too long) as bad input naming the flag.
std::filesystem::path CanonicalPath(const std::string& path, const std::string& flag) {
  try {
    return std::filesystem::weakly_canonical(path);
  } catch (const std::filesystem::filesystem_error& e) {
    throw InputError(flag + " '" + path.substr(0, 200) + (path.size() > 200 ? "..." : "") + "': " + e.code().message());
  }
}

}  // namespace

int RunTune(int argc, char** argv) {
  // Installed first: a Ctrl-C / SIGTERM while the input is read stops before the first evaluation.
  InterruptGuard interrupt_guard;
  CLI::App app{"ofbtune tune: search alpha, k (split and omega, psi from the best margin of (21)) and optionally "
               "the adaptation gains of the paper's controller for a delay spec, robust over plant-delay mismatch, "
               "optionally certified by Theorem 1; export the gains.",
               "ofbtune tune"};
  TuningOptions o;
  std::vector<std::string> files;
  std::string delay_spec, alpha_bounds, k_bounds, gamma_w_bounds, gamma_v_bounds, magnitude_variants,
      offset_variants, aggregation = "worst", delay_set = "box", output, toml_path, history_path, plot_path;
  double mismatch = -1.0, duration = 0.0, search_duration = 0.0, max_torque = 0.0, phi1_ms = -1.0, phi2 = -1.0;
  bool json = false, quiet = false;
  long long seed = 1;

  app.add_option("scenarios", files, "Scenario TOML files: the base scenarios (plant, trajectory, observer, gains)")
      ->check(CLI::ExistingFile);
  app.add_option("--delay", delay_spec,
                 "Delay spec replacing the scenarios' delay: sinusoid:AMP_MS,FREQ_RAD_S,OFFSET_MS or constant:MS "
                 "(with no scenario file: the paper's plant)");
  app.add_option("--mismatch", mismatch,
                 "Table II mismatch set: plant delay magnitude -F and +F, offset +F (e.g. 0.3)");
  app.add_option("--magnitude-variants", magnitude_variants, "Plant-delay magnitude fractions, e.g. -0.3,0.3");
  app.add_option("--offset-variants", offset_variants, "Plant-delay offset fractions, e.g. 0.3");
  app.add_option("--duration", duration, "Override every scenario's duration, s");
  app.add_option("--search-duration", search_duration, "Duration during the search only, s (final runs: full)");
  app.add_option("--divergence-probe", o.divergence_probe_fraction,
                 "Run the first F of each scenario first; skip the full runs if one diverges (default 0.1; 0 = off)");
  app.add_option("--long-run-factor", o.long_run_factor,
                 "Also run the tuned gains F x the duration to catch slow instabilities (default 2; 0 = off)");
  app.add_flag("--allow-plant-variants", o.allow_plant_variants,
               "Allow scenario files with different plant parameters (same model and trajectory)");
  app.add_option("--alpha", alpha_bounds, "Bounds of alpha, LO:HI (default 0.5:200)");
  app.add_option("--k", k_bounds, "Bounds of k = k1 + k2 + k3, LO:HI (default 5:2000)");
  app.add_flag("--tune-adaptation", o.tune_adaptation, "Also search Gamma_w, Gamma_v1, Gamma_v2 (log space)");
  app.add_option("--gamma-w", gamma_w_bounds, "Bounds of Gamma_w, LO:HI (default 1:1e5)");
  app.add_option("--gamma-v", gamma_v_bounds, "Bounds of Gamma_v1 and Gamma_v2, LO:HI (default 1:1e4)");
  app.add_option("--k3-fraction", o.k3_fraction, "k3 = F k (default 0.01)");
  app.add_option("--weight-estimation", o.weight_estimation, "Weight of RMS estimation deg/s in the cost (default 1)");
  app.add_option("--weight-torque", o.weight_torque, "Weight of RMS torque N m in the cost (default 0)");
  app.add_option("--aggregation", aggregation, "worst (default) or mean over the scenario set");
  app.add_option("--max-torque", max_torque, "Peak torque limit per joint, N m (default: the scenario's torque_limit)");
  app.add_flag("--certify", o.certify, "Only accept gains that Theorem 1 certifies; confirm with Ipopt");
  app.add_option("--min-margin", o.min_margin, "Required margin of (21) in --certify mode (default 1e-3)");
  app.add_option("--delay-set", delay_set, "Certificate delay set: box (default) or curve (the profile's curve)");
  app.add_flag("--run-window-only", o.certify_run_window_only,
               "Certify over the delays the runs reach in [0, duration] only, not the controller delay's whole range "
               "(the report says \"certified over the first T s only\")");
  app.add_option("--phi1-ms", phi1_ms, "Certificate box: max delay, ms (default: from the controller delay)");
  app.add_option("--phi2", phi2, "Certificate box: max |d tau/dt| (default: from the controller delay)");
  app.add_option("--algorithm", o.algorithm,
                 "Global stage: " + TuningAlgorithmList(true) + " (default GN_CRS2_LM; GN_ISRES with --certify)");
  app.add_option("--local", o.local_algorithm,
                 "Local polish: " + TuningAlgorithmList(false) + ", none (default LN_BOBYQA; LN_COBYLA with --certify)");
  app.add_option("--evaluations", o.max_evaluations, "Budget of candidate evaluations (default 200)");
  app.add_option("--max-time", o.max_time_s, "Wall-time budget of the search, s (default: none)");
  app.add_option("--global-fraction", o.global_fraction, "Share of the budget for the global stage (default 0.6)");
  app.add_option("--population", o.population, "Population of the global stage (default: NLopt's)");
  app.add_option("--seed", seed, "Seed (nlopt::srand); same seed + budget = same gains (default 1)");
  app.add_option("--threads", o.threads, "Threads simulating one candidate's scenarios (default 0 = all cores)");
  app.add_option("-o,--output", output, "Write the gains JSON (with metadata) here");
  app.add_option("--toml", toml_path, "Write the [gains] TOML table here");
  app.add_option("--history", history_path, "Write every evaluation to this CSV file");
  app.add_option("--plot", plot_path, "Draw best cost vs evaluations to this PNG (gnuplot)");
  app.add_flag("--json", json, "Print a machine-readable summary (JSON) instead of the table");
  app.add_flag("-q,--quiet", quiet, "No progress on stderr");
  app.add_flag("--allow-long-runs", o.allow_long_runs,
               "Accept runs beyond 1e8 integration steps / samples each (README \"Limits\")");
  app.set_config("--config", "", "Read options from a TOML/INI file (key = value, same names as the flags)");
  app.footer("Exit status: 0 ok, 1 nothing certifiable (--certify), 2 bad input (nothing written), 3 Ipopt did not "
             "confirm (--certify), 4 optimiser failure, 70 internal error, 130 interrupted by Ctrl-C / SIGTERM (best "
             "gains so far written, marked interrupted; nothing before the first evaluation).");
  CheckConfigFile(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  // ---- Everything about the input is checked before the search starts. ----
  Require(!files.empty() || !delay_spec.empty(), "give scenario files and/or --delay SPEC (see --help)");
  Require(seed >= 0, "--seed " + std::to_string(seed) + ": must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  if (!alpha_bounds.empty()) o.alpha = ParseBounds(alpha_bounds, "--alpha");
  if (!k_bounds.empty()) o.k = ParseBounds(k_bounds, "--k");
  if (!gamma_w_bounds.empty()) o.gamma_w = ParseBounds(gamma_w_bounds, "--gamma-w");
  if (!gamma_v_bounds.empty()) o.gamma_v = ParseBounds(gamma_v_bounds, "--gamma-v");
  if (app.count("--mismatch")) SetTableIIMismatch(mismatch, "--mismatch", &o);
  if (!magnitude_variants.empty()) o.magnitude_variants = ParseList(magnitude_variants, "--magnitude-variants");
  if (!offset_variants.empty()) o.offset_variants = ParseList(offset_variants, "--offset-variants");
  if (app.count("--duration")) o.duration_s = duration;
  if (app.count("--search-duration")) o.search_duration_s = search_duration;
  if (app.count("--max-torque")) o.max_torque_Nm = max_torque;
  if (app.count("--phi1-ms")) o.phi1_s = phi1_ms / 1000.0;
  if (app.count("--phi2")) o.phi2 = phi2;
  o.aggregation = ParseAggregation(aggregation, "--aggregation");
  o.delay_set = ParseDelaySetKind(delay_set, "--delay-set");
  o.Validate();

  std::vector<Scenario> files_read;
  for (const auto& f : files) files_read.push_back(LoadScenarioFile(f));
  const std::vector<Scenario> base = TuningBaseScenarios(std::move(files_read), delay_spec);
  TuningProblem problem(base, o);

  // One file per output, and none of them an input (a scenario file would be overwritten). The
  // outputs are written together at the end, all or none.
  OutputSet outputs;
  std::vector<std::pair<std::filesystem::path, std::string>> taken;
  for (const auto& f : files) taken.push_back({CanonicalPath(f, "scenario file"), "the scenario file"});
  for (const auto& [path, flag] : std::vector<std::pair<std::string, std::string>>{
           {output, "-o"}, {toml_path, "--toml"}, {history_path, "--history"}, {plot_path, "--plot"}}) {
    if (path.empty()) continue;
    const std::filesystem::path canonical = CanonicalPath(path, flag);
    for (const auto& [other, what] : taken)
      Require(canonical != other, "output file '" + path + "' (" + flag + ") is also " + what + ": give another path");
    taken.push_back({canonical, "given to " + flag});
    outputs.Add(path, flag);
  }
  if (!plot_path.empty())
    Require(GnuplotAvailable(), "--plot needs gnuplot: sudo apt-get install gnuplot-nox (or ./scripts/install-deps.sh)");

  // ---- The search. ----
  Progress progress(quiet, o.max_time_s);
  progress.Note(std::to_string(problem.scenarios().size()) + " scenario(s), " + std::to_string(problem.dimension()) +
                "-dimensional search, budget " + std::to_string(o.max_evaluations) + " evaluations" +
                (o.certify ? ", certified mode" : ""));
  // Decided before the search and said in its first lines (even with -q: it is not progress).
  if (!problem.step_note().empty()) std::fprintf(stderr, "tune: note: %s\n", problem.step_note().c_str());
  TuningCallbacks callbacks;
  callbacks.on_evaluation = [&](const EvaluationRecord& r, const TuningSummary& s) { progress.Update(r, s); };
  callbacks.should_stop = [] { return Interrupted(); };
  callbacks.cancel_runs = &InterruptFlag();
  callbacks.on_final_stage = [&](const std::string& what) { progress.Note(what); };
  callbacks.certifier = [&](const Gains& g, const DelaySet& set) { return CertifyRecord(g, set, CertificateOptionsFor(o)); };
  TuningSummary summary;
  try {
    summary = Tune(problem, callbacks);
  } catch (...) {
    progress.Finish();
    throw;
  }
  progress.Finish();
  if (Interrupted() && !summary.interrupted && summary.found &&
      (summary.termination == TuningTermination::kConverged || summary.termination == TuningTermination::kMaxEvaluations ||
       summary.termination == TuningTermination::kMaxTime)) {
    // Ctrl-C after the search, during the final re-simulation: that finished, so the result is
    // complete; it is reported and written like any interrupted run.
    summary.interrupted = true;
    summary.termination = TuningTermination::kInterrupted;
    summary.message = "interrupted during the final re-simulation (the search had finished: " + summary.message + ")";
  }

  // ---- Outputs (all or none). ----
  if (summary.exportable()) {
    if (!output.empty()) outputs.Stage(output, summary.GainsFileJson().dump(2) + "\n");
    if (!toml_path.empty()) outputs.Stage(toml_path, GainsToToml(summary.gains));
  }
  if (!history_path.empty() && !summary.history.empty()) outputs.Stage(history_path, summary.HistoryCsv(problem.parameter_names()));
  if (!plot_path.empty() && !summary.history.empty())
    outputs.StageWith(plot_path, [&](const std::string& temp) { RenderGnuplot(PlotScript(summary), temp, 900, 600); });
  outputs.Commit();

  if (json) {
    std::cout << summary.ToJson().dump(2) << "\n";
  } else {
    std::cout << summary.FullReport();
    if (summary.exportable() && !output.empty()) std::cout << "gains written to " << output << "\n";
  }
  if (summary.termination == TuningTermination::kFailure) {
    std::cerr << "tune: FAILED: " << summary.message << "; nothing exported\n";
  } else if (!summary.exportable() && summary.certify) {
    std::cerr << "\n*** ofbtune tune: NO CERTIFIED GAINS: " << summary.message << " ***\n\n";
  } else if (summary.certificate.available && !summary.certificate.certified && !summary.certify) {
    std::cerr << "tune: note: the tuned gains are NOT certified by Theorem 1 over the delay set (Ipopt margin "
              << FormatNumber(summary.certificate.margin) << "); use --certify for certified gains\n";
  }
  if (summary.long_run_diverged)
    std::cerr << "tune: WARNING: the tuned gains diverge in the long-run check (" << summary.long_run_first_divergence
              << "); they sit too close to the stability edge of the mismatch set\n";
  if (summary.interrupted) std::cerr << "tune: interrupted; the best gains so far were reported"
                                     << (summary.exportable() && !output.empty() ? " and written (metadata.interrupted = true)" : "")
                                     << "\n";
  return summary.ExitStatus();
}

}  // namespace ofbtune
