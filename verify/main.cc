// ofbverify: certify Theorem 1's sufficient condition (21) over a delay set (issue 3).
// Exit status: 0 certified, 1 not certified, 2 bad input or solver failure, 70 internal error.
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "ofbtune/error.h"
#include "ofbtune_cli/exit_status.h"

int main(int argc, char** argv) {
  using namespace ofbverify;
  CLI::App app{
      "ofbverify: certify Theorem 1's sufficient condition (21) of the delayed output-feedback controller over a "
      "delay set (Ipopt certifier).\nExit status: 0 certified, 1 not certified, 2 bad input or solver failure, 70 internal "
      "error (a bug: please report it), 130 interrupted (region: Ctrl-C / SIGTERM, nothing written)."};
  app.require_subcommand(1);

  CheckArgs check;
  CLI::App* c = app.add_subcommand("check", "Certify one gain set: verdict, margin, terms, worst-case delay");
  c->add_option("GAINS.json", check.gains_file, "Gains file (as from `ofbtune tune`; its omega, psi are the start)")
      ->required();
  auto* scenario = c->add_option("--scenario", check.scenario_file,
                                 "Take the delay set from this scenario's controller delay: its whole range (phi1 = "
                                 "max tau, phi2 = max |d tau/dt| for t >= 0), not the run's window");
  auto* dmax = c->add_option("--delay-max-ms", check.delay_max_ms, "phi1: max delay in ms (with --delay-rate-max)");
  auto* drate = c->add_option("--delay-rate-max", check.delay_rate_max, "phi2: max |d tau/dt|, must be < 1/3");
  scenario->excludes(dmax)->excludes(drate);
  c->add_flag("--profile", check.profile, "Certify over the scenario profile's (tau, tau_dot) curve, not its box")
      ->needs(scenario);
  c->add_flag("--run-window-only", check.run_window_only,
              "With --scenario: only the delays the run reaches in [0, duration_s] (\"certified over the first T s "
              "only\")")
      ->needs(scenario);
  c->add_flag("--omega-fixed", check.omega_fixed, "Fix omega at the gains file's value; optimise psi only");
  c->add_option("--bounds", check.bounds_file,
                "JSON with W_bar, epsilon_bar, d_bar, xdd_bar [, hidden_neurons]: adds lambda, ultimate bound");
  c->add_flag("--json", check.json, "Print one JSON object instead of the table");

  MarginArgs margin;
  CLI::App* m = app.add_subcommand("margin", "Delay margin phi1*: the largest certifiable max delay at a rate bound");
  m->add_option("GAINS.json", margin.gains_file, "Gains file")->required();
  auto* mrate = m->add_option("--delay-rate-max", margin.delay_rate_max, "phi2: max |d tau/dt|, must be < 1/3");
  auto* mscenario = m->add_option("--scenario", margin.scenario_file,
                                  "Take phi2 from this scenario's controller delay (its whole range, t >= 0)");
  mscenario->excludes(mrate);
  m->add_flag("--run-window-only", margin.run_window_only,
              "With --scenario: phi2 over the run's [0, duration_s] only")
      ->needs(mscenario);
  m->add_flag("--json", margin.json, "Print one JSON object");

  RegionArgs region;
  CLI::App* r = app.add_subcommand("region", "Certified region over an (alpha, k) grid, best k1/k2/k3 split at each");
  r->add_option("--delay-max-ms", region.delay_max_ms, "phi1: max delay in ms")->required();
  r->add_option("--delay-rate-max", region.delay_rate_max, "phi2: max |d tau/dt|, must be < 1/3")->required();
  r->add_option("--alpha", region.alpha, "alpha grid LO:HI:N")->capture_default_str();
  r->add_option("--k", region.k, "k = k1 + k2 + k3 grid LO:HI:N")->capture_default_str();
  r->add_option("--csv", region.csv_file, "Write the grid as CSV (atomically)");
  r->add_option("--plot", region.plot_file, "Draw margin contours in (alpha, k) to this PNG (needs gnuplot)");
  r->add_flag("--json", region.json, "Print one JSON object");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitError;
  }
  return ofbtune::RunGuarded("ofbverify", [&]() -> int {
    if (c->parsed()) return RunCheck(check);
    if (m->parsed()) return RunMargin(margin);
    if (r->parsed()) return RunRegion(region);
    return kExitError;
  });
}
