// Fuzzes the scenario TOML parser, ParseScenario (lib/ofbtune/io/scenario_file.cc), and the step
// rule every accepted scenario goes through before a run (DefaultStep).
#include <cmath>

#include "fuzz_util.h"
#include "ofbtune/io/scenario_file.h"
#include "ofbtune/simulation/simulator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ofbtune_fuzz::AcceptInputError([&] {
    const ofbtune::Scenario s = ofbtune::ParseScenario(ofbtune_fuzz::Text(data, size), "fuzz.toml");
    const double h = ofbtune::DefaultStep(s);
    if (!(h > 0.0)) ofbtune_fuzz::Fail("DefaultStep of an accepted scenario is not > 0");
  });
  return 0;
}
