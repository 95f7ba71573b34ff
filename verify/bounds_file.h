#pragma once
// The --bounds file of `ofbverify check`: the constants of design.md §3 that give lambda and
// the ultimate bound of (32). JSON object with keys W_bar, epsilon_bar, d_bar, xdd_bar (all
// required, >= 0) and hidden_neurons (optional, default 5). Unknown keys are errors.
#include <string>

#include "ofbtune/ipopt/certifier.h"

namespace ofbverify {

ofbtune::UltimateBoundInputs ReadBoundsFile(const std::string& path);
/// Same, from the text of a bounds file; `where` names the source in messages.
ofbtune::UltimateBoundInputs ParseBoundsFile(const std::string& json_text, const std::string& where);

}  // namespace ofbverify
