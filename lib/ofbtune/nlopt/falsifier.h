#pragma once
// The NLopt search of `ofbverify falsify` (issue 10) on a FalsificationProblem: independent
// restarts, each a global stage (GN_ISRES, seeded) then a local polish (LN_BOBYQA) from its best
// point, maximising the robustness of the requirement. No NLopt header here.
#include "ofbtune/falsification/problem.h"

namespace ofbtune {

/// Runs the search. The budget options.evaluations is split evenly over options.restarts; the
/// restarts run options.threads at a time (each simulates on its own thread), restart r seeded
/// with options.seed + r. Restarts are combined in index order, as if run one after the other:
/// stopping at the first violation, the restart that violates first in that order is the answer
/// and the simulations counted are those of the restarts up to it. So the report (not the wall
/// time) is the same for any thread count.
SearchReport Falsify(const FalsificationProblem& problem, const SearchCallbacks& callbacks = {});

}  // namespace ofbtune
