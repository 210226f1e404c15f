// The model for research code (docs/python.md, "The model"): kdrrf.State, kdrrf.World (the scene's
// MuJoCo world with Gamma, world.rollout(state, twist, duration)) and kdrrf.Task (goal, heuristic,
// gradient of a state).
#pragma once

#include <pybind11/pybind11.h>

namespace kdrrf::python {

void bindModel(pybind11::module_& m);

}  // namespace kdrrf::python
