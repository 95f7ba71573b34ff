#include "ofbtune/certificate/ultimate_bound.h"

#include <cmath>
#include <string>
#include <utility>

#include "ofbtune/error.h"

namespace ofbtune {

void UltimateBoundInputs::Validate() const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"W_bar", W_bar},
                                {"epsilon_bar", epsilon_bar},
                                {"d_bar", d_bar},
                                {"xdd_bar", xdd_bar}})
    Require(std::isfinite(v) && v >= 0.0,
            std::string("ultimate-bound inputs: ") + name + " = " + FormatNumber(v) + " must be finite and >= 0");
  Require(hidden_neurons >= 1, "ultimate-bound inputs: hidden_neurons = " + std::to_string(hidden_neurons) +
                                   " must be >= 1");
}
double UltimateBoundInputs::sigma_bar() const { return std::sqrt(hidden_neurons + 1.0); }
double UltimateBoundInputs::zeta2() const { return 2.0 * W_bar * sigma_bar() + epsilon_bar + d_bar; }
double UltimateBoundInputs::zeta4() const { return W_bar * sigma_bar() + epsilon_bar + d_bar + xdd_bar; }
double UltimateBoundInputs::Lambda(double k3) const {
  return (zeta2() * zeta2() + zeta4() * zeta4()) / (4.0 * k3);  // lambda after (31)
}

}  // namespace ofbtune
