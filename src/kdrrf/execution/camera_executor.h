// An executor that perceives with a camera (--perception camera): a SimulatedExecutor's physics
// and arm, with observe() replaced by the AprilTag pipeline of perception/camera_perception.h
// looking at that executor's true state. Composition, not a subclass: everything but observe()
// is the wrapped executor's, so physics and execution are the same as with Gaussian noise (whose
// position_noise and yaw_noise are then unused: the camera's error replaces them). Two options
// (execution/simulated_run.h, Perception): with `predict_missed` an object the camera misses takes
// the planner's prediction of where the segment just executed left it; with `confirm_goal` the
// executor asks the loop to look again at a goal seen while some tag was missed.
#pragma once

#include <memory>

#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/perception/camera_perception.h"

namespace kdrrf {

class CameraExecutor : public Executor {
 public:
  // `nominal`: the planner's scene (its camera, tag sizes and object heights).
  CameraExecutor(std::unique_ptr<SimulatedExecutor> inner, const Scene& nominal, bool predict_missed = false,
                 bool confirm_goal = false);

  State observe() override;
  void beginSegment(const MotionSegment& segment) override;
  ExecutionReport follow(const JointPath& path) override { return inner_->follow(path); }
  ExecutionReport execute(const std::vector<Twist2>& controls, double duration) override;
  bool confirmGoal() const override;
  void settle() override { inner_->settle(); }
  double transitTolerance() const override { return inner_->transitTolerance(); }
  const std::vector<TrajectoryFrame>& trajectory() const override { return inner_->trajectory(); }
  void setLabels(int cycle, int action) override;
  std::optional<State> groundTruth() const override { return inner_->groundTruth(); }
  const std::vector<PerceptionFrame>& perceptionFrames() const { return frames_; }

  const SimulatedExecutor& inner() const { return *inner_; }
  CameraPerception& perception() { return perception_; }

 private:
  std::unique_ptr<SimulatedExecutor> inner_;
  CameraPerception perception_;
  std::vector<PerceptionFrame> frames_;
  int cycle_ = -1;  // the cycle whose execution the next observation follows
  bool predict_missed_, confirm_goal_;
  std::vector<State> predicted_;     // the segment under way: the planner's state after each control
  std::optional<State> expected_;    // after the last executed control of it (predict_missed)
};

}  // namespace kdrrf
