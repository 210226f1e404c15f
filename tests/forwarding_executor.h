// An executor that hands every call to another one: a test derives from it and overrides only
// the calls it watches or changes.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kdrrf/execution/executor.h"

namespace kdrrf::testing {

class ForwardingExecutor : public Executor {
 public:
  explicit ForwardingExecutor(Executor& inner) : inner_(inner) {}
  State observe() override { return inner_.observe(); }
  void beginSegment(const MotionSegment& segment) override { inner_.beginSegment(segment); }
  ExecutionReport follow(const JointPath& path) override { return inner_.follow(path); }
  ExecutionReport execute(const std::vector<Twist2>& controls, double duration) override {
    return inner_.execute(controls, duration);
  }
  void settle() override { inner_.settle(); }
  bool confirmGoal() const override { return inner_.confirmGoal(); }
  std::string lost() const override { return inner_.lost(); }
  const char* kind() const override { return inner_.kind(); }
  double transitTolerance() const override { return inner_.transitTolerance(); }
  const std::vector<TrajectoryFrame>& trajectory() const override { return inner_.trajectory(); }
  void setLabels(int cycle, int action) override { inner_.setLabels(cycle, action); }
  std::optional<State> groundTruth() const override { return inner_.groundTruth(); }

 protected:
  Executor& inner_;
};

}  // namespace kdrrf::testing
