// kdrrf.SimulatedExecutor: the library's simulated executor (execution/simulated_executor.h), a
// second MuJoCo world with the perturbations as keyword arguments, behind the same observe() /
// execute(segment) as a Python executor, so that a Python executor can wrap it (examples/). Passed
// to kdrrf.plan directly, the closed loop drives the C++ executor itself (full trajectory).
#pragma once

#include <memory>

#include "executor_bridge.h"
#include "kdrrf/execution/simulated_executor.h"
#include "kdrrf/planners/params.h"

namespace kdrrf::python {

class PySimulatedExecutor : public SegmentExecutor {
 public:
  // `scene` must have its start joints; `gamma` the planner's bounds (planners/forest_planner.h).
  PySimulatedExecutor(const Scene& scene, const TransitionParams& gamma, const ExecutorPerturbation& perturbation,
                      std::uint64_t seed);

  pybind11::object observe() override;
  // follow(transit) when there is one, then the controls unless the transit failed or was stopped,
  // then settle(); returns the report dict (ok, reason, executed_controls, duration_s, aborted,
  // transit_stopped, max_displacement_m). Runs without the GIL.
  pybind11::object execute(const Segment& segment) override;

  SimulatedExecutor& executor() { return *executor_; }

 private:
  std::unique_ptr<SimulatedExecutor> executor_;
};

}  // namespace kdrrf::python
