// `ofbtune-test-chain simulate|tune ...` and `ofbtune-test-chain check GAINS.json SCENARIO.toml
// [--json]`: the commands of ofbtune and ofbverify with the n-joint test plants of
// tests/chain_plant.h registered (a program's own plant, as README "Install and use as a
// library" describes), for the end-to-end n-joint tests.
#include <cstring>
#include <iostream>

#include "../chain_plant.h"
#include "commands.h"
#include "ofbtune_cli/exit_status.h"
#include "simulate_command.h"
#include "tune_command.h"

int main(int argc, char** argv) {
  ofbtune::testing::RegisterChainPlants();
  if (argc < 2) {
    std::cerr << "usage: ofbtune-test-chain simulate|tune ARGS... | check GAINS.json SCENARIO.toml [--json]\n";
    return 2;
  }
  const std::string command = argv[1];
  return ofbtune::RunGuarded("ofbtune-test-chain " + command, [&]() -> int {
    if (command == "simulate") return ofbtune::RunSimulate(argc - 1, argv + 1);
    if (command == "tune") return ofbtune::RunTune(argc - 1, argv + 1);
    if (command == "check" && argc >= 4) {
      ofbverify::CheckArgs args;
      args.gains_file = argv[2];
      args.scenario_file = argv[3];
      args.json = argc > 4 && !std::strcmp(argv[4], "--json");
      return ofbverify::RunCheck(args);
    }
    std::cerr << "ofbtune-test-chain: unknown command '" << command << "'\n";
    return 2;
  });
}
