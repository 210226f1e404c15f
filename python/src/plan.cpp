#include "plan.h"

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "executor_bridge.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/start_configuration.h"
#include "simulated.h"
#include "to_python.h"

namespace kdrrf::python {
namespace py = pybind11;

namespace {

// How often the planning thread takes the GIL to let Python handle a signal (Ctrl-C) while the
// planner runs: often enough to feel immediate, rare enough to cost nothing.
constexpr double kSignalCheckPeriodS = 0.05;

// What a run learns from Python while it runs with the GIL released: a KeyboardInterrupt (the run
// is cancelled) or another exception (raised again when the run has stopped). Sets the run's
// cancel flag in both cases. Every member is used only with the GIL held, or after the run.
class PythonEvents {
 public:
  std::atomic<bool> cancel{false};
  bool interrupted = false;
  std::optional<py::error_already_set> error;

  // GIL held.
  void take(py::error_already_set& e) {
    if (e.matches(PyExc_KeyboardInterrupt)) interrupted = true;
    else if (!error) error = std::move(e);
    cancel = true;
  }
  // GIL held: runs Python's signal handlers (only the main thread does).
  void checkSignals() {
    if (PyErr_CheckSignals() != 0) {
      py::error_already_set e;
      take(e);
    }
  }
};

// The planning clock (the termination condition reads it at every poll): the steady clock, and
// every kSignalCheckPeriodS, in the thread that called plan, a brief hold of the GIL to check
// for signals. A signal only sets the cancel flag, which the termination condition also polls.
TimeSource signalCheckingClock(PythonEvents& events) {
  const std::thread::id caller = std::this_thread::get_id();
  auto last = std::make_shared<double>(steadySeconds());
  return [&events, caller, last] {
    const double now = steadySeconds();
    if (now - *last >= kSignalCheckPeriodS && std::this_thread::get_id() == caller) {
      *last = now;
      py::gil_scoped_acquire gil;
      events.checkSignals();
    }
    return now;
  };
}

std::string valueText(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  return py::str(v);
}

}  // namespace

ParamSet plannerParamsFrom(const std::string& planner, const std::string& task_type, const py::dict& params) {
  ParamSet set = plannerParams(planner, task_type);
  for (const auto& [name, value] : params) set.set(py::str(name), valueText(value));
  return set;
}

py::dict plan(const Scene& given, const std::string& planner, std::uint64_t seed, double budget,
              const py::dict& params, const py::object& executor, const py::object& progress, int threads) {
  if (!(budget > 0)) throw py::value_error("budget: must be greater than 0 s");
  if (threads < 1) throw py::value_error("threads: must be at least 1");
  const Scene scene = withStartJoints(given);
  const ParamSet set = plannerParamsFrom(planner, scene.task.type, params);

  PythonEvents events;
  RunOptions run;
  run.budget_s = budget;
  run.cancel = &events.cancel;
  run.clock = signalCheckingClock(events);
  if (!progress.is_none()) {
    run.on_cycle = [&events, &progress](const CycleRecord& c, double elapsed) {
      nlohmann::json j = toJson(c);
      j["elapsed_planning_s"] = elapsed;
      py::gil_scoped_acquire gil;
      try {
        progress(toPython(j));
      } catch (py::error_already_set& e) {
        events.take(e);
      }
      events.checkSignals();
    };
  }

  std::unique_ptr<ExecutorBridge> bridge;
  RunResult result;
  if (executor.is_none()) {
    SimulatedRunSpec spec;
    spec.planner_seed = deriveSeed(seed, 0);
    spec.executor_seed = deriveSeed(seed, 1);
    spec.run = run;
    spec.threads = threads;
    py::gil_scoped_release nogil;
    result = runSimulated(scene, set, spec);
  } else if (py::isinstance<PySimulatedExecutor>(executor)) {
    SimulatedExecutor& sim = executor.cast<PySimulatedExecutor&>().executor();
    py::gil_scoped_release nogil;
    result = runOnExecutor(scene, set, deriveSeed(seed, 0), threads, sim, run);
  } else if (py::isinstance<SegmentExecutor>(executor)) {
    bridge = std::make_unique<ExecutorBridge>(executor.cast<SegmentExecutor&>(), scene, ForestSettings::from(set).gamma,
                                              events.cancel);
    py::gil_scoped_release nogil;
    result = runOnExecutor(scene, set, deriveSeed(seed, 0), threads, *bridge, run);
  } else {
    throw py::type_error("executor: expected None, a kdrrf.SimulatedExecutor or a kdrrf.Executor subclass, got " +
                         py::repr(executor).cast<std::string>());
  }
  result.planner = planner;
  result.seed = seed;
  result.param_sources = parameterSources(planner, scene.task.type, set);

  // Python's part of the outcome: an executor's exception fails the run, an interrupt cancels it,
  // any other exception (from the progress callback) is raised again now that the run is over.
  const auto override = [&](RunOutcome outcome, const std::string& message) {
    result.outcome = outcome, result.message = message, result.success = false;
    if (result.success_true) result.success_true = false;
  };
  if (bridge && bridge->error()) override(RunOutcome::ExecutionFailed, *bridge->error());
  else if ((events.interrupted || (bridge && bridge->interrupted())) && result.outcome != RunOutcome::Goal)
    override(RunOutcome::Cancelled, "interrupted (KeyboardInterrupt)");
  if (events.error) {
    py::error_already_set e = std::move(*events.error);
    events.error.reset();
    throw e;
  }
  return runToPython(toJson(result));
}

}  // namespace kdrrf::python
