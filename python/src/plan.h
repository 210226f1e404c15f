// kdrrf.plan: the closed loop of Alg. 1 from Python (docs/python.md, "Planning").
#pragma once

#include <cstdint>
#include <string>

#include <pybind11/pybind11.h>

#include "kdrrf/model/scene.h"
#include "kdrrf/planners/params.h"

namespace kdrrf::python {

// The planner's parameters for the scene's task with Python's {name: value} overrides applied
// (booleans as true/false); ValueError (ParamError) for an unknown name or a value out of range.
ParamSet plannerParamsFrom(const std::string& planner, const std::string& task_type, const pybind11::dict& params);

// Runs with the GIL released; returns the run file's content (to_python.h). `executor`: None (a
// simulated executor as `kdrrf plan` builds it), a kdrrf.SimulatedExecutor, or a kdrrf.Executor.
pybind11::dict plan(const Scene& scene, const std::string& planner, std::uint64_t seed, double budget,
                    const pybind11::dict& params, const pybind11::object& executor, const pybind11::object& progress,
                    int threads);

}  // namespace kdrrf::python
