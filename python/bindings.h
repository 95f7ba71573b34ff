#pragma once
// Shared pieces of the Python module `ofbtune` (one registration function per domain, and the
// conversions between Python objects and the library's JSON, TOML and gains).
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <string>

#include "ofbtune/model/gains.h"
#include "ofbtune/model/scenario.h"

namespace ofbtune::python {

namespace py = pybind11;

void RegisterModel(py::module_& m);        // Gains, Scenario, load_scenario, gains files
void RegisterSimulation(py::module_& m);   // simulate, simulate_batch, SimulationResult
void RegisterCertificate(py::module_& m);  // certify, delay_margin, region
void RegisterTuning(py::module_& m);       // tune, TuneResult
void RegisterFalsification(py::module_& m);  // falsify

/// JSON -> Python (dict, list, str, int, float, bool, None).
py::object ToPython(const nlohmann::json& json);
/// Python (dict with str keys, list/tuple, str, int, float, bool, None) -> JSON; `where` names
/// the argument in the InputError for anything else.
nlohmann::json FromPython(const py::handle& object, const std::string& where);

/// A gains argument: a Gains object, a dict with the gains file's keys, or the path of a gains
/// JSON file (str or os.PathLike). `where` names the argument in messages.
Gains GainsArgument(const py::handle& object, const std::string& where);

/// A scenario argument: a Scenario, a dict with the scenario TOML's keys, or the path of a
/// scenario file.
Scenario ScenarioArgument(const py::handle& object, const std::string& where);

/// str or os.PathLike -> path text; throws InputError naming `where` otherwise.
std::string PathArgument(const py::handle& object, const std::string& where);

}  // namespace ofbtune::python
