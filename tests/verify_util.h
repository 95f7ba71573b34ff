#pragma once
// Shared by the certificate and certifier tests.
#include "ofbtune/model/gains.h"

namespace ofbtune::testing {

/// Gains with the given alpha, k1, k2, k3 and omega; the adaptation gains and psi as defaulted.
inline Gains MakeGains(double alpha, double k1, double k2, double k3, double omega = 0.1) {
  Gains g;
  g.alpha = alpha;
  g.k1 = k1;
  g.k2 = k2;
  g.k3 = k3;
  g.omega = omega;
  return g;
}

}  // namespace ofbtune::testing
