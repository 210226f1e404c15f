#include "executor_bridge.h"

#include <fmt/format.h>

#include "kdrrf/world/kinematics.h"
#include "state_convert.h"

namespace kdrrf::python {
namespace py = pybind11;

namespace {

Scene robotOnly(Scene s) {
  s.objects.clear(), s.obstacles.clear(), s.goal_regions.clear();
  return s;
}

}  // namespace

ExecutorBridge::ExecutorBridge(SegmentExecutor& executor, const Scene& scene, const TransitionParams& gamma,
                               std::atomic<bool>& cancel)
    : executor_(executor),
      cancel_(cancel),
      arm_world_(std::make_shared<World>(robotOnly(scene))),
      gamma_(gamma),
      data_(arm_world_->makeData()),
      last_(startState(scene)) {}

ExecutorBridge::~ExecutorBridge() = default;

void ExecutorBridge::fail(py::error_already_set& e, const std::string& where) {
  if (e.matches(PyExc_KeyboardInterrupt)) {
    interrupted_ = true;
  } else if (!error_) {
    const std::string type = py::str(e.type().attr("__name__"));
    error_ = fmt::format("{} raised {}: {}", where, type, py::str(e.value()).cast<std::string>());
  }
  cancel_ = true;
}

void ExecutorBridge::record(const State& q) {
  TrajectoryFrame f;
  f.time = time_;
  f.phase = frames_.empty() ? TrajectoryFrame::Phase::Start : TrajectoryFrame::Phase::Rearrange;
  f.cycle = cycle_, f.action = action_;
  f.robot = q.robot();
  setArm(*arm_world_, data_.get(), q.robot());
  const TcpPose p = tcpPose(*arm_world_, data_.get());
  f.tcp[0] = p.position.x(), f.tcp[1] = p.position.y(), f.tcp[2] = p.position.z(), f.tcp[3] = p.yaw();
  for (int i = 0; i < q.numObjects(); ++i) f.objects.push_back(q.object(i));
  frames_.push_back(std::move(f));
}

// After a failure or an interrupt Python is not called again: the loop is stopping.
State ExecutorBridge::observe() {
  if (error_ || interrupted_) return last_;
  py::gil_scoped_acquire gil;
  try {
    const py::object result = executor_.observe();
    if (!py::isinstance<py::tuple>(result) || py::len(result) != 2)
      throw py::value_error("expected a tuple (robot_joints, object_poses), got " +
                            py::repr(result).cast<std::string>());
    const py::tuple t = result.cast<py::tuple>();
    last_ = stateFrom(t[0], t[1], last_.numObjects(), "Executor.observe():");
    record(last_);
  } catch (py::error_already_set& e) {
    fail(e, "Executor.observe()");
  } catch (const std::exception& e) {
    error_ = fmt::format("Executor.observe(): {}", e.what());
    cancel_ = true;
  }
  return last_;
}

// The transit is carried out as part of the segment, in execute().
ExecutionReport ExecutorBridge::follow(const JointPath&) { return {}; }

ExecutionReport ExecutorBridge::execute(const std::vector<Twist2>& controls, double duration) {
  ExecutionReport report;
  if (error_ || interrupted_) return report;
  Segment s{cycle_, segment_.value_or(MotionSegment{}), arm_world_, gamma_};
  s.motion.controls = controls, s.motion.control_duration = duration;
  py::gil_scoped_acquire gil;
  const int n = static_cast<int>(controls.size());
  report.executed_controls = n;
  report.duration_s = n * duration;
  try {
    const py::object result = executor_.execute(s);
    if (!result.is_none()) {
      const py::dict d = result.cast<py::dict>();
      if (d.contains("ok")) report.ok = d["ok"].cast<bool>();
      if (d.contains("reason")) report.reason = d["reason"].cast<std::string>();
      if (d.contains("executed_controls")) report.executed_controls = d["executed_controls"].cast<int>();
      if (d.contains("duration_s")) report.duration_s = d["duration_s"].cast<double>();
      if (report.executed_controls < 0 || report.executed_controls > n)
        throw py::value_error(fmt::format("executed_controls must be in [0, {}], got {}", n, report.executed_controls));
      report.aborted = report.ok && report.executed_controls < n;
      if (report.aborted && report.reason.empty()) report.reason = "the executor stopped the segment early";
    }
  } catch (py::error_already_set& e) {
    fail(e, "Executor.execute()");
  } catch (const std::exception& e) {
    error_ = fmt::format("Executor.execute(): report: {}", e.what());
    cancel_ = true;
  }
  if (error_) report.ok = false, report.reason = *error_;
  if (interrupted_) report.executed_controls = 0;
  time_ += report.duration_s;
  action_ += report.executed_controls;
  return report;
}

}  // namespace kdrrf::python
