#pragma once
// One draw of plant uncertainty: how the true plant differs from the nominal model that the
// controller and observer use (tau_u = M_hat(q) u, u_tau = M_hat(q)^-1 tau_u(t - tau_c)).
#include <array>
#include <string>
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

/// For PlantModel::perturb: the factor of link / joint i (0-based) of `scale` under the
/// convention above. Throws InputError (prefixed by `where`) naming `key` if `scale` has neither
/// 0, 1 nor `count` entries, or an entry is not finite and > 0.
double ScaleFactor(const std::vector<double>& scale, size_t i, size_t count, const std::string& key,
                   const std::string& where);
/// The single factor every link gets from `scale` (1 if empty); throws InputError naming `key`,
/// `why` and the entries if they differ.
double CommonScaleFactor(const std::vector<double>& scale, const std::string& key, const std::string& why,
                         const std::string& where);
/// Short text of a perturbation for messages and reports, e.g. "payload 0.5 kg at (0.1, 0, 0) m,
/// mass x0.9"; "nominal" if it changes nothing.
std::string Describe(const PlantPerturbation& perturbation);

}  // namespace ofbtune
