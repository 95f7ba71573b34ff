#pragma once
// `ofbtune sweep CAMPAIGN.toml -o RESULTS_DIR [--resume] [--threads N] [--baseline OLD_DIR]` and
// `ofbtune sweep --summarize RESULTS_DIR` (README "`ofbtune sweep`").
//
// Exit status: 0 every point ran (failed / diverged points are recorded, not fatal), 1 a
// baseline regression, 2 bad input (nothing run), 130 interrupted (finished rows kept: --resume).
namespace ofbtune {
/// argv[0] is "sweep"; parses its own options.
int RunSweep(int argc, char** argv);
}  // namespace ofbtune
