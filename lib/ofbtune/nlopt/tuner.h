#pragma once
// The NLopt adapter of `ofbtune tune`: a global derivative-free stage, then a local
// polish, on a TuningProblem; in certified mode with the constraint best-margin(21) >= min_margin
// (ISRES / COBYLA take it directly, other algorithms are wrapped in AUGLAG). No NLopt header
// here: only the .cc includes <nlopt.hpp>.
#include <atomic>
#include <functional>

#include "ofbtune/tuning/problem.h"
#include "ofbtune/tuning/summary.h"

namespace ofbtune {

struct TuningCallbacks {
  /// Called after every candidate evaluation (progress line, live history).
  std::function<void(const EvaluationRecord& record, const TuningSummary& so_far)> on_evaluation;
  /// Polled before every evaluation; returning true stops the search (SIGINT): the best so far
  /// is still re-simulated, certified and reported, marked interrupted.
  std::function<bool()> should_stop;
  /// Issues the certificate of the final gains (the Ipopt certifier in `ofbtune tune`). Absent:
  /// no certificate (certified mode then ends in kCertificateNotConfirmed).
  std::function<CertificateRecord(const Gains& gains, const DelaySet& set)> certifier;
  /// Called when the search is over and the final re-simulation of the best gains starts
  /// (which is not interrupted by should_stop: its results are what gets reported).
  std::function<void(const std::string& what)> on_final_stage;
  /// Optional: also stops the simulations of the candidate being evaluated (a long accepted run
  /// stops at once, not at the next evaluation); that candidate is then void: not counted, not
  /// recorded, never the best. The flag should_stop reads, typically.
  const std::atomic<bool>* cancel_runs = nullptr;
};

/// Runs the search (start point, global stage, local polish), re-simulates the best gains and
/// the base gains on the full scenario set and certifies the result. Never throws for an
/// optimiser failure (that is a termination); throws InputError for invalid input.
/// Reproducible: the same options (seed, budget) give the same gains for any thread count
/// (unless max_time_s cuts the search). `problem` is not changed (certified mode searches a
/// restricted copy), so two calls on the same problem search the same box.
TuningSummary Tune(const TuningProblem& problem, const TuningCallbacks& callbacks = {});

}  // namespace ofbtune
