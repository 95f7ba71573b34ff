#pragma once
// What an integrator reports back to the simulator.
#include <optional>
#include <string>

#include "ofbtune/simulation/simulator.h"

namespace ofbtune {

struct IntegrationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  std::string message;
  std::optional<double> diverged_at_s;
  long steps = 0;
  long rhs_evaluations = 0;
};

}  // namespace ofbtune
