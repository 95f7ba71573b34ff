#include "ofbtune/model/plant.h"

#include "ofbtune/error.h"
#include "ofbtune/model/pendulum.h"
#include "ofbtune/model/two_link_arm.h"

namespace ofbtune {

int PlantDof(const std::string& model) {
  if (model == "two_link_arm") return 2;
  if (model == "pendulum") return 1;
  throw InputError("plant.model = '" + model + "' is unknown (allowed: two_link_arm, pendulum)");
}

std::unique_ptr<Plant> MakePlant(const PlantSpec& spec) {
  if (spec.model == "two_link_arm") return std::make_unique<TwoLinkArm>(spec);
  if (spec.model == "pendulum") return std::make_unique<Pendulum>(spec);
  PlantDof(spec.model);  // throws with the list of models
  return nullptr;
}

}  // namespace ofbtune
