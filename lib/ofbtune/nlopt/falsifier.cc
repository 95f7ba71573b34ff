#include "ofbtune/nlopt/falsifier.h"

#include <algorithm>
#include <cassert>
#include <optional>
#include <atomic>
#include <chrono>
#include <exception>
#include <limits>
#include <mutex>
#include <random>
#include <nlopt.hpp>

#include "ofbtune/detail/parallel_for.h"

namespace ofbtune {
namespace {

using Clock = std::chrono::steady_clock;

struct RestartResult {
  int simulations = 0;
  int invalid_runs = 0;
  bool falsified = false;
  bool have_worst = false;
  FalsificationCase worst;
};

/// Shared between the restarts running at once.
struct Shared {
  const FalsificationProblem* problem = nullptr;
  const SearchCallbacks* callbacks = nullptr;
  std::atomic<int> first_violation{0};  ///< the lowest restart index that falsified (stop mode)
  std::atomic<int> simulations{0};      ///< for progress only
  std::mutex progress_mutex;
  Clock::time_point last_progress;
  double best = -std::numeric_limits<double>::infinity();
  std::mutex error_mutex;
  /// The exception of the lowest-index restart that threw (first_failed), rethrown after the join
  /// if the result depends on that restart. The restarts after it stop (their results no longer
  /// count), those before it go on: the outcome is that of the lowest restart that violated or
  /// threw, whichever thread ran what.
  std::exception_ptr error;
  std::atomic<int> first_failed{std::numeric_limits<int>::max()};

  bool Cancelled() const { return callbacks->cancel && callbacks->cancel->load(); }
  void Fail(int index, std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (index < first_failed.load()) {
      error = e;
      first_failed = index;
    }
  }
  /// True if restart `index` no longer counts: a restart before it threw, or (stop mode) violated.
  bool Superseded(int index) const {
    return first_failed.load() < index || (!problem->options().maximize && first_violation.load() < index);
  }
  void Progress(double robustness) {
    const int done = ++simulations;
    if (!callbacks->progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    best = std::max(best, robustness);
    const auto now = Clock::now();
    if (now - last_progress < std::chrono::seconds(1)) return;
    last_progress = now;
    callbacks->progress("nlopt", done, problem->options().evaluations, best);
  }
};

/// The state of one restart's objective.
struct Restart {
  Shared* shared = nullptr;
  int index = 0;
  int budget = 0;
  RestartResult result;
  nlopt::opt* opt = nullptr;

  /// False once this restart must end: budget spent, interrupted, falsified (stop mode), or a
  /// restart before it falsified (its result no longer counts).
  bool MayContinue() const {
    const bool stop_mode = !shared->problem->options().maximize;
    return result.simulations < budget && !shared->Cancelled() && shared->first_failed.load() > index &&
           !(stop_mode && result.falsified) && !shared->Superseded(index);
  }

  double Objective(const std::vector<double>& theta) {
    if (!MayContinue()) {
      opt->force_stop();
      return 0.0;
    }
    // An exception must not cross NLopt (its C++ wrapper turns it into a bare "nlopt failure"):
    // it is kept, the search stops, and Falsify rethrows it on the caller's thread.
    FalsificationCase c;
    try {
      c = shared->problem->EvaluateOne(theta, shared->callbacks->cancel);
    } catch (...) {
      shared->Fail(index, std::current_exception());
      opt->force_stop();
      return 0.0;
    }
    if (c.run.status == SimulationStatus::kInterrupted) {
      opt->force_stop();
      return 0.0;
    }
    ++result.simulations;
    if (!c.robustness.valid) ++result.invalid_runs;
    const FalsificationProblem& problem = *shared->problem;
    const double value = SearchObjective(c.robustness, problem.options().requirement, problem.base());  // minimised
    shared->Progress(c.robustness.valid ? c.robustness.robustness : -std::numeric_limits<double>::infinity());
    if (!result.have_worst || Worse(c.robustness, result.worst.robustness)) {
      result.worst = std::move(c);
      result.have_worst = true;
    }
    if (result.worst.robustness.violated && !result.falsified) {
      result.falsified = true;
      if (!shared->problem->options().maximize) {
        int expected = shared->first_violation.load();
        while (index < expected && !shared->first_violation.compare_exchange_weak(expected, index)) {
        }
      }
    }
    if (!MayContinue()) opt->force_stop();
    return value;
  }

  static double Thunk(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
    return static_cast<Restart*>(data)->Objective(x);
  }

  /// One stage on `stage_budget` more simulations from x; x becomes the stage's best point.
  void Stage(nlopt::algorithm algorithm, int stage_budget, std::vector<double>* x) {
    if (stage_budget <= 0 || !MayContinue()) return;
    const int n = shared->problem->dimension();
    nlopt::opt o(algorithm, n);
    opt = &o;
    o.set_lower_bounds(std::vector<double>(n, 0.0));
    o.set_upper_bounds(std::vector<double>(n, 1.0));
    o.set_min_objective(&Restart::Thunk, this);
    o.set_maxeval(stage_budget);
    if (algorithm == nlopt::GN_ISRES) o.set_population(std::max(n + 1, std::min(20 * (n + 1), stage_budget / 4)));
    else o.set_initial_step(0.25);
    double f = 0.0;
    try {
      o.optimize(*x, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const nlopt::roundoff_limited&) {
    } catch (const std::invalid_argument&) {  // e.g. BOBYQA with too few points for the dimension
    }
    opt = nullptr;
    if (result.have_worst) *x = result.worst.theta;
  }

  void Run(std::uint64_t seed, double global_fraction) {
    nlopt::srand(seed);  // NLopt's generator is thread-local: this seeds this restart only
    const int n = shared->problem->dimension();
    std::vector<double> x(n);
    std::mt19937_64 rng(seed);  // the global stage's start point
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (double& v : x) v = uniform(rng);
    const int global = static_cast<int>(std::lround(global_fraction * budget));
    Stage(nlopt::GN_ISRES, global, &x);
    Stage(nlopt::LN_BOBYQA, budget - result.simulations, &x);
  }
};

}  // namespace

SearchReport Falsify(const FalsificationProblem& problem, const SearchCallbacks& callbacks) {
  const auto start = Clock::now();
  const FalsificationOptions& o = problem.options();
  const int R = std::min(o.restarts, o.evaluations);
  Shared shared;
  shared.problem = &problem;
  shared.callbacks = &callbacks;
  shared.first_violation = R;
  shared.last_progress = start;
  std::vector<Restart> restarts(R);
  for (int r = 0; r < R; ++r) {
    restarts[r].shared = &shared;
    restarts[r].index = r;
    restarts[r].budget = o.evaluations / R + (r < o.evaluations % R ? 1 : 0);
  }
  // The restarts keep their exceptions themselves (Shared::Fail): the outcome depends on restart
  // order (Superseded), not on which failed first.
  ParallelFor(static_cast<size_t>(R), o.threads, [&](size_t i, int) {
    const int r = static_cast<int>(i);
    if (shared.Superseded(r)) return;
    try {
      restarts[r].Run(RestartSeed(o.seed, r), o.global_fraction);
    } catch (...) {
      shared.Fail(r, std::current_exception());
    }
  });
  const int first = shared.first_violation.load();
  // Stop mode: the restarts after the first violation do not count, nor do their exceptions.
  if (shared.error && (o.maximize || shared.first_failed.load() < first)) std::rethrow_exception(shared.error);

  SearchReport report;
  report.method = "NLopt GN_ISRES + LN_BOBYQA, " + std::to_string(R) + " restart" + (R == 1 ? "" : "s");
  const int last = o.maximize ? R - 1 : std::min(R - 1, first);
  for (int r = 0; r <= last; ++r) {
    report.simulations += restarts[r].result.simulations;
    report.invalid_runs += restarts[r].result.invalid_runs;
  }
  if (!o.maximize && first < R) {
    // Stop mode: the restart that violated first (in index order) is the answer, even if an
    // earlier restart reached a larger robustness short of a violation.
    report.worst = std::move(restarts[first].result.worst);
    report.have_worst = true;
  } else {
    for (int r = 0; r <= last; ++r) {
      RestartResult& rr = restarts[r].result;
      if (rr.have_worst && (!report.have_worst || Worse(rr.worst.robustness, report.worst.robustness))) {
        report.worst = std::move(rr.worst);
        report.have_worst = true;
      }
    }
  }
  report.falsified = report.have_worst && report.worst.robustness.violated;
  report.interrupted = shared.Cancelled();
  report.wall_time_s = std::chrono::duration<double>(Clock::now() - start).count();
  if (callbacks.progress)
    callbacks.progress("nlopt", report.simulations, o.evaluations,
                       report.have_worst ? report.worst.robustness.robustness : -std::numeric_limits<double>::infinity());
  return report;
}

std::vector<SearchReport> FalsifyEach(const Scenario& base, const std::vector<Gains>& gains,
                                      const FalsificationOptions& options, const std::vector<char>& skip,
                                      const std::function<void(int done, int total)>& progress,
                                      const std::atomic<bool>* cancel) {
  assert(skip.empty() || skip.size() == gains.size());
  FalsificationOptions one = options;
  one.threads = 1;
  // Every point's problem is built (and so validated) before any search starts.
  std::vector<std::optional<FalsificationProblem>> problems(gains.size());
  for (size_t i = 0; i < gains.size(); ++i) {
    if (!skip.empty() && skip[i]) continue;
    Scenario s = base;
    s.gains = gains[i];
    problems[i].emplace(std::move(s), one);
  }
  std::vector<SearchReport> reports(gains.size());
  SearchCallbacks callbacks;
  callbacks.cancel = cancel;
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto last_progress = Clock::now();
  // A point whose search throws stops the hand-out; the lowest such point's exception is rethrown.
  // The cancel flag does not: the points after it are still handed out and marked interrupted.
  ParallelFor(gains.size(), options.threads, [&](size_t i, int) {
    if (problems[i] && !(cancel && cancel->load())) reports[i] = Falsify(*problems[i], callbacks);
    if (cancel && cancel->load()) reports[i].interrupted = true;
    const int finished = ++done;
    if (!progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    if (Clock::now() - last_progress < std::chrono::seconds(1)) return;
    last_progress = Clock::now();
    progress(finished, static_cast<int>(gains.size()));
  });
  if (progress) progress(done.load(), static_cast<int>(gains.size()));
  return reports;
}

}  // namespace ofbtune
