#pragma once
// The NLopt search of `ofbverify falsify` on a FalsificationProblem: independent
// restarts, each a global stage (GN_ISRES, seeded) then a local polish (LN_BOBYQA) from its best
// point, maximising the robustness of the requirement. No NLopt header here.
#include <atomic>
#include <functional>
#include <vector>

#include "ofbtune/falsification/problem.h"

namespace ofbtune {

/// Runs the search. The budget options.evaluations is split evenly over options.restarts; the
/// restarts run options.threads at a time (each simulates on its own thread), restart r seeded
/// with RestartSeed(options.seed, r) (independent of the baseline's draws and of each other). Restarts are combined in index order, as if run one after the other:
/// stopping at the first violation, the restart that violates first in that order is the answer
/// and the simulations counted are those of the restarts up to it. So the report (not the wall
/// time) is the same for any thread count.
SearchReport Falsify(const FalsificationProblem& problem, const SearchCallbacks& callbacks = {});

/// A short falsification of each gain set (`ofbverify region --falsify`): `base` with gains[i],
/// searched by Falsify with `options` on one thread per point, options.threads points at once
/// (0 = all cores), each point with the same seed (so the result does not depend on the thread
/// count, and neighbouring points face the same draws). Points with skip[i] set (skip may be
/// empty) are not searched: their report is empty (0 simulations). `progress(done, total)` is
/// called about once a second from one thread at a time; callbacks.cancel ends every search
/// (the reports of unfinished points are then marked interrupted). A search that throws (a run
/// the simulator refuses) stops the hand-out (running searches finish); the exception of the
/// lowest such point is rethrown after the join, the same on any thread count (ParallelFor).
std::vector<SearchReport> FalsifyEach(const Scenario& base, const std::vector<Gains>& gains,
                                      const FalsificationOptions& options, const std::vector<char>& skip,
                                      const std::function<void(int done, int total)>& progress = {},
                                      const std::atomic<bool>* cancel = nullptr);

}  // namespace ofbtune
