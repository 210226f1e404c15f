#include "kdrrf/execution/camera_executor.h"

#include <algorithm>

namespace kdrrf {

CameraExecutor::CameraExecutor(std::unique_ptr<SimulatedExecutor> inner, const Scene& nominal, bool predict_missed,
                               bool confirm_goal)
    : inner_(std::move(inner)),
      perception_(inner_->world().scene(), nominal),
      predict_missed_(predict_missed),
      confirm_goal_(confirm_goal) {}

void CameraExecutor::setLabels(int cycle, int action) {
  cycle_ = cycle;
  inner_->setLabels(cycle, action);
}

void CameraExecutor::beginSegment(const MotionSegment& segment) {
  inner_->beginSegment(segment);
  predicted_ = segment.predicted;
  expected_.reset();  // a transit alone moves nothing: a missed object stays where it was seen
}

ExecutionReport CameraExecutor::execute(const std::vector<Twist2>& controls, double duration) {
  const ExecutionReport report = inner_->execute(controls, duration);
  const size_t done = static_cast<size_t>(report.executed_controls);
  if (predict_missed_ && done > 0 && done <= predicted_.size()) expected_ = predicted_[done - 1];
  return report;
}

State CameraExecutor::observe() {
  PerceptionFrame frame;
  frame.cycle = cycle_;
  frame.time = inner_->time();
  const State q = perception_.observe(inner_->trueState(), &frame, expected_ ? &*expected_ : nullptr);
  expected_.reset();  // a prediction is used once: later observations keep the pose it gave
  frames_.push_back(std::move(frame));
  return q;
}

bool CameraExecutor::confirmGoal() const {
  if (!confirm_goal_ || frames_.empty()) return false;
  const std::vector<ObjectSighting>& seen = frames_.back().objects;
  return std::any_of(seen.begin(), seen.end(), [](const ObjectSighting& s) { return s.stale; });
}

}  // namespace kdrrf
