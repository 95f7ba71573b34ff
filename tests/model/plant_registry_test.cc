// The plant registry (plant.h): built-ins, a user's model added at run time, a model held
// directly by a spec, and the errors of each.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "ofbtune/error.h"
#include "ofbtune/model/plant.h"
#include "../test_plants.h"

using namespace ofbtune;

using ofbtune::testing::SpringModel;

TEST_CASE("registry: the built-ins are there, in order, with their dof", "[plant][registry]") {
  std::vector<std::string> names = PlantModelNames();
  REQUIRE(names.size() >= 2);
  CHECK(names[0] == "two_link_arm");
  CHECK(names[1] == "pendulum");
  CHECK(FindPlantModel("two_link_arm")->dof == 2);
  CHECK(FindPlantModel("pendulum")->dof == 1);
  CHECK_THROWS_WITH(FindPlantModel("three_link_arm"), Catch::Contains("three_link_arm") &&
                                                          Catch::Contains("allowed: two_link_arm, pendulum"));
}

TEST_CASE("registry: a user's model registers, resolves its defaults and makes its plant", "[plant][registry]") {
  RegisterPlant(SpringModel("test_spring"));
  CHECK(FindPlantModel("test_spring")->dof == 1);
  PlantSpec spec;
  spec.model = "test_spring";
  spec.parameters["stiffness"] = {18.0};
  PlantParameters r = ResolvedPlantParameters(spec);
  CHECK(r.at("mass") == std::vector<double>{2.0});       // default
  CHECK(r.at("stiffness") == std::vector<double>{18.0});  // given
  auto plant = MakePlant(spec);
  REQUIRE(plant->dof() == 1);
  double q = 0.5, qd = 0.0, tau = 0.0, qdd = 0.0;
  plant->Acceleration(&q, &qd, &tau, &qdd);
  CHECK(qdd == Approx(-18.0 * 0.5 / 2.0));
  // Its name is taken now; a second registration is refused, as is one of a built-in's name.
  CHECK_THROWS_WITH(RegisterPlant(SpringModel("test_spring")), Catch::Contains("already registered"));
  CHECK_THROWS_WITH(RegisterPlant(SpringModel("pendulum")), Catch::Contains("already registered"));
}

TEST_CASE("registry: a spec can hold its model directly, without registering it", "[plant][registry]") {
  PlantSpec spec;
  spec.custom = std::make_shared<const PlantModel>(SpringModel("unregistered_spring"));
  CHECK(spec.ModelName() == "unregistered_spring");
  CHECK(PlantDof(spec) == 1);
  CHECK(MakePlant(spec)->dof() == 1);
  CHECK_THROWS_AS(FindPlantModel("unregistered_spring"), InputError);
}

TEST_CASE("registry: bad parameters and bad models are InputErrors that name them", "[plant][registry][bad-input]") {
  PlantSpec spec;
  spec.model = "pendulum";
  spec.parameters["p"] = {1.0, 2.0, 3.0};  // a two_link_arm parameter
  CHECK_THROWS_WITH(MakePlant(spec), Catch::Contains("plant.p is not a parameter of plant model 'pendulum'") &&
                                         Catch::Contains("mass"));
  spec.parameters = {{"mass", {1.0, 2.0}}};
  CHECK_THROWS_WITH(MakePlant(spec), Catch::Contains("plant.mass must be one number"));
  spec.parameters = {{"mass", {-1.0}}};
  CHECK_THROWS_WITH(MakePlant(spec), Catch::Contains("plant.mass entry = -1"));
  spec.parameters = {{"gravity", {NAN}}};
  CHECK_THROWS_WITH(MakePlant(spec), Catch::Contains("plant.gravity must hold finite numbers"));

  PlantModel no_factory = SpringModel("no_factory");
  no_factory.make = nullptr;
  CHECK_THROWS_WITH(RegisterPlant(no_factory), Catch::Contains("no factory"));
  PlantModel no_dof = SpringModel("no_dof");
  no_dof.dof = 0;
  CHECK_THROWS_WITH(RegisterPlant(no_dof), Catch::Contains("dof = 0"));
  PlantModel common_key = SpringModel("common_key");
  common_key.parameters.push_back({"initial_position", {0.0}, false});
  CHECK_THROWS_WITH(RegisterPlant(common_key), Catch::Contains("initial_position"));
  // Per-joint limit lists: none or one per joint (the closed loop indexes them by joint).
  PlantModel short_limits = SpringModel("short_limits");
  short_limits.velocity_limit_rad_s = {1.0, 2.0};
  CHECK_THROWS_WITH(RegisterPlant(short_limits),
                    Catch::Contains("model 'short_limits' has 2 velocity_limit_rad_s entries; it must have none or dof = 1"));
  PlantModel half_limits = SpringModel("half_limits");
  half_limits.position_lower_rad = {-1.0};
  CHECK_THROWS_WITH(RegisterPlant(half_limits), Catch::Contains("needs both position_lower_rad and position_upper_rad"));
  CHECK_THROWS_AS(FindPlantModel("no_factory"), InputError);  // nothing half-registered
}
