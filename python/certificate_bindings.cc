// certify (the Ipopt certificate of condition (21), the fields of `ofbverify check --json`),
// delay_margin (bisection on phi1 with the fast evaluator, confirmed by Ipopt: the fields of
// `ofbverify margin --json`) and region (the certified (alpha, k) map, as 2-D NumPy arrays for
// contour plots). Solvers run without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <tuple>

#include "bindings.h"
#include "ofbtune/certificate/delay_margin.h"
#include "ofbtune/certificate/region.h"
#include "ofbtune/certificate/scenario_delay_set.h"
#include "ofbtune/error.h"
#include "ofbtune/ipopt/certificate_json.h"
#include "ofbtune/io/bounds_file.h"
#include "ofbtune/ipopt/certifier.h"
#include "ofbtune/ipopt/confirmed_margin.h"

namespace ofbtune::python {
namespace {

/// The delay set of certify(): a scenario's box or curve, or the box given in SI units.
DelaySet CertifyDelaySet(std::optional<double> delay_max_s, std::optional<double> delay_rate_max,
                         const py::object& scenario, bool profile, bool run_window_only) {
  if (!scenario.is_none()) {
    Require(!delay_max_s && !delay_rate_max, "certify: give either scenario or delay_max_s with delay_rate_max, not both");
    const Scenario s = ScenarioArgument(scenario, "certify(scenario)");
    return ScenarioDelaySet(s, profile, run_window_only, s.source);
  }
  Require(!run_window_only, "certify: run_window_only=True needs scenario (the window is the scenario's duration_s)");
  Require(!profile, "certify: profile=True needs scenario (the delay curve comes from the scenario's controller delay)");
  Require(delay_max_s && delay_rate_max,
          "certify: give the delay set: scenario=..., or both delay_max_s and delay_rate_max");
  return DelaySet::Box(*delay_max_s, *delay_rate_max);
}

bool IsPath(const py::handle& object) { return py::isinstance<py::str>(object) || py::hasattr(object, "__fspath__"); }

/// The gains_file field of the CLI's JSON: the path when the gains came from a file, else null.
nlohmann::json GainsFile(const py::handle& gains, const std::string& where) {
  return IsPath(gains) ? nlohmann::json(PathArgument(gains, where)) : nlohmann::json(nullptr);
}

/// The bounds of the ultimate bound (32): a bounds file path (`ofbverify check --bounds`) or a
/// dict with its keys, read by the same reader (io/bounds_file.h).
std::optional<UltimateBoundInputs> BoundsArgument(const py::object& bounds) {
  if (bounds.is_none()) return std::nullopt;
  if (IsPath(bounds)) return ReadBoundsFile(PathArgument(bounds, "certify(bounds)"));
  Require(py::isinstance<py::dict>(bounds),
          "certify(bounds): give a bounds file path or a dict with its keys (W_bar, epsilon_bar, d_bar, xdd_bar, "
          "hidden_neurons), not " + py::repr(bounds).cast<std::string>());
  return ParseBoundsFile(FromPython(bounds, "certify(bounds)").dump(), "certify(bounds)");
}

py::object Certificate(const py::object& gains_argument, std::optional<double> delay_max_s,
                       std::optional<double> delay_rate_max, const py::object& scenario, bool profile,
                       bool run_window_only, bool omega_fixed, const py::object& bounds_argument) {
  const Gains gains = GainsArgument(gains_argument, "certify(gains)");
  const DelaySet set = CertifyDelaySet(delay_max_s, delay_rate_max, scenario, profile, run_window_only);
  const std::optional<UltimateBoundInputs> bounds = BoundsArgument(bounds_argument);
  std::optional<Scenario> plant;
  if (!scenario.is_none()) plant = ScenarioArgument(scenario, "certify(scenario)");
  CertificateOptions options;
  options.omega_start = gains.omega;  // as `ofbverify check`: the gains' omega, psi are the start
  options.psi_start = gains.psi;
  if (omega_fixed) options.omega_fixed = gains.omega;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = CertificateJson(Certify(gains, set, options, bounds), set);
  }
  j["gains_file"] = GainsFile(gains_argument, "certify(gains)");
  AddCertificateScope(plant ? &*plant : nullptr, &j);
  return ToPython(j);
}

py::object DelayMargin(const py::object& gains_argument, double delay_rate_max, double phi1_max_s) {
  DelayMarginOptions options;
  options.phi2 = delay_rate_max;
  options.phi1_max_s = phi1_max_s;
  options.Validate();
  const Gains gains = GainsArgument(gains_argument, "delay_margin(gains)");
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = DelayMarginJson(ComputeConfirmedDelayMargin(gains, options));
  }
  j["delay_rate_source"] = SourceName(DelaySet::Source::kGiven);
  j["window_s"] = nullptr;
  j["gains_file"] = GainsFile(gains_argument, "delay_margin(gains)");
  return ToPython(j);
}

std::tuple<double, double, int> AxisTuple(const GridAxis& a) { return {a.lo, a.hi, a.n}; }

GridAxis Axis(const std::tuple<double, double, int>& axis, const std::string& name) {
  GridAxis a{std::get<0>(axis), std::get<1>(axis), std::get<2>(axis)};
  a.Validate(name);
  return a;
}

py::dict Region(double delay_max_s, double delay_rate_max, const std::tuple<double, double, int>& alpha,
                const std::tuple<double, double, int>& k, double k3_fraction) {
  RegionOptions options;
  options.alpha = Axis(alpha, "region(alpha=(lo, hi, n))");
  options.k = Axis(k, "region(k=(lo, hi, n))");
  options.phi1_s = delay_max_s;
  options.phi2 = delay_rate_max;
  options.k3_fraction = k3_fraction;
  options.Validate();
  RegionResult r;
  {
    py::gil_scoped_release release;
    r = ComputeRegion(options);
  }
  const std::vector<py::ssize_t> shape{r.k_n, r.alpha_n};  // points: alpha varies fastest (region.h)
  py::dict d;
  d["alpha"] = py::array(py::cast(options.alpha.Values()));
  d["k"] = py::array(py::cast(options.k.Values()));
  for (const auto& [name, member] : {std::pair{"margin", &RegionPoint::margin}, {"k1", &RegionPoint::k1},
                                     {"k2", &RegionPoint::k2}, {"k3", &RegionPoint::k3},
                                     {"omega", &RegionPoint::omega}, {"psi", &RegionPoint::psi}})
    d[name] = ArrayOf<double>(r.points, shape, [member = member](const RegionPoint& p) { return p.*member; });
  d["certified"] = ArrayOf<bool>(r.points, shape, [](const RegionPoint& p) { return p.certified; });
  d["binding_term"] = ArrayOf<int>(r.points, shape, [](const RegionPoint& p) { return p.binding_term; });
  d["certified_count"] = r.certified_count;
  using P = RegionPoint;
  py::dict best = FieldsOf(r.best, std::pair{"alpha", &P::alpha}, std::pair{"k", &P::k}, std::pair{"k1", &P::k1},
                           std::pair{"k2", &P::k2}, std::pair{"k3", &P::k3}, std::pair{"margin", &P::margin},
                           std::pair{"omega", &P::omega}, std::pair{"psi", &P::psi}, std::pair{"certified", &P::certified});
  best["binding_term"] = TermName(r.best.binding_term);
  d["best"] = best;
  d["delay_max_s"] = delay_max_s;
  d["delay_rate_max"] = delay_rate_max;
  d["k3_fraction"] = k3_fraction;
  return d;
}

}  // namespace

void RegisterCertificate(py::module_& m) {
  m.def("certify", &Certificate, py::arg("gains"), py::arg("delay_max_s") = py::none(),
        py::arg("delay_rate_max") = py::none(), py::kw_only(), py::arg("scenario") = py::none(),
        py::arg("profile") = false, py::arg("run_window_only") = false, py::arg("omega_fixed") = false,
        py::arg("bounds") = py::none(),
        "Certifies condition (21) of Theorem 1 with Ipopt over the box {0 <= tau <= delay_max_s, |tau_dot| <= "
        "delay_rate_max}, or over a scenario's controller delay (its box, or its curve with profile=True; the "
        "profile's whole range, or [0, duration_s] with run_window_only=True). "
        "gains: a Gains, a dict or a gains file path; bounds: a bounds file path (`ofbverify check --bounds`) or "
        "a dict with its keys, for lambda and the ultimate bound (32). Returns the dict of `ofbverify check --json`.");
  m.def("delay_margin", &DelayMargin, py::arg("gains"), py::arg("delay_rate_max") = 0.0, py::kw_only(),
        py::arg("phi1_max_s") = 10.0,
        "The delay margin phi1* (ms in the result, as `ofbverify margin --json`): the largest max delay for which "
        "(21) holds over {0 <= tau <= phi1, |tau_dot| <= delay_rate_max}, by bisection with the fast evaluator, "
        "then confirmed by the Ipopt certifier just below phi1* and just above the bracket (status "
        "'solver_failed' if Ipopt disagrees or fails).");
  m.def("region", &Region, py::arg("delay_max_s"), py::arg("delay_rate_max"), py::kw_only(),
        py::arg("alpha") = AxisTuple(RegionOptions{}.alpha), py::arg("k") = AxisTuple(RegionOptions{}.k),
        py::arg("k3_fraction") = RegionOptions{}.k3_fraction,
        "The certified region over an (alpha, k) grid (lo, hi, n) with the best split of k at each point: "
        "'alpha' (n_alpha,), 'k' (n_k,) and 2-D arrays (n_k, n_alpha) 'margin', 'certified', 'k1', 'k2', 'k3', "
        "'omega', 'psi', 'binding_term', ready for contour(alpha, k, margin).");
}

}  // namespace ofbtune::python
