// Plant uncertainty of the built-in models: what each perturb hook maps a draw to, and what it
// refuses (with the key and the reason).
#include <catch2/catch.hpp>
#include <cmath>

#include "ofbtune/error.h"
#include "ofbtune/model/plant.h"

using namespace ofbtune;

namespace {
std::string ErrorOf(const PlantSpec& spec, const PlantPerturbation& d) {
  try {
    PerturbedPlantParameters(spec, d, "case: ");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
PlantSpec Model(const std::string& name) {
  PlantSpec s;
  s.model = name;
  return s;
}
}  // namespace

TEST_CASE("two_link_arm: one common mass and inertia factor scales M exactly, friction per joint", "[perturbation]") {
  const PlantSpec arm = Model("two_link_arm");
  PlantPerturbation d;
  d.mass_scale = {1.25};
  d.inertia_scale = {1.25, 1.25};
  d.friction_scale = {2.0, 0.5};
  auto nominal = MakePlant(arm), perturbed = MakePerturbedPlant(arm, d);
  for (double q2 : {-2.0, 0.0, 0.7, 3.0}) {
    const double q[2] = {0.3, q2};
    double M[4], Mp[4];
    nominal->InertiaMatrix(q, M);
    perturbed->InertiaMatrix(q, Mp);
    for (int i = 0; i < 4; ++i) CHECK(Mp[i] == Approx(1.25 * M[i]).epsilon(1e-14));
  }
  const PlantParameters r = PerturbedPlantParameters(arm, d, "");
  CHECK(r.at("friction") == std::vector<double>{5.3 * 2.0, 1.1 * 0.5});
  CHECK(r.at("disturbance_amplitude") == std::vector<double>{0.2, 0.1});
}

TEST_CASE("two_link_arm refuses what it cannot represent, naming the item and URDF plants", "[perturbation]") {
  const PlantSpec arm = Model("two_link_arm");
  PlantPerturbation payload;
  payload.payload_mass_kg = 0.5;
  CHECK_THAT(ErrorOf(arm, payload), Catch::StartsWith("case: payload_mass_kg = 0.5") && Catch::Contains("URDF"));
  PlantPerturbation mass_only;
  mass_only.mass_scale = {1.1};
  CHECK_THAT(ErrorOf(arm, mass_only), Catch::Contains("mass_scale (1.1) and inertia_scale (1) differ"));
  PlantPerturbation per_link;
  per_link.mass_scale = {1.1, 1.2};
  per_link.inertia_scale = {1.1, 1.2};
  CHECK_THAT(ErrorOf(arm, per_link), Catch::Contains("mass_scale = [1.1, 1.2]") && Catch::Contains("common factor"));
  PlantPerturbation bad_friction;
  bad_friction.friction_scale = {1.0, 1.0, 1.0};
  CHECK_THAT(ErrorOf(arm, bad_friction), Catch::Contains("friction_scale has 3 entries"));
  bad_friction.friction_scale = {-1.0};
  CHECK_THAT(ErrorOf(arm, bad_friction), Catch::Contains("friction_scale = [-1]: every factor must be finite and > 0"));
}

TEST_CASE("pendulum: a payload along and across the link adds its inertia and gravity torque", "[perturbation]") {
  const PlantSpec pendulum = Model("pendulum");  // m = 1 kg, l = 1 m, g = 9.81, b = 0.1
  PlantPerturbation d;
  d.payload_mass_kg = 0.5;
  d.payload_offset_m = {0.2, -0.1, 0.3};  // the third component is along the joint axis
  d.mass_scale = {0.8};
  d.friction_scale = {3.0};
  auto p = MakePerturbedPlant(pendulum, d);
  const double inertia = 0.8 * 1.0 + 0.5 * (1.2 * 1.2 + 0.1 * 0.1);
  double M;
  const double q0 = 0.0;
  p->InertiaMatrix(&q0, &M);
  CHECK(M == Approx(inertia));
  for (double q : {0.0, 0.4, -1.3}) {
    const double qd = 0.7, tau = 0.3;
    double qdd;
    p->Acceleration(&q, &qd, &tau, &qdd);
    const double gravity = 9.81 * (0.8 * 1.0 * std::sin(q) + 0.5 * (1.2 * std::sin(q) - 0.1 * std::cos(q)));
    CHECK(qdd == Approx((tau - 0.3 * qd - gravity) / inertia));
  }
  // energy: kinetic + potential, whose gradient is the gravity torque
  const double q = 0.4, h = 1e-6, zero = 0.0;
  const double qp = q + h, qm = q - h;
  const double dV = (p->Energy(&qp, &zero) - p->Energy(&qm, &zero)) / (2 * h);
  CHECK(dV == Approx(9.81 * (0.8 * std::sin(q) + 0.5 * (1.2 * std::sin(q) - 0.1 * std::cos(q)))).epsilon(1e-6));
  PlantPerturbation inertia_scale;
  inertia_scale.inertia_scale = {1.1};
  CHECK_THAT(ErrorOf(pendulum, inertia_scale), Catch::Contains("inertia_scale = 1.1") && Catch::Contains("point mass"));
}

TEST_CASE("a model without a perturb hook supports no plant uncertainty", "[perturbation]") {
  PlantModel m;
  m.name = "no_perturb_test_model";
  m.dof = 1;
  m.make = [](const PlantParameters& r) {
    PlantSpec pendulum;
    pendulum.model = "pendulum";
    pendulum.parameters = r;
    return MakePlant(pendulum);
  };
  PlantSpec spec;
  spec.custom = std::make_shared<PlantModel>(m);
  CHECK_THAT(ErrorOf(spec, PlantPerturbation{}), Catch::Contains("supports no plant uncertainty"));
}
