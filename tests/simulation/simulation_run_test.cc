// SimulationRun (a run advanced in pieces) and SimulateBatchWithProbe (the divergence probe's
// two stages): bit for bit what one uninterrupted run gives.
#include <catch2/catch.hpp>
#include <atomic>
#include <initializer_list>

#include "ofbtune/model/uncertainty.h"
#include "ofbtune/simulation/simulator.h"
#include "../test_util.h"

using namespace ofbtune;
using namespace ofbtune::testing;

namespace {

/// Every figure of two summaries is the same double (the wall time aside).
void RequireSameRun(const SimulationSummary& a, const SimulationSummary& b) {
  CHECK(a.scenario == b.scenario);
  CHECK(a.status == b.status);
  CHECK(a.message == b.message);
  CHECK(a.diverged == b.diverged);
  CHECK(a.diverged_at_s == b.diverged_at_s);
  CHECK(a.rms_tracking_deg == b.rms_tracking_deg);
  CHECK(a.rms_estimation_deg_per_s == b.rms_estimation_deg_per_s);
  CHECK(a.rms_torque_Nm == b.rms_torque_Nm);
  CHECK(a.peak_torque_Nm == b.peak_torque_Nm);
  CHECK(a.peak_tracking_deg == b.peak_tracking_deg);
  CHECK(a.max_weight_norms == b.max_weight_norms);
  CHECK(a.steps == b.steps);
  CHECK(a.rhs_evaluations == b.rhs_evaluations);
  CHECK(a.method == b.method);
  CHECK(a.step_s == b.step_s);
  CHECK(a.series.t == b.series.t);
  CHECK(a.series.q == b.series.q);
  CHECK(a.series.xhatdot == b.series.xhatdot);
  CHECK(a.series.torque == b.series.torque);
  CHECK(a.series.state == b.series.state);
}

/// The run advanced to each time of `pieces` in turn, then finished.
SimulationSummary InPieces(const Scenario& s, std::initializer_list<double> pieces, const SimulationOptions& options = {}) {
  SimulationRun run(s, options);
  for (double t : pieces) {
    run.Advance(t);
    if (run.status() == SimulationStatus::kCompleted) {
      CHECK(run.time_s() <= std::min(t, s.duration_s) + 1e-9);  // the last grid step before t
      CHECK(run.time_s() > std::min(t, s.duration_s) - run.step_s() - 1e-9);
    }
  }
  return run.Finish();
}

Scenario ShortRow2() {
  Scenario s = PaperScenario();
  s.duration_s = 3.0;
  return s;
}

/// Table I row 2 with gains at which the +30 % plant-delay offset diverges after ~4.9 s.
Scenario Diverging() {
  Scenario s = PaperScenario();
  s.duration_s = 6.0;
  s.gains.alpha = 60.0;
  s.gains.k1 = 240.0;
  s.gains.k2 = 120.0;
  s.gains.k3 = 40.0;
  s.delay_plant = DelayProfile::Sinusoid(2e-3, 0.1, 13e-3);
  return s;
}

/// The URDF two-link arm with a heavier, more frictional true plant than the controller's model.
Scenario UncertainUrdfArm() {
  Scenario s = LoadScenarioFile(SourcePath("scenarios/robots/two_link_arm.toml"));
  s.duration_s = 2.0;
  UncertaintySpec u;
  u.scale = UncertainRange{1.2, 1.2};
  u.friction_scale = {UncertainRange{1.5, 1.5}};
  u.samples = 1;
  s.plant_perturbation = SamplePlantPerturbations(u).front();
  return s;
}

}  // namespace

TEST_CASE("simulation run: advanced in pieces, RK4 gives the uninterrupted run bit for bit", "[simulator][run]") {
  SimulationOptions record;
  record.record_series = record.record_state = true;
  const Scenario row2 = ShortRow2(), urdf = UncertainUrdfArm(), diverging = Diverging();
  for (const Scenario* s : {&row2, &urdf, &diverging}) {
    INFO(s->name);
    const SimulationSummary whole = Simulate(*s, record);
    REQUIRE(whole.steps > 100);
    REQUIRE(!whole.series.empty());
    RequireSameRun(InPieces(*s, {s->duration_s}, record), whole);
    RequireSameRun(InPieces(*s, {0.3 * s->duration_s, s->duration_s}, record), whole);
    // Off-grid times, a repeated time, a time beyond the end.
    RequireSameRun(InPieces(*s, {0.1234, 0.55 * s->duration_s, 0.55 * s->duration_s, 2.0 * s->duration_s}, record),
                   whole);
  }
  const SimulationSummary diverged = Simulate(diverging);
  REQUIRE(diverged.status == SimulationStatus::kDiverged);
  REQUIRE(*diverged.diverged_at_s > 0.55 * diverging.duration_s);  // the pieces above end before it
}

TEST_CASE("simulation run: CVODE is not resumable, its first Advance runs to the end", "[simulator][run][cvode]") {
  Scenario s = PaperScenario();
  s.duration_s = 1.0;
  s.integrator.method = IntegratorMethod::kCvode;
  SimulationRun run(s);
  CHECK_FALSE(run.resumable());
  run.Advance(0.25);
  CHECK(run.time_s() == 1.0);
  RequireSameRun(run.Finish(), Simulate(s));
  s.integrator.method = IntegratorMethod::kRk4;
  CHECK(SimulationRun(s).resumable());
}

TEST_CASE("batch with a probe: the whole runs continued from the probe, or the probe's own summaries",
          "[simulator][batch][run]") {
  std::vector<Scenario> stable;
  for (const char* name : {"paper/table1-row1", "paper/table1-row2", "paper/table2-offset-plus30"}) {
    stable.push_back(PaperScenario(name));
    stable.back().duration_s = 3.0;
  }
  stable.push_back(UncertainUrdfArm());
  const std::vector<SimulationSummary> whole = SimulateBatch(stable, 1);
  for (int threads : {1, 2}) {
    INFO(threads << " threads");
    const ProbedBatch b = SimulateBatchWithProbe(stable, 0.1, threads);
    CHECK_FALSE(b.stopped_in_probe);
    REQUIRE(b.runs.size() == stable.size());
    for (size_t i = 0; i < stable.size(); ++i) RequireSameRun(b.runs[i], whole[i]);
  }
  // A run that diverges within its probe (at ~4.9 s of 6, a probe of 90 %): every run stops at
  // its probe time, with that run's summary there.
  std::vector<Scenario> set = stable;
  set.insert(set.begin() + 1, Diverging());
  const SimulationSummary diverging = Simulate(set[1]);
  REQUIRE(diverging.status == SimulationStatus::kDiverged);
  REQUIRE(*diverging.diverged_at_s < 0.9 * set[1].duration_s);
  for (int threads : {1, 2}) {
    INFO(threads << " threads");
    const ProbedBatch b = SimulateBatchWithProbe(set, 0.9, threads);
    CHECK(b.stopped_in_probe);
    REQUIRE(b.runs.size() == set.size());
    RequireSameRun(b.runs[1], diverging);
    for (size_t i = 0; i < set.size(); ++i) {
      if (i == 1) continue;
      SimulationRun probe(set[i]);
      probe.Advance(std::round(0.9 * set[i].duration_s / probe.step_s()) * probe.step_s());
      RequireSameRun(b.runs[i], probe.Finish());
      CHECK(b.runs[i].status == SimulationStatus::kCompleted);
      CHECK(b.runs[i].steps < whole[i - (i > 1 ? 1 : 0)].steps);
    }
  }
  // Diverging after the probe: the whole runs, that one diverged.
  const ProbedBatch late = SimulateBatchWithProbe(set, 0.1, 2);
  CHECK_FALSE(late.stopped_in_probe);
  RequireSameRun(late.runs[1], diverging);
}

TEST_CASE("batch with a probe: the cancel flag stops either stage", "[simulator][batch][run][limits]") {
  Scenario s = PaperScenario();  // 3200 steps of 6.25 ms
  std::atomic<bool> cancel{true};
  SimulationOptions options;
  options.cancel = &cancel;
  REQUIRE(SimulationRun(s).step_s() == Approx(6.25e-3));
  // The flag is polled every 1024 steps. A probe of 1600 steps stops within it.
  ProbedBatch in_probe = SimulateBatchWithProbe({s, s}, 0.5, 2, options);
  CHECK(in_probe.stopped_in_probe);
  for (const auto& r : in_probe.runs) {
    CHECK(r.status == SimulationStatus::kInterrupted);
    CHECK(r.steps == 1024);
  }
  // A probe of 320 steps ends first; the continuation stops.
  ProbedBatch continued = SimulateBatchWithProbe({s, s}, 0.1, 2, options);
  CHECK_FALSE(continued.stopped_in_probe);
  for (const auto& r : continued.runs) {
    CHECK(r.status == SimulationStatus::kInterrupted);
    CHECK(r.steps == 1024);
  }
}
