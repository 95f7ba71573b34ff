// ofbverify margin: the delay margin phi1* of a gain set at a given rate bound phi2.
#include <cmath>
#include <iostream>

#include "commands.h"
#include "ofbtune/certificate/delay_margin.h"
#include "ofbtune/error.h"
#include "ofbtune/model/gains.h"
#include "ofbtune/ipopt/confirmed_margin.h"

namespace ofbverify {

using ofbtune::FormatNumber;
using ofbtune::Require;

int RunMargin(const MarginArgs& a) {
  const ofbtune::Gains gains = ofbtune::ReadGainsFile(a.gains_file);
  // phi2: given, or the scenario's controller delay over its whole range (design.md §3) or,
  // when asked for explicitly, over the run's window.
  ofbtune::DelaySet::Source source = ofbtune::DelaySet::Source::kGiven;
  double phi2 = 0.0, window_s = 0.0;
  if (!a.scenario_file.empty()) {
    Require(!a.delay_rate_max, "give either --scenario or --delay-rate-max, not both");
    const ofbtune::DelaySet box = ScenarioDelaySet(a.scenario_file, false, a.run_window_only);
    phi2 = box.phi2;
    source = box.source;
    window_s = box.window_s;
  } else {
    Require(!a.run_window_only, "--run-window-only needs --scenario (the window is the scenario's duration_s)");
    Require(a.delay_rate_max.has_value(), "give the rate bound: --delay-rate-max Y, or --scenario S.toml");
    phi2 = *a.delay_rate_max;
    Require(std::isfinite(phi2) && phi2 >= 0.0,
            "--delay-rate-max = " + FormatNumber(phi2) + " is not allowed: phi2 must be >= 0");
  }
  ofbtune::DelayMarginOptions options;
  options.phi2 = phi2;
  const ofbtune::ConfirmedDelayMargin m = ofbtune::ComputeConfirmedDelayMargin(gains, options);
  const ofbtune::DelayMarginResult& r = m.bisection;
  const std::string& failure = m.failure;
  const std::optional<ofbtune::MarginConfirmation>& below = m.below;
  const std::optional<ofbtune::MarginConfirmation>& above = m.above;

  if (a.json) {
    nlohmann::json j = ofbtune::DelayMarginJson(m);
    j["delay_rate_source"] = ofbtune::SourceName(source);
    j["window_s"] = source == ofbtune::DelaySet::Source::kRunWindow ? nlohmann::json(window_s) : nlohmann::json();
    j["gains_file"] = a.gains_file;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << r.BriefReport() << "\n";
    std::cout << "  delay rate bound   |tau_dot| <= " << FormatNumber(phi2)
              << (source == ofbtune::DelaySet::Source::kGiven ? std::string()
                  : source == ofbtune::DelaySet::Source::kRunWindow
                      ? "   from " + a.scenario_file + ", the first " + FormatNumber(window_s) + " s of the run only"
                      : "   from " + a.scenario_file + ", the controller delay's whole range")
              << "\n";
    std::cout << "  margin at 0 delay  " << FormatNumber(r.margin_at_zero) << "\n";
    if (r.status == ofbtune::DelayMarginResult::Status::kFound)
      std::cout << "  bracket            certified at " << FormatNumber(r.phi1_certified_s * 1e3) << " ms, not at "
                << FormatNumber(r.phi1_rejected_s * 1e3) << " ms\n";
    for (const auto& [name, c] : {std::pair<const char*, const std::optional<ofbtune::MarginConfirmation>*>{"Ipopt below", &below},
                                  {"Ipopt above", &above}})
      if (*c)
        std::cout << "  " << name << "        " << ofbtune::StatusName((*c)->summary.status) << " at "
                  << FormatNumber((*c)->phi1_s * 1e3) << " ms (margin " << FormatNumber((*c)->summary.margin) << ", "
                  << (*c)->summary.solver_status << ")\n";
    if (!failure.empty()) std::cout << "  ERROR: " << failure << "\n";
  }
  if (!failure.empty()) {
    std::cerr << "ofbverify margin: " << failure << "\n";
    return kExitError;
  }
  return m.positive() ? kExitCertified : kExitNotCertified;
}

}  // namespace ofbverify
