#include "ofbtune/model/plant_perturbation.h"

#include <cmath>

#include "ofbtune/error.h"

namespace ofbtune {
namespace {
std::string List(const std::vector<double>& v) {
  std::string out;
  for (double x : v) out += (out.empty() ? "" : ", ") + FormatNumber(x);
  return "[" + out + "]";
}
}  // namespace

double ScaleFactor(const std::vector<double>& scale, size_t i, size_t count, const std::string& key,
                   const std::string& where) {
  Require(scale.size() <= 1 || scale.size() == count,
          where + key + " has " + std::to_string(scale.size()) + " entries; it must have 1 (every link) or " +
              std::to_string(count) + " (one per link)");
  for (double x : scale)
    Require(std::isfinite(x) && x > 0.0, where + key + " = " + List(scale) + ": every factor must be finite and > 0");
  if (scale.empty()) return 1.0;
  return scale.size() == 1 ? scale[0] : scale[i];
}

double CommonScaleFactor(const std::vector<double>& scale, const std::string& key, const std::string& why,
                         const std::string& where) {
  const double s = ScaleFactor(scale, 0, scale.size(), key, where);
  for (double x : scale) Require(x == s, where + key + " = " + List(scale) + ": " + why);
  return s;
}

std::string Describe(const PlantPerturbation& p) {
  std::string out;
  auto add = [&](const std::string& part) { out += (out.empty() ? "" : ", ") + part; };
  if (p.payload_mass_kg != 0.0)
    add("payload " + FormatNumber(p.payload_mass_kg) + " kg at (" + FormatNumber(p.payload_offset_m[0]) + ", " +
        FormatNumber(p.payload_offset_m[1]) + ", " + FormatNumber(p.payload_offset_m[2]) + ") m");
  if (!p.mass_scale.empty()) add("mass x" + List(p.mass_scale));
  if (!p.inertia_scale.empty()) add("inertia x" + List(p.inertia_scale));
  if (!p.friction_scale.empty()) add("friction x" + List(p.friction_scale));
  return out.empty() ? "nominal" : out;
}

}  // namespace ofbtune
