// Run results for Python: the run file's JSON (execution/run_json.h) as dicts and lists, with the
// large arrays as NumPy arrays (docs/python.md, "Results").
#pragma once

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace kdrrf::python {

// JSON as Python: objects -> dict, strings, numbers, booleans, null -> None; a list of equal-length
// lists of numbers (any depth) -> a float64 ndarray; any other list -> list.
pybind11::object toPython(const nlohmann::json& j);

// The run file's content. As toPython, with "trajectory" turned from a list of frames into columns
// (t, cycle, action: 1-D arrays; phase: list of str; robot: F x 7, tcp: F x 4, objects: F x N x 3).
pybind11::dict runToPython(const nlohmann::json& run);

}  // namespace kdrrf::python
