#include "ofbtune/simulation/uncertainty_spread.h"

namespace ofbtune {

UncertaintySpread ComputeUncertaintySpread(const SimulationSummary& nominal, const std::vector<SimulationSummary>& samples) {
  using Field = std::vector<double> SimulationSummary::*;
  const std::pair<const char*, Field> fields[] = {{"rms_tracking_deg", &SimulationSummary::rms_tracking_deg},
                                                  {"rms_estimation_deg_per_s", &SimulationSummary::rms_estimation_deg_per_s},
                                                  {"rms_torque_Nm", &SimulationSummary::rms_torque_Nm},
                                                  {"peak_torque_Nm", &SimulationSummary::peak_torque_Nm}};
  UncertaintySpread out;
  out.samples = static_cast<int>(samples.size());
  for (size_t k = 0; k < samples.size(); ++k)
    if (samples[k].diverged) {
      ++out.failed;
      if (out.worst_failed < 0) out.worst_failed = static_cast<int>(k);
    }
  size_t n = nominal.rms_tracking_deg.size();
  for (const auto& r : samples)
    if (!r.diverged) n = r.rms_tracking_deg.size();
  const int completed = out.samples - out.failed;
  for (const auto& [name, field] : fields) {
    FigureSpread f;
    f.name = name;
    if (!nominal.diverged) f.nominal = nominal.*field;  // a diverged run has no figures
    f.mean.assign(n, 0.0);
    f.worst.assign(n, 0.0);
    f.worst_sample.assign(n, -1);
    for (size_t k = 0; k < samples.size(); ++k) {
      if (samples[k].diverged) continue;
      const std::vector<double>& v = samples[k].*field;
      for (size_t j = 0; j < n; ++j) {
        f.mean[j] += v[j] / completed;
        if (f.worst_sample[j] < 0 || v[j] > f.worst[j]) {
          f.worst[j] = v[j];
          f.worst_sample[j] = static_cast<int>(k);
        }
      }
    }
    out.figures.push_back(std::move(f));
  }
  return out;
}

nlohmann::json UncertaintySpreadJson(const UncertaintySpread& s) {
  nlohmann::json figures = nlohmann::json::object();
  for (const FigureSpread& f : s.figures) {
    if (s.failed == s.samples) {
      figures[f.name] = nullptr;
      continue;
    }
    figures[f.name] = {{"nominal", f.nominal.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.nominal)}, {"mean", f.mean}, {"worst", f.worst}, {"worst_sample", f.worst_sample}};
  }
  return {{"samples", s.samples},
          {"failed", s.failed},
          {"first_failed_sample", s.worst_failed < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.worst_failed)},
          {"figures", figures}};
}

nlohmann::json PlantPerturbationJson(const PlantPerturbation& p) {
  return {{"payload_mass_kg", p.payload_mass_kg}, {"payload_offset_m", p.payload_offset_m}, {"mass_scale", p.mass_scale},
          {"inertia_scale", p.inertia_scale},     {"friction_scale", p.friction_scale}};
}

}  // namespace ofbtune
