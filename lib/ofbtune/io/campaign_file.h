#pragma once
// Campaign TOML files of `ofbtune sweep` (schema in README.md "`ofbtune sweep`"). Unknown keys,
// wrong types and out-of-range values are InputErrors naming the file, the key and the line;
// every point's scenario is read (with its overrides) before anything runs.
#include <functional>
#include <string>

#include "ofbtune/campaign/campaign.h"

namespace ofbtune {

/// Reads and checks a campaign file and its base scenario files (paths relative to its folder).
Campaign LoadCampaignFile(const std::string& path);
/// Same from TOML text; `source` names it and its folder resolves the scenario paths.
Campaign ParseCampaign(const std::string& toml_text, const std::string& source);

/// A message of FalsificationOptions / Requirement ("--settling-s = 30 is not allowed: ...")
/// with the flag replaced by its campaign key: where("settling_s") + " = 30 ...", where(key)
/// naming the key, e.g. "c.toml:4: task.settling_s". A message without a flag follows where("") + ": ".
std::string FlagToTaskKey(const std::string& message, const std::function<std::string(const std::string& key)>& where);

}  // namespace ofbtune
