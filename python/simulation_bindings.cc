// simulate / simulate_batch: the C++ simulator with the GIL released; the figures of
// `ofbtune simulate --json` as attributes, and the recorded time series as NumPy arrays of shape
// (samples,) or (samples, joints). The simulator records rows (TimeSeriesRow); each series is
// copied once from them into a std::vector that the NumPy array then owns (a capsule), so the
// array is not copied again.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cassert>
#include <optional>

#include "bindings.h"
#include "ofbtune/error.h"
#include "ofbtune/simulation/simulator.h"
#include "ofbtune/simulation/summary_json.h"
#include "ofbtune/simulation/uncertainty_spread.h"

namespace ofbtune::python {
namespace {

/// The series names, in the order of `ofbtune simulate --csv` (tau_u is the row's torque).
constexpr const char* kJointSeries[] = {"q", "x_d", "xhat", "xhatdot", "qdot", "u", "tau_u"};
constexpr int kJointSeriesCount = 7;

/// The recorded series as columns: t, tau_c, tau_p (one value per sample) and the per-joint ones
/// (samples x joints, row-major). Built without the GIL; the rows are freed as they are copied.
struct Columns {
  size_t samples = 0, joints = 0;
  std::vector<double> t, tau_c, tau_p;
  std::vector<double> joint[kJointSeriesCount];
};

Columns TakeColumns(SimulationSummary& s) {
  Columns c;
  const size_t m = s.series.size(), n = s.rms_tracking_deg.size();
  c.samples = m;
  c.joints = n;
  c.t.resize(m);
  c.tau_c.resize(m);
  c.tau_p.resize(m);
  for (auto& v : c.joint) v.resize(m * n);
  for (size_t i = 0; i < m; ++i) {
    const TimeSeriesRow row = std::move(s.series[i]);  // freed right after its copy, while in cache
    c.t[i] = row.t;
    c.tau_c[i] = row.tau_c;
    c.tau_p[i] = row.tau_p;
    const std::vector<double>* values[kJointSeriesCount] = {&row.q, &row.x_d, &row.xhat, &row.xhatdot,
                                                            &row.qdot, &row.u, &row.torque};
    for (int k = 0; k < kJointSeriesCount; ++k) {
      assert(values[k]->size() == n);
      std::copy(values[k]->begin(), values[k]->end(), c.joint[k].begin() + i * n);
    }
  }
  std::vector<TimeSeriesRow>().swap(s.series);
  return c;
}

/// A read-only NumPy array that owns `values` (moved into a capsule; no copy).
py::array Adopt(std::vector<double>&& values, const std::vector<py::ssize_t>& shape) {
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  py::array a(py::dtype::of<double>(), shape, {}, owned->data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

struct RunOutput {
  SimulationSummary summary;  ///< series moved out into `columns`
  std::optional<Columns> columns;
};

/// The Python view of one run: the figures (as `ofbtune simulate --json`) and the series.
class SimulationResult {
 public:
  explicit SimulationResult(RunOutput run)
      : json_(SimulationSummaryJson(run.summary)), figures_(ToPython(json_)) {
    for (const char* key : {"rms_tracking_deg", "rms_estimation_deg_per_s", "rms_torque_Nm", "peak_torque_Nm"})
      if (!figures_[key].is_none()) figures_[key] = py::array_t<double>::ensure(py::object(figures_[key]));
    if (!run.columns) return;
    Columns& c = *run.columns;
    const auto m = static_cast<py::ssize_t>(c.samples), n = static_cast<py::ssize_t>(c.joints);
    series_["t"] = Adopt(std::move(c.t), {m});
    for (int k = 0; k < kJointSeriesCount; ++k) series_[kJointSeries[k]] = Adopt(std::move(c.joint[k]), {m, n});
    series_["tau_c"] = Adopt(std::move(c.tau_c), {m});
    series_["tau_p"] = Adopt(std::move(c.tau_p), {m});
  }
  py::object Figure(const char* key) const { return figures_[key]; }
  py::object Series(const std::string& key) const {
    if (!series_.contains(key.c_str()))
      throw py::attribute_error("series '" + key + "' was not recorded: simulate(..., series=True) records it");
    return series_[key.c_str()];
  }
  py::object ToDict() const { return ToPython(json_); }
  const py::dict& series() const { return series_; }

 private:
  nlohmann::json json_;
  py::dict figures_;
  py::dict series_;
};

/// The scenario a run simulates: the argument, with `gains`, `integrator` and `step_s` applied
/// the way `ofbtune simulate --gains --integrator --step-s` applies them, then validated.
Scenario PrepareScenario(const py::handle& scenario, const std::optional<Gains>& gains,
                         const std::optional<std::string>& integrator, std::optional<double> step_s,
                         const std::string& where) {
  Scenario s = ScenarioArgument(scenario, where);
  if (gains) s.gains = *gains;
  if (integrator) s.integrator.method = ParseIntegratorMethod(*integrator, "integrator");
  if (step_s) {
    Require(*step_s > 0.0, where + ": step_s = " + FormatNumber(*step_s) + " is not allowed: it must be > 0 (or None)");
    s.integrator.step_s = *step_s;
  }
  s.Validate();
  return s;
}

std::optional<Gains> OptionalGains(const py::object& gains) {
  if (gains.is_none()) return std::nullopt;
  return GainsArgument(gains, "gains");
}

RunOutput Finish(SimulationSummary summary, bool series) {
  RunOutput out{std::move(summary), std::nullopt};
  if (series) out.columns = TakeColumns(out.summary);
  return out;
}

SimulationResult SimulateOne(const py::object& scenario, const py::object& gains, const std::optional<std::string>& integrator,
                             std::optional<double> step_s, bool series) {
  const Scenario s = PrepareScenario(scenario, OptionalGains(gains), integrator, step_s, "scenario");
  SimulationOptions options;
  options.record_series = series;
  RunOutput run;
  {
    py::gil_scoped_release release;
    run = Finish(Simulate(s, options), series);
  }
  return SimulationResult(std::move(run));
}

std::vector<SimulationResult> SimulateMany(const py::sequence& scenarios, const py::object& gains,
                                           const std::optional<std::string>& integrator, std::optional<double> step_s,
                                           int threads, bool series) {
  Require(threads >= 0, "threads = " + std::to_string(threads) + " is not allowed: it must be >= 0 (0 = all cores)");
  const std::optional<Gains> g = OptionalGains(gains);
  std::vector<Scenario> set;
  for (size_t i = 0; i < scenarios.size(); ++i)
    set.push_back(PrepareScenario(scenarios[i], g, integrator, step_s, "scenarios[" + std::to_string(i) + "]"));
  SimulationOptions options;
  options.record_series = series;
  std::vector<RunOutput> runs;
  {
    py::gil_scoped_release release;
    for (auto& summary : SimulateBatch(set, threads, options)) runs.push_back(Finish(std::move(summary), series));
  }
  std::vector<SimulationResult> results;
  for (auto& run : runs) results.emplace_back(std::move(run));
  return results;
}

/// simulate_uncertainty: the nominal run and every plant sample of the scenario's [uncertainty]
/// (the figures per sample as NumPy arrays, NaN where a sample failed), as `ofbtune simulate
/// --uncertainty --json` has them.
py::dict SimulateUncertainty(const py::object& scenario, const py::object& gains, std::optional<int> samples,
                             const std::optional<std::string>& sampling, std::optional<std::uint64_t> seed, int threads,
                             const std::optional<std::string>& integrator, std::optional<double> step_s) {
  Require(threads >= 0, "threads = " + std::to_string(threads) + " is not allowed: it must be >= 0 (0 = all cores)");
  Scenario s = PrepareScenario(scenario, OptionalGains(gains), integrator, step_s, "scenario");
  std::optional<UncertaintySampling> kind;
  if (sampling) kind = ParseUncertaintySampling(*sampling, "sampling");
  OverrideUncertainty(samples, kind, seed, "simulate_uncertainty", &s);
  std::vector<Scenario> set{s};
  for (Scenario& v : PlantSampleScenarios(s)) set.push_back(std::move(v));
  std::vector<SimulationSummary> runs;
  {
    py::gil_scoped_release release;
    runs = SimulateBatch(set, threads, SimulationOptions{});
  }
  const std::vector<SimulationSummary> draws(runs.begin() + 1, runs.end());
  const size_t m = draws.size(), n = static_cast<size_t>(s.dof());
  py::dict out;
  out["nominal"] = SimulationResult(RunOutput{runs[0], std::nullopt});
  out["spread"] = py::module_::import("json").attr("loads")(UncertaintySpreadJson(ComputeUncertaintySpread(runs[0], draws)).dump());
  py::list perturbations;
  std::vector<bool> diverged(m);
  for (size_t k = 0; k < m; ++k) {
    perturbations.append(py::module_::import("json").attr("loads")(PlantPerturbationJson(*set[k + 1].plant_perturbation).dump()));
    diverged[k] = draws[k].diverged;
  }
  out["perturbations"] = perturbations;
  py::array_t<bool> failed(static_cast<py::ssize_t>(m));
  for (size_t k = 0; k < m; ++k) failed.mutable_at(k) = diverged[k];
  out["diverged"] = failed;
  using Field = std::vector<double> SimulationSummary::*;
  const std::pair<const char*, Field> fields[] = {{"rms_tracking_deg", &SimulationSummary::rms_tracking_deg},
                                                  {"rms_estimation_deg_per_s", &SimulationSummary::rms_estimation_deg_per_s},
                                                  {"rms_torque_Nm", &SimulationSummary::rms_torque_Nm},
                                                  {"peak_torque_Nm", &SimulationSummary::peak_torque_Nm}};
  for (const auto& [name, field] : fields) {
    std::vector<double> values(m * n, std::nan(""));  // a failed sample has no figures
    for (size_t k = 0; k < m; ++k)
      if (!draws[k].diverged) std::copy((draws[k].*field).begin(), (draws[k].*field).end(), values.begin() + k * n);
    out[name] = Adopt(std::move(values), {static_cast<py::ssize_t>(m), static_cast<py::ssize_t>(n)});
  }
  return out;
}

}  // namespace

void RegisterSimulation(py::module_& m) {
  auto result = py::class_<SimulationResult>(
      m, "SimulationResult",
      "One run: the figures of `ofbtune simulate --json` (None for a diverged or failed run) and, when "
      "recorded, the time series as read-only NumPy arrays (SI units; (samples,) or (samples, joints)).");
  for (const char* key : {"scenario", "status", "message", "diverged", "diverged_at_s", "rms_tracking_deg",
                          "rms_estimation_deg_per_s", "rms_torque_Nm", "peak_torque_Nm", "integrator", "step_s", "steps",
                          "rhs_evaluations", "wall_time_s"})
    result.def_property_readonly(key, [key](const SimulationResult& r) { return r.Figure(key); });
  for (const char* key : {"t", "q", "x_d", "xhat", "xhatdot", "qdot", "u", "tau_u", "tau_c", "tau_p"})
    result.def_property_readonly(key, [key](const SimulationResult& r) { return r.Series(key); });
  result.def_property_readonly("series", &SimulationResult::series, "all recorded series by name (empty if not recorded)")
      .def("to_dict", &SimulationResult::ToDict, "The figures as `ofbtune simulate --json` prints them (lists, no series).")
      .def("__repr__", [](const SimulationResult& r) {
        return "<ofbtune.SimulationResult '" + r.Figure("scenario").cast<std::string>() + "' " +
               r.Figure("status").cast<std::string>() + ">";
      });

  m.def("simulate", &SimulateOne, py::arg("scenario"), py::arg("gains") = py::none(), py::kw_only(),
        py::arg("integrator") = py::none(), py::arg("step_s") = py::none(), py::arg("series") = true,
        "Simulates one scenario (a Scenario, a dict with the scenario file's keys, or a path). gains: a Gains, "
        "a dict or a gains file path, replacing the scenario's [gains]; integrator: 'rk4' or 'cvode'; step_s: "
        "the RK4 step (CVODE max step), default chosen from the scenario; series: record the time series. "
        "Runs without the GIL.");
  m.def("simulate_batch", &SimulateMany, py::arg("scenarios"), py::arg("gains") = py::none(), py::kw_only(),
        py::arg("integrator") = py::none(), py::arg("step_s") = py::none(), py::arg("threads") = 0,
        py::arg("series") = true,
        "Simulates several scenarios on `threads` threads (0 = all cores); results in input order, independent "
        "of the thread count. Same arguments as simulate.");
  m.def("simulate_uncertainty", &SimulateUncertainty, py::arg("scenario"), py::arg("gains") = py::none(), py::kw_only(),
        py::arg("samples") = py::none(), py::arg("sampling") = py::none(), py::arg("seed") = py::none(),
        py::arg("threads") = 0, py::arg("integrator") = py::none(), py::arg("step_s") = py::none(),
        "Runs the nominal scenario and every plant sample of its [uncertainty] table (the controller keeps the "
        "nominal plant), as `ofbtune simulate --uncertainty`. samples / sampling ('sobol', 'random', 'corners') / "
        "seed override the table. Returns a dict: 'nominal' (a SimulationResult), 'rms_tracking_deg', "
        "'rms_estimation_deg_per_s', 'rms_torque_Nm', 'peak_torque_Nm' (arrays of shape (samples, joints), NaN for "
        "a failed sample), 'diverged' (samples,), 'perturbations' (one dict per sample) and 'spread' (nominal, "
        "mean, worst and worst sample per figure).");
}

}  // namespace ofbtune::python
