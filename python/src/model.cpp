#include "model.h"

#include <memory>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/tasks/start_configuration.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/world/transition.h"
#include "plan.h"
#include "state_convert.h"

namespace kdrrf::python {
namespace py = pybind11;
namespace {

// A world with its own scratch data and Gamma. Python calls hold the GIL, so one mjData serves.
class PyWorld {
 public:
  PyWorld(const Scene& scene, const std::string& planner, const py::dict& params)
      : world_(std::make_unique<World>(withStartJoints(scene))),
        data_(world_->makeData()),
        gamma_(*world_, transitionParams(plannerParamsFrom(planner, scene.task.type, params))),
        task_(makeTask(world_->scene())) {}

  const World& world() const { return *world_; }
  const Task& task() const { return *task_; }
  mjData* data() { return data_.get(); }
  int numObjects() const { return world_->numObjects(); }

  void requireObjects(const State& q) const {
    if (q.numObjects() != numObjects())
      throw py::value_error("state: has " + std::to_string(q.numObjects()) + " objects, the scene " +
                            std::to_string(numObjects()));
  }
  Pose2 toolPose(const State& q) {
    requireObjects(q);
    setArm(*world_, data_.get(), q.robot());
    const TcpPose p = tcpPose(*world_, data_.get());
    return {p.position.x(), p.position.y(), p.yaw()};
  }
  py::dict rollout(const State& q, const Twist2& v, double duration) {
    requireObjects(q);
    const TransitionResult r = gamma_(data_.get(), q, v, duration);
    py::dict d;
    d["state"] = r.state;
    d["ok"] = r.ok();
    d["status"] = toString(r.status);
    d["validity"] = toString(r.validity);
    d["reason"] = r.reason;
    d["tcp"] = py::make_tuple(r.tcp.x, r.tcp.y, r.tcp.yaw);
    d["steps"] = r.steps;
    d["touched_objects"] = r.touched_objects;
    return d;
  }

 private:
  std::unique_ptr<World> world_;
  MjDataPtr data_;
  TransitionFunction gamma_;
  std::unique_ptr<Task> task_;
};

// The task of a world, bound to it (the tool pose comes from the world's kinematics).
struct PyTask {
  std::shared_ptr<PyWorld> world;
};

py::tuple poseTuple(const Pose2& p) { return py::make_tuple(p.x, p.y, p.yaw); }

}  // namespace

void bindModel(py::module_& m) {
  py::class_<State>(m, "State", "A system state q = (q_R, q_1..q_N): arm joints, object poses and velocities.")
      .def(py::init([](const py::object& robot, const py::object& objects, const py::object& velocities) {
             const int n = static_cast<int>(py::len(objects));
             State q = stateFrom(robot, objects, n, "State:");
             if (!velocities.is_none()) {
               const State v = stateFrom(robot, velocities, n, "State: velocities:");
               for (int i = 0; i < n; ++i) {
                 const Pose2 p = v.object(i);
                 q.setObjectVelocity(i, {p.x, p.y, p.yaw});
               }
             }
             return q;
           }),
           py::arg("robot"), py::arg("objects"), py::arg("velocities") = py::none(),
           "robot: 7 joint angles (rad); objects: N x 3 poses (x, y, yaw); velocities: N x 3 (vx, vy, omega), "
           "default at rest.")
      .def_property_readonly("robot", [](const State& q) { return jointsArray(q.robot()); }, "Joint angles, shape (7,).")
      .def_property_readonly("objects", &posesArray, "Object poses (x, y, yaw), shape (N, 3).")
      .def_property_readonly("velocities", &velocitiesArray, "Object planar velocities, shape (N, 3).")
      .def_property_readonly("num_objects", &State::numObjects)
      .def("__eq__", [](const State& a, const State& b) { return a == b; })
      .def("__repr__", [](const State& q) { return "<kdrrf.State with " + std::to_string(q.numObjects()) + " objects>"; });

  py::class_<PyWorld, std::shared_ptr<PyWorld>>(
      m, "World",
      "The scene's MuJoCo world as the planner models it, with the transition function Gamma.\n\n"
      "World(scene, planner='kdrrf', params={}): Gamma's bounds are those of that planner's preset\n"
      "for the scene's task, with `params` applied. A scene without robot.initial_joints gets them\n"
      "by IK at robot.start_tool.")
      .def(py::init<const Scene&, const std::string&, const py::dict&>(), py::arg("scene"),
           py::arg("planner") = "kdrrf", py::arg("params") = py::dict())
      .def("initial_state", [](const PyWorld& w) { return w.world().initialState(); },
           "The scene's start: objects at rest at their poses, the arm at its start joints.")
      .def("tool_pose", [](PyWorld& w, const State& q) { return poseTuple(w.toolPose(q)); }, py::arg("state"),
           "(x, y, yaw) of the tool centre point at the state's arm joints.")
      .def("validity", [](PyWorld& w, const State& q) {
             w.requireObjects(q);
             return std::string(toString(w.world().validity(q, w.data())));
           }, py::arg("state"), "'Valid', or why the state is outside Q_valid.")
      .def("rollout",
           [](PyWorld& w, const State& q, const py::object& twist, double duration) {
             const auto t = twist.cast<std::array<double, 3>>();
             return w.rollout(q, {t[0], t[1], t[2]}, duration);
           },
           py::arg("state"), py::arg("twist"), py::arg("duration"),
           "Gamma(state, twist, duration): applies the planar twist (vx, vy, omega) of the tool for\n"
           "`duration` s (a multiple of the physics timestep) in MuJoCo. Returns a dict: state (where\n"
           "it stopped), ok, status, validity, reason, tcp (x, y, yaw), steps, touched_objects.")
      .def_property_readonly("task", [](const std::shared_ptr<PyWorld>& w) { return PyTask{w}; },
                             "The scene's task (goal, heuristic, gradient).")
      .def_property_readonly("num_objects", &PyWorld::numObjects);

  py::class_<PyTask>(m, "Task", "The scene's task: goal g(q), heuristic h(q) and its gradient (paper Sec. III-A).")
      .def_property_readonly("name", [](const PyTask& t) { return t.world->task().name(); })
      .def("goal", [](PyTask& t, const State& q) { return t.world->task().goal(q, t.world->toolPose(q)); },
           py::arg("state"), "Whether the state satisfies the goal.")
      .def("heuristic", [](PyTask& t, const State& q) { return t.world->task().heuristic(q, t.world->toolPose(q)); },
           py::arg("state"), "h(q) >= 0, lower is closer to the goal.")
      .def("gradient",
           [](PyTask& t, const State& q) {
             const auto g = t.world->task().objectGradients(q, t.world->toolPose(q));
             py::array_t<double> a({g.size(), size_t{3}});
             for (size_t i = 0; i < g.size(); ++i)
               for (int k = 0; k < 3; ++k) a.mutable_at(i, k) = g[i][k];
             return a;
           },
           py::arg("state"), "dh/d(x, y, yaw) of each object, shape (N, 3).");
}

}  // namespace kdrrf::python
