#include "ofbtune/io/scenario_file.h"

#include <cassert>
#include <cmath>
#include <filesystem>
#include <set>
#include <toml++/toml.h>

#include "ofbtune/io/files.h"
#include "ofbtune/error.h"
#include "ofbtune/model/plant.h"

namespace ofbtune {
namespace {

// Reads the keys of one TOML table, checking types, and reports any key it was not asked for.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string source, std::string name)
      : table_(table), source_(std::move(source)), name_(std::move(name)) {}

  bool present() const { return table_ != nullptr; }
  bool has(const std::string& key) const { return table_ && table_->contains(key); }

  std::optional<double> Number(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) return *v;
    throw Error(key, *node, "must be a number");
  }
  std::optional<std::int64_t> Integer(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_integer()) return node->value<std::int64_t>();
    throw Error(key, *node, "must be an integer");
  }
  std::optional<std::string> String(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_string()) return node->value<std::string>();
    throw Error(key, *node, "must be a string");
  }
  std::optional<std::vector<double>> Numbers(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a) throw Error(key, *node, "must be an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, "must hold only numbers");
      out.push_back(*e.value<double>());
    }
    return out;
  }
  /// A number or an array of numbers (Gamma: scalar or diagonal).
  std::optional<std::vector<double>> NumberOrNumbers(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_array()) return Numbers(key);
    return std::vector<double>{*Number(key)};
  }
  std::optional<Eigen::MatrixXd> Matrix(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* rows = node->as_array();
    if (!rows || rows->empty()) throw Error(key, *node, "must be an array of rows (arrays of numbers)");
    std::vector<std::vector<double>> values;
    for (const auto& r : *rows) {
      const toml::array* row = r.as_array();
      if (!row) throw Error(key, r, "must be an array of rows (arrays of numbers)");
      values.emplace_back();
      for (const auto& e : *row) {
        if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, "must hold only numbers");
        values.back().push_back(*e.value<double>());
      }
      if (values.back().size() != values.front().size()) throw Error(key, r, "rows must all have the same length");
    }
    Eigen::MatrixXd m(values.size(), values.front().size());
    for (size_t i = 0; i < values.size(); ++i)
      for (size_t j = 0; j < values[i].size(); ++j) m(i, j) = values[i][j];
    return m;
  }
  /// Throws for the first key of the table that was never asked for.
  void RejectUnknown(const std::vector<std::string>& allowed) const {
    if (!table_) return;
    for (const auto& [key, node] : *table_) {
      if (used_.count(std::string(key.str()))) continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(source_ + ":" + std::to_string(node.source().begin.line) + ": unknown key '" + std::string(key.str()) +
                       "' in [" + name_ + "] (allowed: " + list + ")");
    }
  }
  std::string where(const std::string& key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return source_ + (node ? ":" + std::to_string(node->source().begin.line) : "") + ": " + name_ + "." + key;
  }

 private:
  const toml::node* Find(const std::string& key) {
    used_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  InputError Error(const std::string& key, const toml::node& node, const std::string& rule) const {
    return InputError(source_ + ":" + std::to_string(node.source().begin.line) + ": " + name_ + "." + key + " " + rule);
  }
  const toml::table* table_;
  std::string source_, name_;
  std::set<std::string> used_;
};

const toml::table* SubTable(const toml::table& root, const std::string& key, const std::string& source) {
  const toml::node* node = root.get(key);
  if (!node) return nullptr;
  if (!node->is_table())
    throw InputError(source + ":" + std::to_string(node->source().begin.line) + ": '" + key + "' must be a table");
  return node->as_table();
}

std::vector<double> Scaled(std::vector<double> v, double factor) {
  for (double& x : v) x *= factor;
  return v;
}

DelayProfile ReadDelay(TableReader& r) {
  const DelayProfile::Kind kind = DelayProfile::ParseKind(r.String("kind").value_or("sinusoid"), r.where("kind"));
  switch (kind) {
    case DelayProfile::Kind::kConstant: {
      DelayProfile profile = DelayProfile::Constant(r.Number("offset_ms").value_or(0.0) * 1e-3);
      r.RejectUnknown({"kind", "offset_ms"});
      return profile;
    }
    case DelayProfile::Kind::kSinusoid: {
      DelayProfile profile = DelayProfile::Sinusoid(r.Number("amplitude_ms").value_or(0.0) * 1e-3,
                                                    r.Number("frequency").value_or(0.0),
                                                    r.Number("offset_ms").value_or(0.0) * 1e-3);
      r.RejectUnknown({"kind", "amplitude_ms", "frequency", "offset_ms"});
      return profile;
    }
    case DelayProfile::Kind::kTable: {
      auto times = r.Numbers("times_s");
      auto delays = r.Numbers("delay_ms");
      Require(times && delays, r.where("kind") + " = 'table' needs times_s and delay_ms arrays");
      DelayProfile profile = DelayProfile::Table(*times, Scaled(*delays, 1e-3));
      r.RejectUnknown({"kind", "times_s", "delay_ms"});
      return profile;
    }
  }
  assert(false && "every DelayProfile::Kind is handled");
  return DelayProfile::Constant(0.0);
}

// A file named in a scenario: relative to the scenario file's folder unless absolute.
std::string ResolvedPath(const std::string& path, const std::string& source) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || source.empty()) return path;
  return (std::filesystem::path(source).parent_path() / p).lexically_normal().string();
}

// The [plant] table: the model, the parameters its registry entry declares (plant.h), and the
// common keys. Returns the model's dof.
int ReadPlant(const toml::table* table, const std::string& source, PlantSpec& plant) {
  TableReader r(table, source, "plant");
  plant.model = r.String("model").value_or(plant.model);
  std::shared_ptr<const PlantModel> model;
  try {
    model = FindPlantModel(plant.model);
  } catch (const InputError&) {
    std::string list;
    for (const auto& name : PlantModelNames()) list += (list.empty() ? "" : ", ") + name;
    throw InputError(r.where("model") + " = '" + plant.model + "' is unknown (allowed: " + list + ")");
  }
  std::vector<std::string> allowed{"model"};
  if (model->bind) {
    // A generic model (e.g. "urdf"): its text keys, file names relative to the scenario file.
    std::string where = r.where("model");
    for (const PlantTextParameter& p : model->text_parameters) {
      allowed.push_back(p.name);
      std::optional<std::string> text = r.String(p.name);
      if (!text) continue;
      if (p.path) *text = ResolvedPath(*text, source);
      plant.text_parameters[p.name] = *text;
      if (where == r.where("model")) where = r.where(p.name);
    }
    plant.custom = nullptr;
    BindPlantSpec(plant, where + ": ");
    model = plant.custom;
  }
  for (const PlantParameter& p : model->parameters) {
    allowed.push_back(p.name);
    std::optional<std::vector<double>> v;
    if (p.scalar) {
      if (auto x = r.Number(p.name)) v = std::vector<double>{*x};
    } else {
      v = r.Numbers(p.name);
    }
    if (v) plant.parameters[p.name] = *v;
  }
  const std::vector<double> zeros(static_cast<size_t>(model->dof), 0.0);
  plant.initial_position = r.Numbers("initial_position").value_or(zeros);
  plant.initial_velocity = r.Numbers("initial_velocity").value_or(zeros);
  plant.torque_limit = r.Numbers("torque_limit_Nm").value_or(plant.torque_limit);
  for (const char* key : {"initial_position", "initial_velocity", "torque_limit_Nm"}) allowed.push_back(key);
  r.RejectUnknown(allowed);
  return model->dof;
}

}  // namespace

Scenario ParseScenario(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& [key, node] : root) {
    static const std::set<std::string> sections{"scenario", "plant", "trajectory", "delay", "observer",
                                                "gains", "sensor", "integrator"};
    if (!sections.count(std::string(key.str())))
      throw InputError(source + ":" + std::to_string(node.source().begin.line) + ": unknown section [" +
                       std::string(key.str()) + "] (allowed: scenario, plant, trajectory, delay, observer, gains, sensor, integrator)");
  }
  Scenario s;
  s.source = source;
  {
    TableReader r(SubTable(root, "scenario", source), source, "scenario");
    s.name = r.String("name").value_or(source);
    s.duration_s = r.Number("duration_s").value_or(s.duration_s);
    s.sample_rate_hz = r.Number("sample_rate_hz").value_or(s.sample_rate_hz);
    s.divergence_bound = r.Number("divergence_bound").value_or(s.divergence_bound);
    r.RejectUnknown({"name", "duration_s", "sample_rate_hz", "divergence_bound"});
  }
  const int n = ReadPlant(SubTable(root, "plant", source), source, s.plant);
  {
    TableReader r(SubTable(root, "trajectory", source), source, "trajectory");
    if (auto v = r.String("kind")) s.trajectory.kind = ParseTrajectoryKind(*v, r.where("kind"));
    s.trajectory.amplitude_rad = DefaultTrajectoryAmplitudeRad(n);
    if (auto a = r.Numbers("amplitude_deg")) s.trajectory.amplitude_rad = Scaled(*a, 1.0 / kDegreesPerRadian);
    s.trajectory.frequency = r.Number("frequency").value_or(s.trajectory.frequency);
    s.trajectory.ramp = r.Number("ramp").value_or(s.trajectory.ramp);
    r.RejectUnknown({"kind", "amplitude_deg", "frequency", "ramp"});
  }
  {
    const toml::table* delay = SubTable(root, "delay", source);
    s.has_delay_section = delay && delay->contains("controller");
    s.delay_controller = DelayProfile::Constant(0.0);  // no [delay.controller]: the delay-free loop
    if (delay) {
      for (const auto& [key, node] : *delay)
        if (key.str() != "controller" && key.str() != "plant")
          throw InputError(source + ":" + std::to_string(node.source().begin.line) + ": unknown section [delay." +
                           std::string(key.str()) + "] (allowed: delay.controller, delay.plant)");
      if (delay->contains("controller")) {
        TableReader r(SubTable(*delay, "controller", source), source, "delay.controller");
        s.delay_controller = ReadDelay(r);
      }
      s.delay_plant = s.delay_controller;  // default: the plant sees the delay the controller assumes
      if (delay->contains("plant")) {
        TableReader r(SubTable(*delay, "plant", source), source, "delay.plant");
        s.delay_plant = ReadDelay(r);
      }
    } else {
      s.delay_plant = s.delay_controller;
    }
  }
  {
    TableReader r(SubTable(root, "observer", source), source, "observer");
    if (auto v = r.Integer("hidden_neurons")) {
      Require(*v >= 1 && *v <= 64, r.where("hidden_neurons") + " = " + std::to_string(*v) + " must be in 1..64");
      s.observer.hidden_neurons = static_cast<int>(*v);
    }
    if (auto v = r.String("activation")) s.observer.activation = ParseActivation(*v, r.where("activation"));
    if (auto v = r.Integer("seed")) {
      Require(*v >= 0, r.where("seed") + " must be >= 0");
      s.observer.seed = static_cast<std::uint64_t>(*v);
    }
    s.observer.initial_V1 = r.Matrix("initial_V1");
    s.observer.initial_V2 = r.Matrix("initial_V2");
    s.observer.weight_bound = r.Numbers("weight_bound").value_or(s.observer.weight_bound);
    s.observer.initial_position = r.Numbers("initial_position");
    s.observer.initial_velocity = r.Numbers("initial_velocity");
    r.RejectUnknown({"hidden_neurons", "activation", "seed", "initial_V1", "initial_V2", "weight_bound",
                     "initial_position", "initial_velocity"});
  }
  {
    TableReader r(SubTable(root, "gains", source), source, "gains");
    s.gains.alpha = r.Number("alpha").value_or(s.gains.alpha);
    s.gains.k1 = r.Number("k1").value_or(s.gains.k1);
    s.gains.k2 = r.Number("k2").value_or(s.gains.k2);
    s.gains.k3 = r.Number("k3").value_or(s.gains.k3);
    s.gains.omega = r.Number("omega").value_or(s.gains.omega);
    if (auto v = r.Number("psi")) s.gains.psi = *v;
    s.gains.gamma_w = r.NumberOrNumbers("gamma_w").value_or(s.gains.gamma_w);
    s.gains.gamma_v1 = r.NumberOrNumbers("gamma_v1").value_or(s.gains.gamma_v1);
    s.gains.gamma_v2 = r.NumberOrNumbers("gamma_v2").value_or(s.gains.gamma_v2);
    r.RejectUnknown({"alpha", "k1", "k2", "k3", "omega", "psi", "gamma_w", "gamma_v1", "gamma_v2"});
  }
  {
    TableReader r(SubTable(root, "sensor", source), source, "sensor");
    if (auto v = r.Numbers("noise_std_deg")) s.sensor.noise_std_rad = Scaled(*v, 1.0 / kDegreesPerRadian);
    s.sensor.quantization_rad = r.Number("quantization_deg").value_or(0.0) / kDegreesPerRadian;
    s.sensor.rate_hz = r.Number("rate_hz").value_or(s.sensor.rate_hz);
    if (auto v = r.Integer("seed")) {
      Require(*v >= 0, r.where("seed") + " must be >= 0");
      s.sensor.seed = static_cast<std::uint64_t>(*v);
    }
    r.RejectUnknown({"noise_std_deg", "quantization_deg", "rate_hz", "seed"});
  }
  {
    TableReader r(SubTable(root, "integrator", source), source, "integrator");
    if (auto v = r.String("method")) s.integrator.method = ParseIntegratorMethod(*v, r.where("method"));
    if (auto v = r.Number("step_s")) {
      Require(std::isfinite(*v) && *v > 0.0, r.where("step_s") + " = " + FormatNumber(*v) +
                                                 " must be a finite number > 0 (leave it out for the automatic step)");
      s.integrator.step_s = *v;
    }
    s.integrator.rtol = r.Number("rtol").value_or(s.integrator.rtol);
    s.integrator.atol = r.Number("atol").value_or(s.integrator.atol);
    r.RejectUnknown({"method", "step_s", "rtol", "atol"});
  }
  s.Validate();
  return s;
}

Scenario LoadScenarioFile(const std::string& path) { return ParseScenario(ReadFile(path), path); }

}  // namespace ofbtune
