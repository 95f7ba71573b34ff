// The campaign library: point expansion (grid order, samples from (seed, index) only), axis
// overrides on the scenario TOML (relative mismatch axes, integer keys), the results store
// (torn last row, damage, changed campaign) and the baseline comparison.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "../cli_util.h"
#include "../test_util.h"
#include "ofbtune/campaign/baseline.h"
#include "ofbtune/campaign/results.h"
#include "ofbtune/error.h"
#include "ofbtune/io/campaign_file.h"

using namespace ofbtune;
using namespace ofbtune::testing;

namespace {

Campaign Parse(const std::string& body) {
  const std::string header = "[campaign]\nscenarios = [\"" + SourcePath("scenarios/paper/table1-row2.toml") + "\"]\n";
  return ParseCampaign(header + body, ScratchPath("c.toml"));
}

}  // namespace

TEST_CASE("campaign: a grid is every combination, first axis slowest, with stable indices", "[campaign]") {
  const Campaign c = Parse(R"(
[[axis]]
name = "a"
key = "delay.controller.offset_ms"
values = [5, 10, 20]
[[axis]]
name = "b"
key = "delay.controller.amplitude_ms"
range = [1, 100]
count = 3
scale = "log"
)");
  const auto points = ExpandPoints(c);
  REQUIRE(points.size() == 9);
  CHECK(points[0].coordinates == std::vector<double>{5, 1});
  CHECK(points[1].coordinates[0] == 5);
  CHECK(points[1].coordinates[1] == Approx(10.0));
  CHECK(points[8].coordinates[0] == 20);
  CHECK(points[8].coordinates[1] == Approx(100.0));
  for (size_t i = 0; i < points.size(); ++i) CHECK(points[i].index == static_cast<long>(i));
  CHECK(PointScenario(c, points[4]).delay_controller.offset_s() == Approx(10e-3));
}

TEST_CASE("campaign: samples come from (seed, index) only, inside their ranges; the seed changes them", "[campaign]") {
  for (const char* method : {"sobol", "random"}) {
    const std::string body = std::string("kind = 'samples'\nsamples = 64\nmethod = '") + method + "'\nseed = 7\n" + R"(
[[axis]]
name = "a"
key = "delay.controller.offset_ms"
range = [5, 40]
[[axis]]
name = "n"
key = "observer.hidden_neurons"
range = [2, 8]
integer = true
)";
    const std::string text = "[campaign]\nscenarios = [\"" + SourcePath("scenarios/paper/table1-row2.toml") + "\"]\n" + body;
    const auto a = ExpandPoints(ParseCampaign(text, "c.toml"));
    const auto b = ExpandPoints(ParseCampaign(text, "c.toml"));
    const auto other = ExpandPoints(ParseCampaign(Replace(text, "seed = 7", "seed = 8"), "c.toml"));
    REQUIRE(a.size() == 64);
    double mean = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
      CHECK(a[i].coordinates == b[i].coordinates);
      CHECK(a[i].coordinates[0] >= 5.0);
      CHECK(a[i].coordinates[0] < 40.0);
      CHECK(a[i].coordinates[1] == std::floor(a[i].coordinates[1]));
      CHECK(a[i].coordinates[1] >= 2.0);
      CHECK(a[i].coordinates[1] <= 8.0);
      mean += a[i].coordinates[0] / 64.0;
    }
    CHECK(mean == Approx(22.5).margin(3.0));
    CHECK(a[3].coordinates != other[3].coordinates);
  }
  CHECK(PointSeed(1, 5) == PointSeed(1, 5));
  CHECK(PointSeed(1, 5) != PointSeed(1, 6));
  CHECK(PointSeed(1, 5) != PointSeed(2, 5));
}

TEST_CASE("campaign: the mismatch shortcut copies the controller delay to the plant and shifts it", "[campaign]") {
  const Campaign c = Parse(R"(
[[axis]]
name = "offset"
shortcut = "delay_offset_ms"
values = [20]
[[axis]]
name = "mismatch"
shortcut = "mismatch_offset_ms"
values = [6]
[[axis]]
name = "n"
shortcut = "hidden_neurons"
values = [3]
)");
  const Scenario s = PointScenario(c, ExpandPoints(c).at(0));
  CHECK(s.delay_controller.offset_s() == Approx(20e-3));
  CHECK(s.delay_plant.offset_s() == Approx(26e-3));            // controller's 20 ms + 6 ms
  CHECK(s.delay_plant.amplitude_s() == Approx(2e-3));          // copied from [delay.controller]
  CHECK(s.observer.hidden_neurons == 3);
}

TEST_CASE("campaign: bad files name the key and line; a bad axis value names the point and the key", "[campaign]") {
  auto message = [](const std::string& body) {
    try {
      Parse(body);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message("colour = 1\n"), Catch::Contains("c.toml:3: unknown key 'colour' in [campaign]"));
  CHECK_THAT(message("[task]\nkind = 'falsify'\n"), Catch::Contains("not available yet"));
  CHECK_THAT(message("[[axis]]\nname = 'a'\nkey = 'x.y'\nvalues = [1]\ncount = 2\n"), Catch::Contains("count and scale go with range"));
  CHECK_THAT(message("[[axis]]\nname = 'status'\nkey = 'x.y'\nvalues = [1]\n"), Catch::Contains("is a results column"));
  CHECK_THAT(message("[[axis]]\nname = 'a'\nshortcut = 'nope'\nvalues = [1]\n"), Catch::Contains("allowed: delay_offset_ms"));
  CHECK_THAT(message("[baseline.figures.margin]\nabs = 1\n"), Catch::Contains("unknown key 'abs' in [baseline.figures.margin]"));
  const Campaign c = Parse("[[axis]]\nname = 'a'\nkey = 'delay.controller.colour'\nvalues = [1]\n");
  try {
    PointScenario(c, ExpandPoints(c).at(0));
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("point 0 (a = 1)") && Catch::Contains("unknown key 'colour' in [delay.controller]"));
  }
  const Campaign t = Parse("[[axis]]\nname = 'a'\nkey = 'delay.controller'\nvalues = [1]\n");
  CHECK_THROWS_WITH(PointScenario(t, ExpandPoints(t).at(0)), Catch::Contains("names a table"));
}

TEST_CASE("results store: a torn last row is dropped on resume; damage inside or a changed campaign refuses", "[campaign]") {
  const std::string dir = ScratchPath("store");
  const std::vector<std::string> header{"point", "x", "check"};
  {
    ResultsStore s(dir, header, "fp1", false);
    for (int i = 0; i < 3; ++i) s.Append({std::to_string(i), "v" + std::to_string(i)});
  }
  CHECK_THROWS_WITH(ResultsStore(dir, header, "fp1", false), Catch::Contains("use --resume"));
  std::string text = Slurp(dir + "/results.csv");
  std::ofstream(dir + "/results.csv") << text.substr(0, text.size() - 5);  // power cut mid-row
  {
    ResultsStore s(dir, header, "fp1", true);
    CHECK(s.finished() == std::set<long>{0, 1});
    CHECK(s.dropped_rows() == 1);
    s.Append({"2", "again"});
  }
  const ResultsFile f = ReadResultsFile(dir + "/results.csv");
  REQUIRE(f.rows.size() == 3);
  CHECK(f.rows[2][1] == "again");
  CHECK(f.dropped == 0);
  CHECK_THROWS_WITH(ResultsStore(dir, header, "fp2", true), Catch::Contains("fingerprint differs"));
  CHECK_THROWS_WITH(ResultsStore(dir, {"point", "y", "check"}, "fp1", true), Catch::Contains("columns differ"));
  text = Slurp(dir + "/results.csv");
  std::ofstream(dir + "/results.csv") << Replace(text, "v1", "v9");  // a changed row inside
  CHECK_THROWS_WITH(ResultsStore(dir, header, "fp1", true), Catch::Contains("damaged row before the last"));
}

TEST_CASE("baseline: tolerances pass small changes; a changed figure, a new divergence, a lost figure regress", "[campaign]") {
  FigureRecord a{"0", "ok", {{"rms_1", 1.0}, {"margin", 0.5}}};
  FigureRecord b = a;
  auto tol = [](const std::string& f) { return f == "margin" ? Tolerance{0.1, 0.0} : Tolerance{0.0, 1e-3}; };
  b.figures["rms_1"] = 1.0005;
  b.figures["margin"] = 0.59;
  CHECK(CompareWithBaseline({a}, {b}, tol).regressions.empty());
  b.figures["rms_1"] = 1.002;
  auto c = CompareWithBaseline({a}, {b}, tol);
  REQUIRE(c.regressions.size() == 1);
  CHECK(c.regressions[0].figure == "rms_1");
  b = a;
  b.status = "diverged";
  c = CompareWithBaseline({a}, {b}, tol);
  REQUIRE(c.regressions.size() == 1);
  CHECK_THAT(c.regressions[0].what, Catch::Contains("NEW DIVERGENCE"));
  b = a;
  b.figures["margin"] = std::nullopt;
  CHECK(CompareWithBaseline({a}, {b}, tol).regressions.size() == 1);
  b.key = "1";
  c = CompareWithBaseline({a}, {b}, tol);
  CHECK(c.missing_in_baseline == 1);
  CHECK(c.compared == 0);
  REQUIRE(c.regressions.size() == 1);  // the baseline's run "0" is gone
  CHECK(c.regressions[0].key == "0");
  CHECK_THAT(c.regressions[0].what, Catch::Contains("MISSING"));
  CHECK(CompareWithBaseline({a}, {a, b}, tol).regressions.empty());
  // The same index at other coordinates is not the same point; a coordinate only one has is fine.
  FigureRecord at5 = a, at10 = a;
  at5.coordinates = {{"offset_ms", "5"}};
  at10.coordinates = {{"offset_ms", "10"}, {"f", "1.5"}};
  c = CompareWithBaseline({at5}, {at10}, tol);
  REQUIRE(c.regressions.size() == 1);
  CHECK_THAT(c.regressions[0].what, Catch::Contains("offset_ms: 5 -> 10"));
  at10.coordinates["offset_ms"] = "5";
  CHECK(CompareWithBaseline({at5}, {at10}, tol).regressions.empty());
  const auto round = ParseBaselineJson(BaselineJson({a}).dump(), "b.json");
  CHECK(CompareWithBaseline(round, {a}, tol).regressions.empty());
  CHECK_THROWS_WITH(ParseBaselineJson("{}", "b.json"), Catch::Contains("b.json: not a baseline"));
}

TEST_CASE("campaign: the certify modes of one coordinate share its seed; other coordinates do not", "[campaign]") {
  const Campaign c = Parse(R"(
[task]
kind = "tune"
certify = "both"
[[axis]]
name = "a"
key = "delay.controller.offset_ms"
values = [5, 10]
)");
  const auto points = ExpandPoints(c);
  REQUIRE(points.size() == 4);
  CHECK(points[0].coordinates == points[1].coordinates);
  CHECK(points[0].certify != points[1].certify);
  CHECK(points[0].seed == points[1].seed);
  CHECK(points[2].seed == points[3].seed);
  CHECK(points[0].seed != points[2].seed);
}
