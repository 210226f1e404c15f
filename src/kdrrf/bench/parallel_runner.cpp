#include "kdrrf/bench/parallel_runner.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "kdrrf/model/atomic_file.h"

namespace kdrrf::bench {

std::string runFileName(const Trial& trial) {
  std::string name = trial.key();
  std::replace(name.begin(), name.end(), '/', '_');
  return name + ".json";
}

ParallelRunSummary runTrialsInParallel(const std::vector<Trial>& trials, ResultsAppender& results,
                                       const ParallelRunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto started = Clock::now();
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(trials.size())));

  // Workers see one flag: the user's cancel and our own stop (after an error) both set it.
  std::atomic<bool> stop{false};
  std::atomic<size_t> next{0};
  std::mutex mutex;  // guards progress, failure, finished_workers and the callback
  std::condition_variable changed;
  Progress progress;
  progress.total = static_cast<int>(trials.size());
  std::exception_ptr failure;
  int finished_workers = 0;

  TrialRunOptions trial_options;
  trial_options.cancel = &stop;
  trial_options.keep_run = !options.runs_dir.empty();
  trial_options.where = options.where;
  trial_options.where.jobs = jobs;

  const auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= trials.size() || stop.load()) break;
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++progress.running;
      }
      const Trial& trial = trials[i];
      try {
        const TrialRun run = runTrial(trial, trial_options);
        // The run file first, so that a trial in the results file always has its run file.
        if (!run.cancelled && run.run)
          writeFileAtomically((std::filesystem::path(options.runs_dir) / runFileName(trial)).string(),
                              run.run->dump(1) + "\n");
        if (!run.cancelled) results.append(run.line);
        std::lock_guard<std::mutex> lock(mutex);
        --progress.running;
        if (run.cancelled) continue;
        ++progress.done;
        if (run.line.value("success", false)) ++progress.successes;
        if (run.line.value("outcome", "") == kErrorOutcome) ++progress.errors;
        progress.elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
        if (options.on_done) options.on_done(trial, run.line, progress);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        --progress.running;
        if (!failure) failure = std::current_exception();
        stop.store(true);
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++finished_workers;
    changed.notify_all();
  };

  std::vector<std::thread> threads;
  for (int k = 0; k < jobs; ++k) threads.emplace_back(worker);
  // Forward the user's cancel to the workers until they are all done; tick the progress display.
  auto last_tick = Clock::now();
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (finished_workers < jobs) {
      changed.wait_for(lock, std::chrono::milliseconds(50));
      if (options.cancel && options.cancel->load()) stop.store(true);
      const auto now = Clock::now();
      if (options.on_tick && now - last_tick >= std::chrono::seconds(1)) {
        last_tick = now;
        progress.elapsed_s = std::chrono::duration<double>(now - started).count();
        options.on_tick(progress);
      }
    }
  }
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);

  ParallelRunSummary summary;
  summary.progress = progress;
  summary.progress.elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
  summary.cancelled = options.cancel && options.cancel->load();
  return summary;
}

}  // namespace kdrrf::bench
