#include "kdrrf/execution/camera_executor.h"

namespace kdrrf {

CameraExecutor::CameraExecutor(std::unique_ptr<SimulatedExecutor> inner, const Scene& nominal)
    : inner_(std::move(inner)), perception_(inner_->world().scene(), nominal) {}

void CameraExecutor::setLabels(int cycle, int action) {
  cycle_ = cycle;
  inner_->setLabels(cycle, action);
}

State CameraExecutor::observe() {
  PerceptionFrame frame;
  frame.cycle = cycle_;
  frame.time = inner_->time();
  const State q = perception_.observe(inner_->trueState(), &frame);
  frames_.push_back(std::move(frame));
  return q;
}

}  // namespace kdrrf
