#include "state_convert.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace kdrrf::python {
namespace py = pybind11;
namespace {

py::array_t<double> rows(const State& q, bool velocities) {
  const size_t n = static_cast<size_t>(q.numObjects());
  py::array_t<double> a({n, size_t{3}});
  for (size_t i = 0; i < n; ++i) {
    const int k = static_cast<int>(i);
    if (velocities) {
      const Twist2 v = q.objectVelocity(k);
      a.mutable_at(i, 0) = v.vx, a.mutable_at(i, 1) = v.vy, a.mutable_at(i, 2) = v.omega;
    } else {
      const Pose2 p = q.object(k);
      a.mutable_at(i, 0) = p.x, a.mutable_at(i, 1) = p.y, a.mutable_at(i, 2) = p.yaw;
    }
  }
  return a;
}

// A float64 array of exactly `shape`, finite; ValueError otherwise.
py::array_t<double> checked(py::handle h, std::vector<py::ssize_t> shape, const std::string& what) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(what + ": expected an array of numbers");
  std::string want, got;
  for (auto s : shape) want += (want.empty() ? "" : " x ") + std::to_string(s);
  for (py::ssize_t d = 0; d < a.ndim(); ++d) got += (got.empty() ? "" : " x ") + std::to_string(a.shape(d));
  bool same = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t d = 0; same && d < shape.size(); ++d) same = a.shape(static_cast<py::ssize_t>(d)) == shape[d];
  if (!same && a.size() == 0 && std::find(shape.begin(), shape.end(), 0) != shape.end()) same = true;  // no objects
  if (!same) throw py::value_error(fmt::format("{}: expected shape ({}), got ({})", what, want, got));
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(a.data()[k])) throw py::value_error(what + ": every value must be finite");
  return a;
}

}  // namespace

State startState(const Scene& scene) {
  State q(static_cast<int>(scene.objects.size()));
  q.setRobot(*scene.robot.initial_joints);
  for (size_t i = 0; i < scene.objects.size(); ++i) q.setObject(static_cast<int>(i), scene.objects[i].pose);
  return q;
}

py::array_t<double> jointsArray(const panda::Joints& q) {
  py::array_t<double> a(panda::kDof);
  for (int j = 0; j < panda::kDof; ++j) a.mutable_at(j) = q[j];
  return a;
}

py::array_t<double> posesArray(const State& q) { return rows(q, false); }
py::array_t<double> velocitiesArray(const State& q) { return rows(q, true); }

py::tuple observation(const State& q) { return py::make_tuple(jointsArray(q.robot()), posesArray(q)); }

panda::Joints jointsFrom(py::handle joints, const std::string& what) {
  const auto a = checked(joints, {panda::kDof}, what);
  panda::Joints q;
  for (int j = 0; j < panda::kDof; ++j) q[j] = a.data()[j];
  return q;
}

State stateFrom(py::handle joints, py::handle poses, int num_objects, const std::string& what) {
  State q(num_objects);
  q.setRobot(jointsFrom(joints, what + " robot joints"));
  const auto a = checked(poses, {num_objects, 3}, what + " object poses");
  for (int i = 0; i < num_objects; ++i) q.setObject(i, {a.at(i, 0), a.at(i, 1), a.at(i, 2)});
  return q;
}

}  // namespace kdrrf::python
