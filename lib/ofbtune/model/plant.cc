#include "ofbtune/model/plant.h"

#include <cmath>
#include <mutex>
#include <set>

#include "ofbtune/error.h"
#include "ofbtune/model/pendulum.h"
#include "ofbtune/model/two_link_arm.h"
#include "ofbtune/model/urdf_plant.h"

namespace ofbtune {
namespace {

// The optional per-joint lists (names, position and velocity limits, torque saturation): none
// or one entry per joint each, position limits both or neither (ClosedLoop indexes them by joint).
void RequireJointLists(const PlantModel& model, const std::string& who) {
  const size_t n = static_cast<size_t>(model.dof);
  const std::pair<const char*, size_t> lists[] = {{"joint_names", model.joint_names.size()},
                                                  {"position_lower_rad", model.position_lower_rad.size()},
                                                  {"position_upper_rad", model.position_upper_rad.size()},
                                                  {"velocity_limit_rad_s", model.velocity_limit_rad_s.size()},
                                                  {"default_torque_limit_Nm", model.default_torque_limit_Nm.size()}};
  for (const auto& [name, size] : lists)
    Require(size == 0 || size == n, who + ": model '" + model.name + "' has " + std::to_string(size) + " " +
                                        name + " entries; it must have none or dof = " + std::to_string(n));
  Require(model.position_lower_rad.size() == model.position_upper_rad.size(),
          who + ": model '" + model.name + "' needs both position_lower_rad and position_upper_rad, or neither");
}

// The registry: models in registration order, never removed (so handed-out pointers stay valid).
class PlantRegistry {
 public:
  static PlantRegistry& Instance() {
    // The built-ins are registered here, on first use, explicitly: self-registration from a
    // static initialiser in a static library is dropped by the linker when nothing refers to it.
    static PlantRegistry* registry = [] {
      auto* r = new PlantRegistry;
      r->Add(TwoLinkArmModel());
      r->Add(PendulumModel());
      r->Add(UrdfPlantModel());
      return r;
    }();
    return *registry;
  }

  void Add(PlantModel model) {
    Require(!model.name.empty(), "RegisterPlant: the model name is empty");
    const bool generic = !model.text_parameters.empty();
    Require(generic == static_cast<bool>(model.bind),
            "RegisterPlant: model '" + model.name + "' needs both text parameters and `bind`, or neither");
    Require(generic || model.dof >= 1, "RegisterPlant: model '" + model.name + "' has dof = " +
                                           std::to_string(model.dof) + "; it must be >= 1");
    Require(generic || static_cast<bool>(model.make), "RegisterPlant: model '" + model.name + "' has no factory (make)");
    std::set<std::string> keys{"model", "initial_position", "initial_velocity", "torque_limit_Nm"};
    for (const auto& p : model.text_parameters)
      Require(keys.insert(p.name).second, "RegisterPlant: model '" + model.name + "' declares parameter '" + p.name +
                                              "' twice or uses a common [plant] key");
    for (const auto& p : model.parameters) {
      Require(keys.insert(p.name).second, "RegisterPlant: model '" + model.name + "' declares parameter '" + p.name +
                                              "' twice or uses a common [plant] key");
      Require(!p.default_value.empty() && (!p.scalar || p.default_value.size() == 1),
              "RegisterPlant: model '" + model.name + "' parameter '" + p.name +
                  "' needs a default value (one number for a scalar)");
    }
    if (model.text_parameters.empty()) RequireJointLists(model, "RegisterPlant");  // generic: checked when bound
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& m : models_)
      Require(m->name != model.name, "RegisterPlant: a plant model named '" + model.name + "' is already registered");
    models_.push_back(std::make_shared<const PlantModel>(std::move(model)));
  }

  std::shared_ptr<const PlantModel> Find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& m : models_)
      if (m->name == name) return m;
    return nullptr;
  }

  std::vector<std::string> Names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const auto& m : models_) names.push_back(m->name);
    return names;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<const PlantModel>> models_;
};

}  // namespace

void RegisterPlant(PlantModel model) { PlantRegistry::Instance().Add(std::move(model)); }

std::shared_ptr<const PlantModel> FindPlantModel(const std::string& name) {
  if (auto m = PlantRegistry::Instance().Find(name)) return m;
  std::string list;
  for (const auto& n : PlantModelNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("plant.model = '" + name + "' is unknown (allowed: " + list + ")");
}

std::vector<std::string> PlantModelNames() { return PlantRegistry::Instance().Names(); }

std::string PlantSpec::ModelName() const { return custom ? custom->name : model; }

std::shared_ptr<const PlantModel> PlantModelOf(const PlantSpec& spec) {
  if (spec.custom) return spec.custom;
  auto model = FindPlantModel(spec.model);
  Require(!model->bind, "plant model '" + spec.model + "' is generic: bind it to its text parameters first (BindPlantSpec)");
  return model;
}

void BindPlantSpec(PlantSpec& spec, const std::string& where) {
  if (spec.custom) return;
  auto model = FindPlantModel(spec.model);
  if (!model->bind) return;
  std::map<std::string, std::string> texts;
  std::string list;
  for (const auto& p : model->text_parameters) {
    list += (list.empty() ? "" : ", ") + p.name;
    auto it = spec.text_parameters.find(p.name);
    texts[p.name] = it != spec.text_parameters.end() ? it->second : p.default_value;
    Require(!texts[p.name].empty(), where + "plant." + p.name + " is required by plant model '" + model->name + "'");
  }
  for (const auto& [key, value] : spec.text_parameters)
    Require(texts.count(key) > 0, where + "plant." + key + " is not a text parameter of plant model '" + model->name +
                                      "' (its text parameters: " + list + ")");
  spec.custom = model->bind(texts, where);
  RequireJointLists(*spec.custom, "plant model '" + model->name + "' bind");
  Require(spec.custom != nullptr && spec.custom->dof >= 1 && spec.custom->make,
          "plant model '" + model->name + "': bind made no model, or one without joints or factory");
}

PlantParameters ResolvedPlantParameters(const PlantSpec& spec, const std::string& where) {
  auto model = PlantModelOf(spec);
  PlantParameters resolved;
  for (const auto& p : model->parameters) resolved[p.name] = p.default_value;
  for (const auto& [key, value] : spec.parameters) {
    auto it = resolved.find(key);
    if (it == resolved.end()) {
      std::string list;
      for (const auto& p : model->parameters) list += (list.empty() ? "" : ", ") + p.name;
      throw InputError(where + "plant." + key + " is not a parameter of plant model '" + model->name +
                       "' (its parameters: " + (list.empty() ? "none" : list) + ")");
    }
    it->second = value;
  }
  return resolved;
}

void ValidatePlantParameters(const PlantSpec& spec, const std::string& where) {
  auto model = PlantModelOf(spec);
  const PlantParameters resolved = ResolvedPlantParameters(spec, where);
  for (const auto& p : model->parameters) {
    const std::vector<double>& v = resolved.at(p.name);
    Require(!p.scalar || v.size() == 1, where + "plant." + p.name + " must be one number");
    for (double x : v) Require(std::isfinite(x), where + "plant." + p.name + " must hold finite numbers");
  }
  if (model->validate) model->validate(resolved, where);
}

void RequirePlantValues(const PlantParameters& resolved, const std::string& key, size_t count, double lower, bool strict,
                        const std::string& where) {
  // The messages are built only on a failure: this runs for every run of a tune.
  const std::vector<double>& v = resolved.at(key);
  if (count != 0 && v.size() != count)
    throw InputError(where + "plant." + key + " has " + std::to_string(v.size()) + " entries; it must have " +
                     std::to_string(count));
  for (double x : v)
    if (!(strict ? x > lower : x >= lower))
      throw InputError(where + "plant." + key + " entry = " + FormatNumber(x) + " is not allowed; it must be " +
                       (strict ? "> " : ">= ") + FormatNumber(lower));
}

std::unique_ptr<Plant> MakePlant(const PlantSpec& spec) {
  ValidatePlantParameters(spec, "");
  std::unique_ptr<Plant> plant = PlantModelOf(spec)->make(ResolvedPlantParameters(spec));
  Require(plant != nullptr && plant->dof() == PlantDof(spec),
          "plant model '" + spec.ModelName() + "': its factory made no plant or one of another dof");
  return plant;
}

PlantParameters PerturbedPlantParameters(const PlantSpec& spec, const PlantPerturbation& perturbation,
                                         const std::string& where) {
  auto model = PlantModelOf(spec);
  Require(static_cast<bool>(model->perturb), where + "plant model '" + model->name +
                                                 "' supports no plant uncertainty (it has no perturb hook)");
  ValidatePlantParameters(spec, where);
  PlantSpec perturbed = spec;
  perturbed.parameters = model->perturb(ResolvedPlantParameters(spec), perturbation, where);
  ValidatePlantParameters(perturbed, where + "the perturbed plant (" + Describe(perturbation) + "): ");
  return perturbed.parameters;
}

std::unique_ptr<Plant> MakePerturbedPlant(const PlantSpec& spec, const PlantPerturbation& perturbation,
                                          const std::string& where) {
  PlantSpec perturbed = spec;
  perturbed.parameters = PerturbedPlantParameters(spec, perturbation, where);
  return MakePlant(perturbed);
}

int PlantDof(const PlantSpec& spec) { return PlantModelOf(spec)->dof; }

}  // namespace ofbtune
