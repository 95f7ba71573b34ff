#pragma once
// One draw of plant uncertainty: how the true plant differs from the nominal model that the
// controller and observer use (tau_u = M_hat(q) u, u_tau = M_hat(q)^-1 tau_u(t - tau_c)).
#include <array>
#include <vector>

namespace ofbtune {

struct PlantPerturbation {
  /// A point mass rigidly attached to the tip link, kg (0 = none).
  double payload_mass_kg = 0.0;
  /// Its position in the tip link's frame, m.
  std::array<double, 3> payload_offset_m = {0.0, 0.0, 0.0};
  /// Factors on each link's mass: empty = 1, one value = every link, else one per link.
  std::vector<double> mass_scale;
  /// Factors on each link's rotational inertia (about its centre of mass), same convention.
  std::vector<double> inertia_scale;
  /// Factors on each joint's friction (viscous and Coulomb), same convention.
  std::vector<double> friction_scale;
};

}  // namespace ofbtune
