#pragma once
// Scenario TOML files (schema in README.md "Scenario files"). Unknown keys, wrong types or
// lengths and out-of-range values are InputErrors naming the file, the key and the line.
#include <string>
#include <vector>

#include "ofbtune/model/scenario.h"

namespace ofbtune {

/// Parses and validates a scenario file. Throws InputError on any problem.
Scenario LoadScenarioFile(const std::string& path);
/// Same from TOML text; `source` names it in messages.
Scenario ParseScenario(const std::string& toml_text, const std::string& source);

/// One number set at a dotted key path of a scenario file before it is read, e.g.
/// {"delay.controller.offset_ms", 20}: a campaign axis (README "`ofbtune sweep`").
struct KeyOverride {
  enum class Mode {
    kSet,    ///< path = value
    kAdd,    ///< path = (number at base_path, 0 if absent) + value
    kScale,  ///< path = (number at base_path, 0 if absent) * (1 + value)
  };
  std::string path;      ///< dotted key path; missing tables are created
  double value = 0.0;
  Mode mode = Mode::kSet;
  /// kAdd / kScale: the key the value is relative to. If the table of `path` is missing, it is
  /// created as a copy of base_path's table (e.g. [delay.plant] from [delay.controller]).
  std::string base_path;
  bool integer = false;  ///< write a whole value as a TOML integer (also when the key holds one)
  std::string origin;    ///< names the override in messages, e.g. "campaign.toml:7: axis 'offset'"
};
/// ParseScenario after setting each override on the parsed TOML table, so that every key keeps
/// the reader's checks and messages. Throws InputError (path onto a table/array/string, or any
/// error of the scenario reader).
Scenario ParseScenarioWithOverrides(const std::string& toml_text, const std::string& source,
                                    const std::vector<KeyOverride>& overrides);

/// The TOML text of the scenario file with the overrides set (what ParseScenarioWithOverrides
/// reads): a campaign point's scenario as a file. Throws InputError as it does.
std::string ScenarioTomlWithOverrides(const std::string& toml_text, const std::string& source,
                                      const std::vector<KeyOverride>& overrides);

}  // namespace ofbtune
