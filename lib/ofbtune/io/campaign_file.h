#pragma once
// Campaign TOML files of `ofbtune sweep` (schema in README.md "`ofbtune sweep`"). Unknown keys,
// wrong types and out-of-range values are InputErrors naming the file, the key and the line;
// every point's scenario is read (with its overrides) before anything runs.
#include <string>

#include "ofbtune/campaign/campaign.h"

namespace ofbtune {

/// Reads and checks a campaign file and its base scenario files (paths relative to its folder).
Campaign LoadCampaignFile(const std::string& path);
/// Same from TOML text; `source` names it and its folder resolves the scenario paths.
Campaign ParseCampaign(const std::string& toml_text, const std::string& source);

}  // namespace ofbtune
