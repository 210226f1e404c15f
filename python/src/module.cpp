// The kdrrf Python module (docs/python.md): scenes, the planners' parameters, the closed loop with
// a simulated or Python executor, and the model (world, task, Gamma) for research code. Bindings
// only; the work is the C++ library's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "executor_bridge.h"
#include "kdrrf/execution/time_parametrization.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/tasks/start_configuration.h"
#include "kdrrf/version.h"
#include "model.h"
#include "plan.h"
#include "simulated.h"
#include "state_convert.h"
#include "to_python.h"

namespace py = pybind11;
using namespace kdrrf;
using namespace kdrrf::python;

namespace {

py::dict objectDict(const ObjectSpec& o) {
  py::dict d;
  d["id"] = o.id, d["pose"] = py::make_tuple(o.pose.x, o.pose.y, o.pose.yaw);
  d["size"] = py::make_tuple(o.size_x, o.size_y, o.size_z);
  d["mass"] = o.mass, d["friction"] = o.friction, d["class"] = o.class_id, d["target"] = o.target;
  return d;
}

// A scene file that cannot be opened or read: OSError(errno, reason, file name), which Python makes
// the errno's own kind (FileNotFoundError, PermissionError, IsADirectoryError, ...).
void setSceneFileError(const SceneError& e) {
  const py::object filename = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeFSDefaultAndSize(e.source().data(), static_cast<py::ssize_t>(e.source().size())));
  if (!filename) throw py::error_already_set();
  const py::object error = py::reinterpret_borrow<py::object>(PyExc_OSError)(e.errorNumber(), e.reason(), filename);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(error.ptr())), error.ptr());
}

py::dict obstacleDict(const ObstacleSpec& o) {
  py::dict d;
  d["id"] = o.id, d["pose"] = py::make_tuple(o.pose.x, o.pose.y, o.pose.yaw);
  d["size"] = py::make_tuple(o.size_x, o.size_y, o.size_z);
  return d;
}

void bindScene(py::module_& m) {
  py::class_<Scene>(m, "Scene",
                    "A scene: table, robot, objects, obstacles, goal regions and task (docs/scene-format.md).\n"
                    "Read with kdrrf.load_scene or Scene.from_yaml, made with kdrrf.generate_scene.")
      .def_static(
          "from_yaml",
          [](const std::string& text, const std::string& source, bool solve_start) {
            return solve_start ? parsePlanningScene(text, source) : parseScene(text, source);
          },
          py::arg("text"), py::arg("source") = "<string>", py::arg("solve_start") = true,
          "Parses scene YAML; `source` names it in errors (ValueError 'source:line: field: reason').\n"
          "With solve_start, a scene without robot.initial_joints gets them by IK at robot.start_tool.")
      .def("to_yaml", &sceneToYaml, "The scene in the file format, every field written out; from_yaml reads it back equal.")
      .def("save", [](const Scene& s, const std::string& path) { saveScene(s, path); }, py::arg("path"),
           "Writes the scene file atomically (a valid scene only).")
      .def_readwrite("name", &Scene::name)
      .def_property_readonly("task_type", [](const Scene& s) { return s.task.type; })
      .def_property_readonly("task_params", [](const Scene& s) { return s.task.params; })
      .def_property_readonly("num_objects", [](const Scene& s) { return s.objects.size(); })
      .def_property_readonly("objects", [](const Scene& s) {
        py::list l;
        for (const auto& o : s.objects) l.append(objectDict(o));
        return l;
      }, "The movable objects as dicts: id, pose (x, y, yaw), size, mass, friction, class, target.")
      .def_property_readonly("obstacles", [](const Scene& s) {
        py::list l;
        for (const auto& o : s.obstacles) l.append(obstacleDict(o));
        return l;
      }, "The static obstacles as dicts: id, pose, size.")
      .def_property_readonly("goal_regions", [](const Scene& s) {
        py::list l;
        for (const auto& g : s.goal_regions)
          l.append(py::dict(py::arg("class") = g.class_id, py::arg("center") = py::make_tuple(g.center_x, g.center_y),
                            py::arg("size") = py::make_tuple(g.size_x, g.size_y)));
        return l;
      })
      .def_property_readonly("table", [](const Scene& s) {
        return py::dict(py::arg("center") = py::make_tuple(s.table.center_x, s.table.center_y),
                        py::arg("size") = py::make_tuple(s.table.size_x, s.table.size_y));
      })
      .def_property_readonly("base", [](const Scene& s) {
        return py::make_tuple(s.robot.base.x, s.robot.base.y, s.robot.base.yaw);
      })
      .def_property(
          "initial_joints",
          [](const Scene& s) -> py::object {
            if (!s.robot.initial_joints) return py::none();
            return jointsArray(*s.robot.initial_joints);
          },
          [](Scene& s, const py::object& q) {
            if (q.is_none()) s.robot.initial_joints.reset();
            else s.robot.initial_joints = jointsFrom(q, "initial_joints");
          },
          "The arm's start joints (7,), or None (solved at start_tool when planning).")
      .def_property(
          "start_tool",
          [](const Scene& s) -> py::object {
            if (!s.robot.start_tool) return py::none();
            return py::make_tuple(s.robot.start_tool->x, s.robot.start_tool->y, s.robot.start_tool->yaw);
          },
          [](Scene& s, const py::object& t) {
            if (t.is_none()) return s.robot.start_tool.reset();
            const auto v = t.cast<std::array<double, 3>>();
            s.robot.start_tool = Pose2{v[0], v[1], v[2]};
          },
          "The start tool pose (x, y, yaw) in the base's frame, or None (the default, 0.35 m in front).")
      .def("__eq__", [](const Scene& a, const Scene& b) { return a == b; })
      .def("__copy__", [](const Scene& s) { return s; })
      .def("__repr__", [](const Scene& s) {
        return "<kdrrf.Scene '" + s.name + "': " + s.task.type + ", " + std::to_string(s.objects.size()) + " objects>";
      });

  m.def(
      "load_scene",
      [](const std::string& path, bool solve_start) { return solve_start ? loadPlanningScene(path) : loadScene(path); },
      py::arg("path"), py::arg("solve_start") = true,
      "Reads a scene file. A file that cannot be read raises OSError (FileNotFoundError,\n"
      "PermissionError, ...), bad content ValueError 'file:line: field: reason'. With solve_start, a\n"
      "scene without robot.initial_joints gets them by IK at robot.start_tool (an unreachable or\n"
      "colliding start is an error on that line).");
  m.def(
      "generate_scene",
      [](const std::string& task, std::uint64_t seed, const std::string& setup, int objects, int classes,
         int obstacles, const std::string& friction_cone, double robot_friction) {
        GeneratorOptions o;
        o.setup = setup, o.num_objects = objects, o.num_classes = classes, o.num_obstacles = obstacles;
        const auto cone = parseFrictionCone(friction_cone);
        if (!cone)
          throw py::value_error("friction_cone: '" + friction_cone + "' is not a friction cone (expected pyramidal or elliptic)");
        if (!(robot_friction >= 0))
          throw py::value_error("robot_friction: must not be negative, got " + std::to_string(robot_friction));
        o.friction_cone = *cone, o.robot_friction = robot_friction;
        py::gil_scoped_release nogil;
        return generateScene(task, seed, o);
      },
      py::arg("task"), py::arg("seed"), py::arg("setup") = "sim", py::arg("objects") = 0, py::arg("classes") = 0,
      py::arg("obstacles") = -1, py::arg("friction_cone") = "pyramidal", py::arg("robot_friction") = PhysicsSpec{}.robot_friction,
      "A seeded scene of the paper's set-ups ('sim' or 'real'), as `kdrrf scene generate` makes it.\n"
      "task: grasping | relocating | sorting | sorting-goals; objects/classes > 0 and obstacles >= 0\n"
      "override the set-up's counts; friction_cone and robot_friction set the scene's physics\n"
      "(docs/scene-format.md), the layout is the seed's whatever they are.");
}

// One part of Segment.trajectory(): samples as NumPy arrays, the peaks as fractions of the limits.
py::dict trajectoryDict(const SmoothSegment& s) {
  const JointTrajectory& t = s.trajectory;
  const size_t n = t.q.size();
  const auto matrix = [&](const std::vector<JointVector>& x) {
    py::array_t<double> a({n, size_t{panda::kDof}});
    for (size_t k = 0; k < n; ++k)
      for (int j = 0; j < panda::kDof; ++j) a.mutable_at(k, j) = x[k][j];
    return a;
  };
  py::array_t<double> time(static_cast<py::ssize_t>(n));
  for (size_t k = 0; k < n; ++k) time.mutable_at(k) = static_cast<double>(k) / t.rate;
  py::dict peaks;
  for (const LimitPeak& p : s.peaks) peaks[py::str(toString(p.kind))] = p.fraction();
  py::dict d;
  d["kind"] = toString(s.kind);
  d["t"] = time;
  d["q"] = matrix(t.q), d["dq"] = matrix(t.derivative(1)), d["ddq"] = matrix(t.derivative(2));
  d["duration"] = t.duration();
  d["peaks"] = peaks;
  return d;
}

py::list segmentTrajectory(const Segment& s, double rate, double margin) {
  if (!s.arm_world) throw py::value_error("this segment carries no arm model");
  SmoothingOptions o;
  o.rate = rate, o.margin = margin;
  const TrajectoryGenerator generator(ArmModel::of(*s.arm_world), s.arm_world->scene().robot.push_height, s.gamma, o);
  py::list out;
  if (s.motion.transit.size() >= 2) out.append(trajectoryDict(generator.transit(s.motion.transit)));
  if (!s.motion.controls.empty())
    out.append(trajectoryDict(generator.pushes(s.motion.root.robot(), s.motion.controls, s.motion.control_duration)));
  return out;
}

void bindExecutors(py::module_& m) {
  py::class_<Segment>(m, "Segment",
                      "One planning cycle's motion: the transit, then the rearranging controls, with the\n"
                      "states the planner predicts after each control.")
      .def_readonly("cycle", &Segment::cycle)
      .def_property_readonly("transit", [](const Segment& s) {
        py::array_t<double> a({s.motion.transit.size(), size_t{panda::kDof}});
        for (size_t k = 0; k < s.motion.transit.size(); ++k)
          for (size_t j = 0; j < panda::kDof; ++j) a.mutable_at(k, j) = s.motion.transit[k][j];
        return a;
      },
                             "Joint path (K x 7) from the current arm configuration to the tree's root;\n"
                             "empty when there is no transit. Move through it in free space.")
      .def_property_readonly("controls", [](const Segment& s) {
        py::array_t<double> a({s.motion.controls.size(), size_t{3}});
        for (size_t k = 0; k < s.motion.controls.size(); ++k) {
          const Twist2& v = s.motion.controls[k];
          a.mutable_at(k, 0) = v.vx, a.mutable_at(k, 1) = v.vy, a.mutable_at(k, 2) = v.omega;
        }
        return a;
      }, "Planar twists (M x 3: vx, vy in m/s, omega in rad/s) of the tool, world frame.")
      .def_property_readonly("duration", [](const Segment& s) { return s.motion.control_duration; },
                             "Seconds each control is applied for.")
      .def_property_readonly("durations", [](const Segment& s) {
        py::array_t<double> a(static_cast<py::ssize_t>(s.motion.controls.size()));
        for (py::ssize_t k = 0; k < a.size(); ++k) a.mutable_at(k) = s.motion.control_duration;
        return a;
      }, "The duration of each control (M,).")
      .def_property_readonly("predicted", [](const Segment& s) { return s.motion.predicted; },
                             "The planner's predicted kdrrf.State after each control (M of them).")
      .def_property_readonly("root", [](const Segment& s) { return s.motion.root; },
                             "The tree's root state: objects as observed, the arm where the transit ends.")
      .def_property_readonly("predicted_heuristic", [](const Segment& s) { return s.motion.predicted_heuristic; })
      .def_property_readonly("tree", [](const Segment& s) { return s.motion.tree; })
      .def("trajectory", &segmentTrajectory, py::arg("rate") = 1000.0, py::arg("margin") = 0.1,
           "The segment as jerk-limited joint trajectories for a robot controller (docs/robot.md): a list\n"
           "of one dict per part, the transit (if any) then the pushes (if any), each with 'kind'\n"
           "('transit' or 'pushes'), 't' (K,), 'q', 'dq', 'ddq' (K x 7: positions and their backward\n"
           "differences at `rate` Hz), 'duration' (s) and 'peaks' ({quantity: fraction of its limit}).\n"
           "Every part starts and ends at rest, within the Franka's published limits times (1 - margin).\n"
           "Raises ValueError (naming the joint, the time and the value) for one that cannot be.");

  py::class_<SegmentExecutor, PySegmentExecutor>(
      m, "Executor",
      "Base class of a robot driver. Subclass it and implement:\n\n"
      "  observe(self) -> (robot_joints, object_poses): 7 joint angles and an N x 3 array of\n"
      "      (x, y, yaw), objects in the scene's order, at rest.\n"
      "  execute(self, segment: kdrrf.Segment) -> None or dict: move along segment.transit (if\n"
      "      any), then apply each of segment.controls for segment.duration s, then wait until the\n"
      "      objects are at rest. Return None when everything ran, or a dict with any of ok (False:\n"
      "      the run fails), reason, executed_controls (fewer: the loop replans), duration_s.\n\n"
      "Pass an instance to kdrrf.plan(executor=...). An exception ends the run with outcome\n"
      "'execution-failed' and its message; KeyboardInterrupt cancels it.")
      .def(py::init<>())
      .def("observe", &SegmentExecutor::observe)
      .def("execute", &SegmentExecutor::execute, py::arg("segment"));

  py::class_<PySimulatedExecutor, SegmentExecutor>(
      m, "SimulatedExecutor", py::is_final(),
      "The library's simulated executor: a second MuJoCo world that may differ from the planner's\n"
      "model, with the same observe()/execute(segment) as kdrrf.Executor (execute returns a report\n"
      "dict). seed: as plan(seed=...) uses it, so plan(scene, seed=s, executor=SimulatedExecutor(scene,\n"
      "seed=s)) is plan(scene, seed=s). planner/params: the planner whose Gamma bounds it executes\n"
      "with (give the same as to plan). The rest are the perturbations of `kdrrf plan`.")
      .def(py::init([](const Scene& scene, std::uint64_t seed, const std::string& planner, const py::dict& params,
                       double friction_spread, double mass_spread, double size_spread, double position_noise,
                       double yaw_noise, double disturbance_period, double disturbance_speed) {
             const Scene s = withStartJoints(scene);
             ExecutorPerturbation p{friction_spread, mass_spread, size_spread, position_noise,
                                    yaw_noise,       disturbance_period, disturbance_speed};
             const TransitionParams gamma = transitionParams(plannerParamsFrom(planner, s.task.type, params));
             return std::make_unique<PySimulatedExecutor>(s, gamma, p, deriveSeed(seed, 1));
           }),
           py::arg("scene"), py::kw_only(), py::arg("seed") = 1, py::arg("planner") = "kdrrf",
           py::arg("params") = py::dict(), py::arg("friction_spread") = 0.0, py::arg("mass_spread") = 0.0,
           py::arg("size_spread") = 0.0, py::arg("position_noise") = 0.0, py::arg("yaw_noise") = 0.0,
           py::arg("disturbance_period") = 0.0, py::arg("disturbance_speed") = 0.4)
      .def("true_state", [](PySimulatedExecutor& e) { return e.executor().trueState(); },
           "The executor world's true state (no observation noise).")
      .def_property_readonly("time", [](PySimulatedExecutor& e) { return e.executor().time(); },
                             "Seconds of simulated execution so far.");
}

}  // namespace

PYBIND11_MODULE(kdrrf, m) {
  m.doc() =
      "kdrrf: rearrangement planning (kdRRF, dhRRT) for a Franka Panda pushing objects, with MuJoCo\n"
      "physics. See docs/python.md.";
  m.attr("__version__") = py::str(kVersion);
  installMujocoHandlers();

  // Scene errors carry "file:line: field: reason": bad content is bad input, so ValueError; a file
  // that cannot be opened or read is OSError of its errno's kind.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SceneError& e) {
      if (e.errorNumber() != 0) setSceneFileError(e);
      else PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const StartPoseError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const TrajectoryError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  bindScene(m);
  bindModel(m);
  bindExecutors(m);

  m.def("planners", &plannerNames, "The planner names plan() accepts.");
  m.def(
      "params",
      [](const std::string& planner, const std::string& task) {
        return toPython(plannerParams(planner, task).declarations());
      },
      py::arg("planner") = "kdrrf", py::arg("task") = "relocating",
      "The planner's parameters on that task: {name: {type, value (the default), min, max or\n"
      "choices, help}}. docs/planners.md says where each default comes from.");
  m.def("plan", &kdrrf::python::plan, py::arg("scene"), py::arg("planner") = "kdrrf", py::arg("seed") = 1,
        py::arg("budget") = 60.0, py::arg("params") = py::dict(), py::arg("executor") = py::none(),
        py::arg("progress") = py::none(), py::arg("threads") = 1,
        "Plans and executes the scene's task in closed loop (Alg. 1) and returns the run file's\n"
        "content (docs/run-format.md) as a dict; large arrays are NumPy, the trajectory is columns\n"
        "(t, phase, cycle, action, robot F x 7, tcp F x 4, objects F x N x 3).\n\n"
        "planner: one of planners(); seed: every random choice; budget: planning seconds;\n"
        "params: {name: value} overrides (see params()); executor: None (simulated, as `kdrrf plan`),\n"
        "a kdrrf.SimulatedExecutor or a kdrrf.Executor; progress: called after each cycle with that\n"
        "cycle's record (the run file's cycles[k] plus elapsed_planning_s); threads: planner threads.\n"
        "The GIL is released while planning. Ctrl-C (KeyboardInterrupt) stops the run; it returns\n"
        "with outcome 'cancelled'. An exception in `progress` stops the run and is raised.");
}
