#pragma once
// Control-affine second-order plants M(q) qdd + C(q, qd) qd + F qd + G(q) + tau_d(t) = tau,
// i.e. xdd = f(x, xd) + B(x) tau + d(t) with B = M^-1 (paper eq. (1) with the known inertia of
// Sec. VI). Raw arrays of length n (matrices n x n row-major) keep the right-hand side free of
// heap allocation.
//
// Plant models are found by name in a registry: name -> {dof, declared [plant] parameters with
// defaults, validator, factory}. The built-ins ("two_link_arm", "pendulum") are registered on
// the registry's first use; a user's model is added with RegisterPlant and then scenario files
// with `[plant] model = "its_name"` work without any edit of the parser or the tuner. A scenario
// built in code may also hold its model directly (PlantSpec::custom).
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ofbtune/model/plant_perturbation.h"
#include "ofbtune/model/scenario.h"

namespace ofbtune {

class Plant {
 public:
  virtual ~Plant() = default;
  virtual int dof() const = 0;
  /// M(q), n x n row-major.
  virtual void InertiaMatrix(const double* q, double* M) const = 0;
  /// out = M(q)^-1 v.
  virtual void SolveInertia(const double* q, const double* v, double* out) const = 0;
  /// qdd = M(q)^-1 (tau - C(q, qd) qd - F qd - G(q)); tau already includes -tau_d(t).
  virtual void Acceleration(const double* q, const double* qd, const double* tau, double* qdd) const = 0;
  /// tau_d(t), the exogenous disturbance torque (enters with a minus sign).
  virtual void Disturbance(double t, double* tau_d) const = 0;
  /// Kinetic + potential energy (for conservation tests).
  virtual double Energy(const double* q, const double* qd) const = 0;
  /// Optional speed-up for two plants that a simulation evaluates at the same q at every stage
  /// (the true plant and its nominal model when the position is measured exactly): `other` is
  /// the same model with other parameters. Returns true if from now on the two are evaluated
  /// together whenever either is asked at a new q (e.g. one set of link poses and both inertia
  /// matrices in one pass: the same values up to rounding); false, with nothing changed, if
  /// they cannot be. The two must then be used from one thread, and each must outlive the
  /// other's use. Default: false.
  virtual bool PairWith(Plant& other) {
    (void)other;
    return false;
  }
};

/// One parameter a plant model declares: a key of its [plant] table.
struct PlantParameter {
  std::string name;                   ///< the key, e.g. "friction" (SI unless the name says so)
  std::vector<double> default_value;  ///< used when the scenario does not give it
  bool scalar = false;                ///< one number (`mass = 1.0`), else an array of numbers
};

/// One text key of a generic model's [plant] table (e.g. a file or a link name).
struct PlantTextParameter {
  std::string name;           ///< the key, e.g. "file"
  std::string default_value;  ///< used when the scenario does not give it; empty = required
  bool path = false;          ///< a file name: relative to the scenario file's folder unless absolute
};

/// A plant model of the registry.
struct PlantModel {
  std::string name;  ///< the [plant] model name, e.g. "two_link_arm"
  int dof = 0;       ///< n, the number of joints (>= 1; 0 for a generic model, see `bind`)
  /// Every [plant] key of the model besides the common ones (model, initial_position,
  /// initial_velocity, torque_limit_Nm); a key the model does not declare is an error.
  std::vector<PlantParameter> parameters;
  /// Checks the resolved parameters (every declared key present, finite, scalars of length 1:
  /// already checked). Throws InputError whose message starts with `where` and names
  /// plant.<key>, its value and the rule. Optional.
  std::function<void(const PlantParameters& resolved, const std::string& where)> validate;
  /// A new plant from validated resolved parameters. One per simulation: it is not shared
  /// across threads, so it may cache. Required. `make` and `validate` may be called from
  /// several threads at once (SimulateBatch), so they must not change shared state.
  std::function<std::unique_ptr<Plant>(const PlantParameters& resolved)> make;
  /// The resolved parameters of the true plant for a perturbation of the nominal `resolved`
  /// ones (plant uncertainty). Throws InputError, prefixed by `where`, naming an item of the
  /// perturbation the model cannot represent (e.g. a payload on a model without link geometry).
  /// Optional: a model without it supports no plant uncertainty. Same threading rule as `make`.
  std::function<PlantParameters(const PlantParameters& resolved, const PlantPerturbation& perturbation,
                                const std::string& where)>
      perturb;

  /// A generic model (e.g. "urdf") has text parameters, and no dof, numeric parameters or
  /// factory of its own: `bind` makes the concrete model from the texts (every declared key
  /// present, paths resolved), with its dof, parameters (defaults may come from the file) and
  /// factory. Throws InputError whose message starts with `where`. Same threading rule as `make`.
  std::vector<PlantTextParameter> text_parameters;
  std::function<std::shared_ptr<const PlantModel>(const std::map<std::string, std::string>& texts,
                                                  const std::string& where)>
      bind;

  /// Optional, per joint (dof entries each, or empty): names for messages; position limits in
  /// rad (+-inf = none for that joint) and speed limits |qd| in rad/s (inf = none) that a run
  /// must stay within (leaving them ends the run like divergence, naming the joint); the torque
  /// saturation in N m (inf = none) used when the scenario sets no torque_limit_Nm.
  std::vector<std::string> joint_names;
  std::vector<double> position_lower_rad, position_upper_rad;
  std::vector<double> velocity_limit_rad_s;
  std::vector<double> default_torque_limit_Nm;
};

/// Adds a model to the registry (thread-safe). Throws InputError if the name is empty or taken,
/// dof < 1, `make` is missing, or a parameter is declared twice or has an empty default.
void RegisterPlant(PlantModel model);
/// The registered model of that name; throws InputError naming it and the registered names.
std::shared_ptr<const PlantModel> FindPlantModel(const std::string& name);
/// The registered names: the built-ins first, then in registration order.
std::vector<std::string> PlantModelNames();

/// The model of a spec: spec.custom if set, else the registry's spec.model. Throws InputError
/// for a generic model that BindPlantSpec has not bound.
std::shared_ptr<const PlantModel> PlantModelOf(const PlantSpec& spec);
/// For a generic registry model (one with text parameters): sets spec.custom to the model bound
/// to spec.text_parameters (defaults added; a missing required key or one the model does not
/// declare is an error naming `where`). Does nothing for other models.
void BindPlantSpec(PlantSpec& spec, const std::string& where);
/// The model's defaults overridden by spec.parameters. Throws InputError (prefixed by `where`)
/// for a key the model does not declare.
PlantParameters ResolvedPlantParameters(const PlantSpec& spec, const std::string& where = "");
/// Checks the model parameters of a spec: declared keys, finite values, scalar lengths, then
/// the model's own validator. Throws InputError whose message starts with `where`.
void ValidatePlantParameters(const PlantSpec& spec, const std::string& where);
/// For validators: resolved[key] must hold `count` numbers (one per joint when count = dof; 0 =
/// any count), each > lower (`strict`) or >= lower. Throws InputError prefixed by `where`.
void RequirePlantValues(const PlantParameters& resolved, const std::string& key, size_t count, double lower, bool strict,
                        const std::string& where);
/// The plant of a PlantSpec (parameters validated first). Throws InputError.
std::unique_ptr<Plant> MakePlant(const PlantSpec& spec);
/// The resolved parameters of the true plant for `perturbation` of the spec's nominal model
/// (PlantModel::perturb), validated like a scenario's. Throws InputError (prefixed by `where`)
/// if the model has no perturb hook or cannot represent the perturbation.
PlantParameters PerturbedPlantParameters(const PlantSpec& spec, const PlantPerturbation& perturbation,
                                         const std::string& where);
/// The true plant for `perturbation` (PerturbedPlantParameters). Throws InputError.
std::unique_ptr<Plant> MakePerturbedPlant(const PlantSpec& spec, const PlantPerturbation& perturbation,
                                          const std::string& where = "");
/// Degrees of freedom of the spec's model; throws InputError for an unknown model.
int PlantDof(const PlantSpec& spec);

}  // namespace ofbtune
