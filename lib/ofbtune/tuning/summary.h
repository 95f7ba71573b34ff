#pragma once
// The result of `ofbtune tune`, Ceres-style: why it stopped, what it found, the before /
// after figures of every scenario and the certificate, with a one-line and a full report, and
// the gains file (JSON with metadata) it exports.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "ofbtune/certificate/certificate.h"
#include "ofbtune/model/gains.h"
#include "ofbtune/simulation/simulator.h"
#include "ofbtune/tuning/options.h"
#include "ofbtune/tuning/problem.h"

namespace ofbtune {

enum class TuningTermination {
  kConverged,               ///< the local stage met its tolerance before the budget
  kMaxEvaluations,          ///< the evaluation budget was used
  kMaxTime,                 ///< max_time_s was reached
  kInterrupted,             ///< SIGINT (or the caller) stopped it; best so far is reported
  kNothingCertifiable,      ///< certified mode: no candidate meets the margin; nothing exported
  kCertificateNotConfirmed, ///< certified mode: Ipopt did not confirm the best candidate
  kFailure,                 ///< the optimiser failed (message says how)
};
const char* ToString(TuningTermination termination);

/// One row of the history (every candidate evaluation).
struct EvaluationRecord {
  int index = 0;            ///< 1-based
  std::string stage;        ///< "start", "global", "local"
  double elapsed_s = 0.0;
  std::vector<double> x;
  Gains gains;
  double cost = 0.0;
  double margin = 0.0;
  bool certifiable = false;
  bool diverged = false;
  double best_cost = 0.0;   ///< best accepted cost so far (certifiable ones only when certifying)
};

/// Before / after figures of one scenario of the set.
struct ScenarioComparison {
  std::string name;
  SimulationSummary before, after;  ///< the scenario's own gains, the tuned gains (full duration)
  double cost_before = 0.0, cost_after = 0.0;
};

struct TuningSummary {
  TuningTermination termination = TuningTermination::kFailure;
  std::string message;        ///< human sentence: why it stopped
  bool interrupted = false;
  bool certify = false;
  std::string global_algorithm, local_algorithm;  ///< as run (e.g. "AUGLAG(GN_CRS2_LM)")
  int evaluations = 0;
  int budget = 0;
  double wall_time_s = 0.0;
  std::uint64_t seed = 0;
  int threads = 0;
  Aggregation aggregation = Aggregation::kWorst;
  DelaySet delay_set;
  std::optional<CertifiableScan> scan;  ///< certified mode
  std::vector<EvaluationRecord> history;

  bool found = false;          ///< a candidate to report (certifiable ones only when certifying)
  Gains start_gains;           ///< the base scenario's gains
  Gains gains;                 ///< the tuned gains (valid when found)
  double start_search_cost = 0.0, best_search_cost = 0.0;  ///< at the search duration
  double cost_before = 0.0, cost_after = 0.0;             ///< full duration, final re-simulation
  double fast_margin = 0.0;    ///< best margin of (21) at the tuned gains (fast evaluator)
  std::vector<ScenarioComparison> scenarios;
  bool any_diverged_after = false;
  /// Long-run check (TuningOptions::long_run_factor): the tuned gains over factor x duration.
  double long_run_factor = 0.0;     ///< 0 = not run
  bool long_run_diverged = false;   ///< some scenario diverged in the long run
  std::string long_run_first_divergence;  ///< "scenario at t = ... s" when it did
  bool has_torque_limit = false;       ///< a peak-torque constraint applied (--max-torque or the scenario's)
  double torque_violation_after = 0.0; ///< max_j peak_j / limit_j - 1 over the set (<= 0: satisfied)
  CertificateRecord certificate;
  std::string certificate_unavailable;  ///< why no certificate could be evaluated (empty: it could)
  /// Scenarios of the set whose plant delay differs from the controller's (Table II mismatch
  /// variants). Theorem 1 assumes tau_p = tau_c: the certificate covers the nominal delay only,
  /// and the report and the metadata say so when this is > 0.
  int mismatch_variants = 0;
  /// Scenarios of the set with a sampled true plant (plant uncertainty; Theorem 1 is for the
  /// known M: the certificate covers none of them), and the uncertainty they were drawn from.
  int plant_samples = 0;
  std::string uncertainty;  ///< e.g. "8 plant samples (sobol) of friction_scale [0.5, 1.5]"; empty: none
  double cvar_level = 0.9;  ///< of Aggregation::kCvar
  int joints = 0;           ///< n of the plant (condition (21) does not depend on it)

  /// The gains may be exported: found, and (certified mode) confirmed by Ipopt.
  bool exportable() const;
  /// Exit status of `ofbtune tune`: 0 ok, 1 nothing certifiable, 3 certificate not confirmed,
  /// 4 optimiser failure (nothing exported), 130 interrupted (best so far written).
  int ExitStatus() const;

  std::string BriefReport() const;  ///< one line
  std::string FullReport() const;   ///< the before/after table and the certificate line
  /// The machine-readable summary (`--json`).
  nlohmann::json ToJson() const;
  /// The gains file: GainsToJson(gains) plus "metadata" (scenarios, aggregation, cost, RMS
  /// figures, certificate, algorithm, evaluations, seed, tool version, interrupted).
  nlohmann::json GainsFileJson() const;
  /// The history as CSV (header + one line per evaluation).
  std::string HistoryCsv(const std::vector<std::string>& parameter_names) const;
};

}  // namespace ofbtune
