#pragma once
// Scenario TOML files (schema in README.md "Scenario files"). Unknown keys, wrong types or
// lengths and out-of-range values are InputErrors naming the file, the key and the line.
#include <string>

#include "ofbtune/model/scenario.h"

namespace ofbtune {

/// Parses and validates a scenario file. Throws InputError on any problem.
Scenario LoadScenarioFile(const std::string& path);
/// Same from TOML text; `source` names it in messages.
Scenario ParseScenario(const std::string& toml_text, const std::string& source);

}  // namespace ofbtune
