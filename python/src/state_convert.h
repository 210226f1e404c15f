// States between C++ and Python: the arm's joints as a float64 array of 7, the objects' poses as
// an N x 3 array of (x, y, yaw), their velocities likewise; Python array-likes are checked for
// shape and finiteness (ValueError naming the argument otherwise).
#pragma once

#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "kdrrf/model/scene.h"
#include "kdrrf/world/state.h"

namespace kdrrf::python {

pybind11::array_t<double> jointsArray(const panda::Joints& q);
pybind11::array_t<double> posesArray(const State& q);       // N x 3
pybind11::array_t<double> velocitiesArray(const State& q);  // N x 3
// (robot_joints, object_poses): what Executor.observe() returns.
pybind11::tuple observation(const State& q);

// The scene's start: the arm at robot.initial_joints (which it must have), objects at rest.
State startState(const Scene& scene);

panda::Joints jointsFrom(pybind11::handle joints, const std::string& what);
// A state at rest from joints and an N x 3 array of poses (N = num_objects).
State stateFrom(pybind11::handle joints, pybind11::handle poses, int num_objects, const std::string& what);

}  // namespace kdrrf::python
