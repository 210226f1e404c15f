#include "simulated.h"

#include "state_convert.h"

namespace kdrrf::python {
namespace py = pybind11;

PySimulatedExecutor::PySimulatedExecutor(const Scene& scene, const TransitionParams& gamma,
                                         const ExecutorPerturbation& perturbation, std::uint64_t seed) {
  executor_ = std::make_unique<SimulatedExecutor>(scene, startState(scene), gamma, perturbation, seed);
}

py::object PySimulatedExecutor::observe() {
  State q;
  {
    py::gil_scoped_release nogil;
    q = executor_->observe();
  }
  return observation(q);
}

py::object PySimulatedExecutor::execute(const Segment& segment) {
  const MotionSegment& m = segment.motion;
  ExecutionReport transit, controls;
  bool ran_controls = false;
  {
    py::gil_scoped_release nogil;
    executor_->setLabels(segment.cycle, 0);
    if (m.transit.size() >= 2) transit = executor_->follow(m.transit);
    if (transit.ok && transit.displaced_object < 0) {
      controls = executor_->execute(m.controls, m.control_duration);
      ran_controls = true;
    }
    executor_->settle();
  }
  py::dict d;
  const bool ok = transit.ok && controls.ok;
  d["ok"] = ok;
  d["reason"] = !transit.ok || transit.displaced_object >= 0 ? transit.reason : controls.reason;
  d["executed_controls"] = ran_controls ? controls.executed_controls : 0;
  d["aborted"] = controls.aborted;
  d["transit_stopped"] = transit.displaced_object >= 0;
  d["max_displacement_m"] = transit.max_displacement_m;
  d["duration_s"] = transit.duration_s + d["executed_controls"].cast<int>() * m.control_duration;
  return d;
}

}  // namespace kdrrf::python
