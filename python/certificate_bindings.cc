// certify (the Ipopt certificate of condition (21), the fields of `ofbverify check --json`),
// delay_margin (bisection on phi1 with the fast evaluator) and region (the certified (alpha, k)
// map, as 2-D NumPy arrays for contour plots). Solvers run without the GIL.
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
#include "ofbtune/ipopt/certifier.h"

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

py::object Certificate(const py::object& gains_argument, std::optional<double> delay_max_s,
                       std::optional<double> delay_rate_max, const py::object& scenario, bool profile,
                       bool run_window_only, bool omega_fixed) {
  const Gains gains = GainsArgument(gains_argument, "certify(gains)");
  const DelaySet set = CertifyDelaySet(delay_max_s, delay_rate_max, scenario, profile, run_window_only);
  std::optional<Scenario> plant;
  if (!scenario.is_none()) plant = ScenarioArgument(scenario, "certify(scenario)");
  CertificateOptions options;
  options.omega_start = gains.omega;  // as `ofbverify check`: the gains' omega, psi are the start
  options.psi_start = gains.psi;
  if (omega_fixed) options.omega_fixed = gains.omega;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    j = CertificateJson(Certify(gains, set, options), set);
  }
  j["gains_file"] = py::isinstance<py::str>(gains_argument) || py::hasattr(gains_argument, "__fspath__")
                        ? nlohmann::json(PathArgument(gains_argument, "certify(gains)"))
                        : nlohmann::json(nullptr);
  AddCertificateScope(plant ? &*plant : nullptr, &j);
  return ToPython(j);
}

py::dict DelayMargin(const py::object& gains_argument, double delay_rate_max, double phi1_max_s) {
  DelayMarginOptions options;
  options.phi2 = delay_rate_max;
  options.phi1_max_s = phi1_max_s;
  options.Validate();
  const Gains gains = GainsArgument(gains_argument, "delay_margin(gains)");
  DelayMarginResult r;
  {
    py::gil_scoped_release release;
    r = ComputeDelayMargin(gains, options);
  }
  py::dict d;
  d["status"] = StatusName(r.status);
  d["certifiable"] = r.status != DelayMarginResult::Status::kNoneAtZeroDelay;
  d["phi1_star_s"] = r.phi1_star_s;
  d["phi1_rejected_s"] = r.phi1_rejected_s;
  d["delay_rate_max"] = delay_rate_max;
  d["margin_at_zero_delay"] = r.margin_at_zero;
  d["evaluations"] = r.evaluations;
  d["reason"] = r.reason;
  d["method"] = "bisection on phi1 with the fast evaluator (not confirmed by Ipopt here: certify() just below "
                "phi1_star_s confirms it, as `ofbverify margin` does)";
  return d;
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
  const py::ssize_t nk = r.k_n, na = r.alpha_n;
  py::array_t<double> margin({nk, na}), k1({nk, na}), k2({nk, na}), k3({nk, na}), omega({nk, na}), psi({nk, na});
  py::array_t<bool> certified({nk, na});
  py::array_t<int> binding({nk, na});
  for (py::ssize_t i = 0; i < nk; ++i) {
    for (py::ssize_t j = 0; j < na; ++j) {
      const RegionPoint& p = r.points[i * na + j];  // alpha varies fastest (region.h)
      margin.mutable_at(i, j) = p.margin;
      k1.mutable_at(i, j) = p.k1;
      k2.mutable_at(i, j) = p.k2;
      k3.mutable_at(i, j) = p.k3;
      omega.mutable_at(i, j) = p.omega;
      psi.mutable_at(i, j) = p.psi;
      certified.mutable_at(i, j) = p.certified;
      binding.mutable_at(i, j) = p.binding_term;
    }
  }
  py::dict d;
  d["alpha"] = py::array(py::cast(options.alpha.Values()));
  d["k"] = py::array(py::cast(options.k.Values()));
  d["margin"] = margin;
  d["certified"] = certified;
  d["k1"] = k1;
  d["k2"] = k2;
  d["k3"] = k3;
  d["omega"] = omega;
  d["psi"] = psi;
  d["binding_term"] = binding;
  d["certified_count"] = r.certified_count;
  py::dict best;
  best["alpha"] = r.best.alpha;
  best["k"] = r.best.k;
  best["k1"] = r.best.k1;
  best["k2"] = r.best.k2;
  best["k3"] = r.best.k3;
  best["margin"] = r.best.margin;
  best["omega"] = r.best.omega;
  best["psi"] = r.best.psi;
  best["binding_term"] = TermName(r.best.binding_term);
  best["certified"] = r.best.certified;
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
        "Certifies condition (21) of Theorem 1 with Ipopt over the box {0 <= tau <= delay_max_s, |tau_dot| <= "
        "delay_rate_max}, or over a scenario's controller delay (its box, or its curve with profile=True; the "
        "profile's whole range, or [0, duration_s] with run_window_only=True). "
        "gains: a Gains, a dict or a gains file path. Returns the dict of `ofbverify check --json`.");
  m.def("delay_margin", &DelayMargin, py::arg("gains"), py::arg("delay_rate_max") = 0.0, py::kw_only(),
        py::arg("phi1_max_s") = 10.0,
        "The delay margin phi1* (s): the largest max delay for which (21) holds over {0 <= tau <= phi1, "
        "|tau_dot| <= delay_rate_max}, by bisection with the fast evaluator.");
  m.def("region", &Region, py::arg("delay_max_s"), py::arg("delay_rate_max"), py::kw_only(),
        py::arg("alpha") = AxisTuple(RegionOptions{}.alpha), py::arg("k") = AxisTuple(RegionOptions{}.k),
        py::arg("k3_fraction") = RegionOptions{}.k3_fraction,
        "The certified region over an (alpha, k) grid (lo, hi, n) with the best split of k at each point: "
        "'alpha' (n_alpha,), 'k' (n_k,) and 2-D arrays (n_k, n_alpha) 'margin', 'certified', 'k1', 'k2', 'k3', "
        "'omega', 'psi', 'binding_term', ready for contour(alpha, k, margin).");
}

}  // namespace ofbtune::python
