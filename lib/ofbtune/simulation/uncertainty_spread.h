#pragma once
// The spread of the figures of merit over the plant samples of one scenario (`ofbtune simulate
// --uncertainty`): per figure and joint, the nominal value, the mean and the worst over the
// samples, and which sample was worst.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ofbtune/simulation/simulator.h"

namespace ofbtune {

struct FigureSpread {
  std::string name;  ///< e.g. "rms_tracking_deg" (the SimulationSummary / JSON field)
  std::vector<double> nominal, mean, worst;  ///< per joint; mean and worst over completed samples
  std::vector<int> worst_sample;             ///< per joint: the index of the worst sample (-1: none ran)
};

struct UncertaintySpread {
  int samples = 0;
  int failed = 0;          ///< diverged, integrator failure or interrupted: no figures
  int worst_failed = -1;   ///< the first sample that failed, or -1
  std::vector<FigureSpread> figures;  ///< rms tracking, rms estimation, rms torque, peak torque
};

/// The spread of `samples` (runs of PlantSampleScenarios) around `nominal`.
UncertaintySpread ComputeUncertaintySpread(const SimulationSummary& nominal, const std::vector<SimulationSummary>& samples);

/// {"samples", "failed", "first_failed_sample" (null if none), "figures": {name: {"nominal",
/// "mean", "worst", "worst_sample"}}}; a figure with no completed sample is null.
nlohmann::json UncertaintySpreadJson(const UncertaintySpread& spread);

/// {"payload_mass_kg", "payload_offset_m", "mass_scale", "inertia_scale", "friction_scale"}
/// (an empty scale list = 1).
nlohmann::json PlantPerturbationJson(const PlantPerturbation& perturbation);

}  // namespace ofbtune
