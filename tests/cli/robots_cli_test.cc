// End-to-end: the URDF robots of robots/ through `ofbtune simulate` and `ofbverify check
// --scenario` (README "Your own robot"), and a bad URDF as exit 2 with nothing written.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "../cli_util.h"
#include "../test_util.h"

using namespace ofbtune;
using namespace ofbtune::testing;

namespace {
std::string Robot(const std::string& name) { return SourcePath("scenarios/robots/" + name + ".toml"); }
}  // namespace

TEST_CASE("simulate runs every robot scenario, JSON has one figure per joint", "[cli]") {
  const std::pair<const char*, size_t> robots[] = {{"two_link_arm", 2}, {"three_link_vertical", 3}, {"puma560", 6}};
  for (const auto& [name, joints] : robots) {
    INFO(name);
    auto r = RunCommand(BinaryPath("ofbtune") + " simulate " + Robot(name) + " --json");
    REQUIRE(r.status == 0);
    auto json = nlohmann::json::parse(r.out);
    CHECK(json["diverged"] == false);
    CHECK(json["rms_tracking_deg"].size() == joints);
    CHECK(json["peak_torque_Nm"].size() == joints);
  }
  auto table = RunCommand(BinaryPath("ofbtune") + " simulate " + Robot("puma560"));
  REQUIRE(table.status == 0);
  CHECK_THAT(table.out, Catch::Contains("puma560") && Catch::Contains("ok"));
}

TEST_CASE("ofbverify check --scenario takes a robot scenario's delay set as for the paper's arm", "[cli]") {
  const std::string gains = WriteScratch("gains.json", R"({"alpha": 10, "k1": 30, "k2": 15, "k3": 5, "omega": 0.1,
                                                           "gamma_w": 1e4, "gamma_v1": 1e3, "gamma_v2": 1e3})");
  auto paper = RunCommand(BinaryPath("ofbverify") + " check " + gains + " --scenario " +
                          SourcePath("scenarios/paper/table1-row2.toml") + " --json");
  auto robot = RunCommand(BinaryPath("ofbverify") + " check " + gains + " --scenario " + Robot("puma560") + " --json");
  REQUIRE(robot.status == paper.status);
  auto a = nlohmann::json::parse(paper.out), b = nlohmann::json::parse(robot.out);
  CHECK(a["certified"] == b["certified"]);  // condition (21) does not depend on the plant
}

TEST_CASE("a bad URDF is exit 2 naming the file and link, with nothing written", "[cli]") {
  const std::string scenario = Replace(ReadFile(Robot("puma560")), "tip_link = \"tool0\"", "tip_link = \"hand\"");
  const std::string path = WriteScratch("bad-robot.toml", Replace(scenario, "../../robots/puma560.urdf",
                                                                  SourcePath("robots/puma560.urdf")));
  const std::string csv = ScratchPath("bad-robot.csv");
  auto r = RunCommand(BinaryPath("ofbtune") + " simulate " + path + " --csv " + csv);
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("bad-robot.toml:") && Catch::Contains("puma560.urdf: no link 'hand'"));
  CHECK_FALSE(Exists(csv));
}
