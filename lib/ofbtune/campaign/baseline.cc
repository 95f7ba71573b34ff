#include "ofbtune/campaign/baseline.h"

#include <cmath>

#include "ofbtune/error.h"

namespace ofbtune {

BaselineComparison CompareWithBaseline(const std::vector<FigureRecord>& baseline, const std::vector<FigureRecord>& current,
                                       const std::function<Tolerance(const std::string& figure)>& tolerance_for) {
  std::map<std::string, const FigureRecord*> old;
  for (const FigureRecord& r : baseline) old[r.key] = &r;
  BaselineComparison out;
  for (const FigureRecord& now : current) {
    auto it = old.find(now.key);
    if (it == old.end()) {
      ++out.missing_in_baseline;
      continue;
    }
    ++out.compared;
    const FigureRecord& was = *it->second;
    if (now.status != was.status) {
      const bool new_divergence = now.status == "diverged" && was.status != "diverged";
      out.regressions.push_back({now.key, "", std::string(new_divergence ? "NEW DIVERGENCE: " : "status: ") + was.status +
                                                  " -> " + now.status});
      continue;  // the figures of runs that ended differently are not comparable
    }
    for (const auto& [name, value] : now.figures) {
      auto w = was.figures.find(name);
      const std::optional<double> before = w == was.figures.end() ? std::nullopt : w->second;
      const auto text = [](const std::optional<double>& v) { return v ? FormatNumber(*v) : std::string("(none)"); };
      if (value.has_value() != before.has_value()) {
        out.regressions.push_back({now.key, name, name + ": " + text(before) + " -> " + text(value)});
        continue;
      }
      if (!value) continue;
      const Tolerance t = tolerance_for(name);
      const double diff = std::fabs(*value - *before);
      // NaN compares false: a figure that became NaN is a regression.
      if (!(diff <= t.abs_tol + t.rel_tol * std::fabs(*before)) && !(std::isnan(*value) && std::isnan(*before)))
        out.regressions.push_back({now.key, name, name + ": " + text(before) + " -> " + text(value) + " (tolerance " +
                                                      FormatNumber(t.abs_tol) + " + " + FormatNumber(t.rel_tol) + " |old|)"});
    }
  }
  return out;
}

std::string FormatRegressions(const BaselineComparison& c, size_t limit) {
  std::string out;
  for (size_t i = 0; i < c.regressions.size() && i < limit; ++i)
    out += "  REGRESSION " + c.regressions[i].key + ": " + c.regressions[i].what + "\n";
  if (c.regressions.size() > limit) out += "  ... and " + std::to_string(c.regressions.size() - limit) + " more\n";
  return out;
}

}  // namespace ofbtune
