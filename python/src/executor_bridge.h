// The executor hook of the Python module (docs/python.md, "Executors"). A Python robot driver
// subclasses kdrrf.Executor and implements two calls:
//   observe() -> (robot_joints[7], object_poses[N x 3])
//   execute(segment) -> None, or a report dict {ok, reason, executed_controls, duration_s}
// where a Segment carries one planning cycle's whole motion: the transit joint path (may be empty),
// then the rearranging controls (twists applied for `duration` s each) with the planner's predicted
// state after each. The C++ closed loop (execution/closed_loop.h) speaks a finer interface:
// beginSegment(), follow(transit), execute(controls), settle(). ExecutorBridge adapts it: it keeps
// the segment from beginSegment, treats follow() as accepted (the transit is carried out inside the
// Python execute), calls Python's execute(segment) from execute(), and leaves settling to Python.
// A Python exception ends the run as "execution-failed" with its message; KeyboardInterrupt
// cancels it ("cancelled").
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "kdrrf/execution/executor.h"
#include "kdrrf/world/transition.h"
#include "kdrrf/world/world.h"

namespace kdrrf::python {

// One planning cycle's motion as Python sees it (kdrrf.Segment).
struct Segment {
  int cycle = 0;
  MotionSegment motion;
  // For Segment.trajectory(): the arm's model and the planner's projection (Gamma's J^+).
  std::shared_ptr<const World> arm_world;
  TransitionParams gamma;
};

// kdrrf.Executor: the interface Python implements (through the trampoline below).
class SegmentExecutor {
 public:
  virtual ~SegmentExecutor() = default;
  virtual pybind11::object observe() = 0;
  virtual pybind11::object execute(const Segment& segment) = 0;
};

class PySegmentExecutor : public SegmentExecutor {
 public:
  pybind11::object observe() override { PYBIND11_OVERRIDE_PURE(pybind11::object, SegmentExecutor, observe); }
  pybind11::object execute(const Segment& segment) override {
    PYBIND11_OVERRIDE_PURE(pybind11::object, SegmentExecutor, execute, segment);
  }
};

class ExecutorBridge : public Executor {
 public:
  // `scene` has its start joints (the first observation's fallback); `cancel` is the run's flag,
  // set when Python fails or is interrupted so that the loop stops at once. Holds the GIL only
  // inside its calls into Python.
  ExecutorBridge(SegmentExecutor& executor, const Scene& scene, const TransitionParams& gamma,
                 std::atomic<bool>& cancel);
  ~ExecutorBridge() override;

  State observe() override;
  void beginSegment(const MotionSegment& segment) override { segment_ = segment; }
  ExecutionReport follow(const JointPath& path) override;
  ExecutionReport execute(const std::vector<Twist2>& controls, double duration) override;
  const std::vector<TrajectoryFrame>& trajectory() const override { return frames_; }
  void setLabels(int cycle, int action) override { cycle_ = cycle, action_ = action; }

  // "TypeError: message" of the Python exception that ended the run, if one did.
  const std::optional<std::string>& error() const { return error_; }
  bool interrupted() const { return interrupted_; }

 private:
  // Records a Python exception (GIL held): KeyboardInterrupt cancels, anything else fails the run.
  void fail(pybind11::error_already_set& e, const std::string& where);
  void record(const State& q);

  SegmentExecutor& executor_;
  std::atomic<bool>& cancel_;
  std::shared_ptr<World> arm_world_;  // the robot alone: recorded frames' tool pose, trajectories
  TransitionParams gamma_;
  MjDataPtr data_;
  std::optional<MotionSegment> segment_;
  State last_;
  std::vector<TrajectoryFrame> frames_;
  double time_ = 0;
  int cycle_ = 0, action_ = 0;
  std::optional<std::string> error_;
  bool interrupted_ = false;
};

}  // namespace kdrrf::python
