// tune: the NLopt search of `ofbtune tune` with the GIL released. A progress callable gets one
// dict per evaluation; Ctrl-C (SIGINT) stops the search at the next evaluation like the CLI's
// first Ctrl-C: the best gains so far are re-simulated, certified and returned, marked
// interrupted. An exception raised by the progress callable also stops the search, and is then
// re-raised (KeyboardInterrupt from it counts as Ctrl-C).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <functional>
#include <map>
#include <optional>

#include "bindings.h"
#include "ofbtune/error.h"
#include "ofbtune/io/files.h"
#include "ofbtune/ipopt/certifier.h"
#include "ofbtune/nlopt/tuner.h"
#include "ofbtune/tuning/options.h"
#include "ofbtune/tuning/problem.h"
#include "ofbtune/tuning/summary.h"

namespace ofbtune::python {
namespace {

using Setter = std::function<void(TuningOptions&, const py::handle&)>;

ParameterBounds Bounds(const py::handle& v) {
  const auto pair = v.cast<std::pair<double, double>>();
  return ParameterBounds{pair.first, pair.second};
}

/// The keyword options of tune() beyond its named arguments: TuningOptions fields by name
/// (options.h documents each; TuningOptions::Validate checks them).
const std::map<std::string, Setter>& OptionSetters() {
  static const std::map<std::string, Setter> setters = {
      {"alpha", [](TuningOptions& o, const py::handle& v) { o.alpha = Bounds(v); }},
      {"k", [](TuningOptions& o, const py::handle& v) { o.k = Bounds(v); }},
      {"tune_adaptation", [](TuningOptions& o, const py::handle& v) { o.tune_adaptation = v.cast<bool>(); }},
      {"gamma_w", [](TuningOptions& o, const py::handle& v) { o.gamma_w = Bounds(v); }},
      {"gamma_v", [](TuningOptions& o, const py::handle& v) { o.gamma_v = Bounds(v); }},
      {"k3_fraction", [](TuningOptions& o, const py::handle& v) { o.k3_fraction = v.cast<double>(); }},
      {"magnitude_variants", [](TuningOptions& o, const py::handle& v) { o.magnitude_variants = v.cast<std::vector<double>>(); }},
      {"offset_variants", [](TuningOptions& o, const py::handle& v) { o.offset_variants = v.cast<std::vector<double>>(); }},
      {"duration_s", [](TuningOptions& o, const py::handle& v) { o.duration_s = v.cast<double>(); }},
      {"search_duration_s", [](TuningOptions& o, const py::handle& v) { o.search_duration_s = v.cast<double>(); }},
      {"divergence_probe_fraction", [](TuningOptions& o, const py::handle& v) { o.divergence_probe_fraction = v.cast<double>(); }},
      {"long_run_factor", [](TuningOptions& o, const py::handle& v) { o.long_run_factor = v.cast<double>(); }},
      {"allow_plant_variants", [](TuningOptions& o, const py::handle& v) { o.allow_plant_variants = v.cast<bool>(); }},
      {"weight_estimation", [](TuningOptions& o, const py::handle& v) { o.weight_estimation = v.cast<double>(); }},
      {"weight_torque", [](TuningOptions& o, const py::handle& v) { o.weight_torque = v.cast<double>(); }},
      {"aggregation", [](TuningOptions& o, const py::handle& v) { o.aggregation = ParseAggregation(v.cast<std::string>(), "tune(aggregation)"); }},
      {"cvar_level", [](TuningOptions& o, const py::handle& v) { o.cvar_level = v.cast<double>(); }},
      {"plant_uncertainty", [](TuningOptions& o, const py::handle& v) { o.plant_uncertainty = v.cast<bool>(); }},
      {"uncertainty_samples", [](TuningOptions& o, const py::handle& v) { o.uncertainty_samples = v.cast<int>(); }},
      {"uncertainty_sampling", [](TuningOptions& o, const py::handle& v) {
         o.uncertainty_sampling = ParseUncertaintySampling(v.cast<std::string>(), "tune(uncertainty_sampling)");
       }},
      {"uncertainty_seed", [](TuningOptions& o, const py::handle& v) { o.uncertainty_seed = v.cast<std::uint64_t>(); }},
      {"max_torque_Nm", [](TuningOptions& o, const py::handle& v) { o.max_torque_Nm = v.cast<double>(); }},
      {"min_margin", [](TuningOptions& o, const py::handle& v) { o.min_margin = v.cast<double>(); }},
      {"delay_set", [](TuningOptions& o, const py::handle& v) { o.delay_set = ParseDelaySetKind(v.cast<std::string>(), "tune(delay_set)"); }},
      {"certify_run_window_only", [](TuningOptions& o, const py::handle& v) { o.certify_run_window_only = v.cast<bool>(); }},
      {"certificate_scan_points", [](TuningOptions& o, const py::handle& v) { o.certificate_scan_points = v.cast<int>(); }},
      {"divergence_penalty", [](TuningOptions& o, const py::handle& v) { o.divergence_penalty = v.cast<double>(); }},
      {"torque_penalty", [](TuningOptions& o, const py::handle& v) { o.torque_penalty = v.cast<double>(); }},
      {"local_step", [](TuningOptions& o, const py::handle& v) { o.local_step = v.cast<double>(); }},
      {"L1", [](TuningOptions& o, const py::handle& v) { o.L1 = v.cast<double>(); }},
      {"L3", [](TuningOptions& o, const py::handle& v) { o.L3 = v.cast<double>(); }},
      {"phi1_s", [](TuningOptions& o, const py::handle& v) { o.phi1_s = v.cast<double>(); }},
      {"phi2", [](TuningOptions& o, const py::handle& v) { o.phi2 = v.cast<double>(); }},
      {"algorithm", [](TuningOptions& o, const py::handle& v) { o.algorithm = v.cast<std::string>(); }},
      {"local_algorithm", [](TuningOptions& o, const py::handle& v) { o.local_algorithm = v.cast<std::string>(); }},
      {"max_time_s", [](TuningOptions& o, const py::handle& v) { o.max_time_s = v.cast<double>(); }},
      {"global_fraction", [](TuningOptions& o, const py::handle& v) { o.global_fraction = v.cast<double>(); }},
      {"population", [](TuningOptions& o, const py::handle& v) { o.population = v.cast<int>(); }},
  };
  return setters;
}

std::string OptionNames() {
  std::string names;
  for (const auto& [name, setter] : OptionSetters()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

void ApplyOption(TuningOptions& o, const std::string& key, const py::handle& value) {
  const auto it = OptionSetters().find(key);
  Require(it != OptionSetters().end(), "tune: unknown option '" + key + "' (allowed: " + OptionNames() + ")");
  try {
    it->second(o, value);
  } catch (const py::cast_error&) {
    throw InputError("tune: option '" + key + "' = " + py::repr(value).cast<std::string>() +
                     " has the wrong type (options.h documents each; bounds are (lo, hi))");
  }
}

py::dict RecordDict(const EvaluationRecord& r, const TuningSummary& s) {
  py::dict d;
  d["index"] = r.index;
  d["budget"] = s.budget;
  d["stage"] = r.stage;
  d["elapsed_s"] = r.elapsed_s;
  d["gains"] = r.gains;
  d["cost"] = r.cost;
  d["best_cost"] = r.best_cost;
  d["margin"] = r.margin;
  d["certifiable"] = r.certifiable;
  d["diverged"] = r.diverged;
  return d;
}

/// Stops the search on Ctrl-C or when the progress callable raises; keeps what it raised.
class PythonHooks {
 public:
  explicit PythonHooks(py::object progress) : progress_(std::move(progress)) {}
  ~PythonHooks() {
    py::gil_scoped_acquire gil;  // the held exception and callable are Python objects
    error_.reset();
    progress_ = py::object();
  }

  bool ShouldStop() {
    if (stop_.load()) return true;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) Catch(py::error_already_set());
    return stop_.load();
  }
  void OnEvaluation(const EvaluationRecord& r, const TuningSummary& s) {
    if (progress_.is_none() || stop_.load()) return;
    py::gil_scoped_acquire gil;
    try {
      progress_(RecordDict(r, s));
    } catch (py::error_already_set& e) {
      Catch(std::move(e));
    }
  }
  /// Re-raises what the progress callable raised (not a KeyboardInterrupt: that is Ctrl-C).
  void RaiseIfFailed() {
    if (error_) throw *error_;
  }

 private:
  void Catch(py::error_already_set e) {
    stop_.store(true);
    if (!e.matches(PyExc_KeyboardInterrupt)) error_ = std::move(e);
  }
  py::object progress_;
  std::atomic<bool> stop_{false};
  std::optional<py::error_already_set> error_;
};

class TuneResult {
 public:
  TuneResult(TuningSummary summary, std::vector<std::string> names)
      : summary_(std::move(summary)), parameter_names_(std::move(names)) {}
  const TuningSummary& summary() const { return summary_; }
  py::object gains() const { return summary_.found ? py::cast(summary_.gains) : py::none(); }
  void Save(const py::object& path) const {
    Require(summary_.exportable(), std::string("tune result: nothing to save (") + ToString(summary_.termination) + ": " +
                                       summary_.message + "); the CLI exports nothing in this case either");
    WriteFileAtomically(PathArgument(path, "TuneResult.save(path)"), summary_.GainsFileJson().dump(2) + "\n");
  }
  py::dict History() const {
    const auto& h = summary_.history;
    const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(h.size())};
    using R = EvaluationRecord;
    py::dict d;
    for (const auto& [name, member] : {std::pair{"cost", &R::cost}, {"best_cost", &R::best_cost},
                                       {"margin", &R::margin}, {"elapsed_s", &R::elapsed_s}})
      d[name] = ArrayOf<double>(h, shape, [member = member](const R& r) { return r.*member; });
    d["alpha"] = ArrayOf<double>(h, shape, [](const R& r) { return r.gains.alpha; });
    d["k"] = ArrayOf<double>(h, shape, [](const R& r) { return r.gains.k(); });
    d["certifiable"] = ArrayOf<bool>(h, shape, [](const R& r) { return r.certifiable; });
    d["diverged"] = ArrayOf<bool>(h, shape, [](const R& r) { return r.diverged; });
    py::list stage;
    for (const auto& r : h) stage.append(r.stage);
    d["stage"] = stage;
    return d;
  }
  std::string HistoryCsv() const { return summary_.HistoryCsv(parameter_names_); }

 private:
  TuningSummary summary_;
  std::vector<std::string> parameter_names_;
};

std::vector<Scenario> Scenarios(const py::object& scenarios) {
  std::vector<Scenario> list;
  if (scenarios.is_none()) return list;
  if (py::isinstance<py::list>(scenarios) || py::isinstance<py::tuple>(scenarios)) {
    const auto seq = scenarios.cast<py::sequence>();
    for (size_t i = 0; i < seq.size(); ++i) list.push_back(ScenarioArgument(seq[i], "tune(scenarios[" + std::to_string(i) + "])"));
  } else {
    list.push_back(ScenarioArgument(scenarios, "tune(scenarios)"));
  }
  return list;
}

TuneResult Tune(const py::object& scenarios, const std::string& delay, std::optional<double> mismatch, bool certify,
                int evaluations, long long seed, int threads, const py::object& progress, const py::kwargs& options) {
  TuningOptions o;
  Require(seed >= 0, "tune: seed = " + std::to_string(seed) + ": must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.certify = certify;
  o.max_evaluations = evaluations;
  o.threads = threads;
  if (mismatch) SetTableIIMismatch(*mismatch, "tune: mismatch", &o);
  for (const auto& [key, value] : options) ApplyOption(o, key.cast<std::string>(), value);
  o.Validate();
  Require(progress.is_none() || PyCallable_Check(progress.ptr()), "tune: progress must be callable (or None)");
  TuningProblem problem(TuningBaseScenarios(Scenarios(scenarios), delay), o);

  PythonHooks hooks(progress);
  TuningCallbacks callbacks;
  callbacks.on_evaluation = [&](const EvaluationRecord& r, const TuningSummary& s) { hooks.OnEvaluation(r, s); };
  callbacks.should_stop = [&] { return hooks.ShouldStop(); };
  callbacks.certifier = [&](const Gains& g, const DelaySet& set) { return CertifyRecord(g, set, CertificateOptionsFor(o)); };
  TuningSummary summary;
  {
    py::gil_scoped_release release;
    summary = ofbtune::Tune(problem, callbacks);
  }
  hooks.RaiseIfFailed();
  return TuneResult(std::move(summary), problem.parameter_names());
}

}  // namespace

void RegisterTuning(py::module_& m) {
  py::class_<TuneResult>(m, "TuneResult",
                         "What `ofbtune tune` reports: the tuned gains, why the search stopped, the before/after "
                         "figures and the certificate.")
      .def_property_readonly("gains", &TuneResult::gains, "the tuned Gains (None if nothing was found)")
      .def_property_readonly("found", [](const TuneResult& r) { return r.summary().found; })
      .def_property_readonly("exportable", [](const TuneResult& r) { return r.summary().exportable(); },
                             "found and (certified mode) confirmed by Ipopt: what the CLI writes with -o")
      .def_property_readonly("interrupted", [](const TuneResult& r) { return r.summary().interrupted; })
      .def_property_readonly("termination", [](const TuneResult& r) { return std::string(ToString(r.summary().termination)); })
      .def_property_readonly("message", [](const TuneResult& r) { return r.summary().message; })
      .def_property_readonly("exit_status", [](const TuneResult& r) { return r.summary().ExitStatus(); },
                             "the exit status `ofbtune tune` would have: 0, 1, 3, 4 or 130")
      .def_property_readonly("certified", [](const TuneResult& r) { return r.summary().certificate.certified; },
                             "Ipopt certified the tuned gains (Theorem 1, (21)) over the delay set")
      .def("to_dict", [](const TuneResult& r) { return ToPython(r.summary().ToJson()); }, "`ofbtune tune --json`.")
      .def("gains_file", [](const TuneResult& r) { return ToPython(r.summary().GainsFileJson()); },
           "The gains file `ofbtune tune -o` writes (gains + metadata), as a dict.")
      .def("save", &TuneResult::Save, py::arg("path"),
           "Writes the gains file (atomically), as `ofbtune tune -o`; ValueError if not exportable.")
      .def("history", &TuneResult::History, "Every evaluation as NumPy arrays (cost, best_cost, margin, alpha, k, ...).")
      .def("history_csv", &TuneResult::HistoryCsv, "The CSV of `ofbtune tune --history`.")
      .def("report", [](const TuneResult& r) { return r.summary().FullReport(); }, "The CLI's table and certificate line.")
      .def("__repr__", [](const TuneResult& r) { return "<ofbtune.TuneResult: " + r.summary().BriefReport() + ">"; });

  m.def("tune", &Tune, py::arg("scenarios") = py::none(), py::kw_only(), py::arg("delay") = "",
        py::arg("mismatch") = py::none(), py::arg("certify") = false, py::arg("evaluations") = 200, py::arg("seed") = 1,
        py::arg("threads") = 0, py::arg("progress") = py::none(),
        "Tunes the gains as `ofbtune tune` does. scenarios: one or a list of Scenario / dict / path; delay: a "
        "delay spec replacing theirs ('sinusoid:AMP_MS,FREQ_RAD_S,OFFSET_MS' or 'constant:MS'); mismatch: the "
        "Table II set (magnitude -F, +F, offset +F); certify: only gains Theorem 1 certifies; evaluations: "
        "budget; seed: NLopt's seed; threads: 0 = all cores; progress: called with a dict per evaluation. Any "
        "other TuningOptions field by keyword (alpha=(lo, hi), k=(lo, hi), aggregation='worst', delay_set='box', "
        "algorithm=..., max_time_s=..., ...). Runs without the GIL; Ctrl-C returns the best so far with "
        "interrupted=True.");
}

}  // namespace ofbtune::python
