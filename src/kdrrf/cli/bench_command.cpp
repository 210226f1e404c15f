// kdrrf bench ...: run the paper's experiments (run), join shard files (merge), print the tables
// and the success-rate plot (report), set two runs of the same trials side by side (compare), and
// write OMPL benchmark logs (export-ompl).
// docs/benchmark.md describes the suites, the results format and a cluster workflow.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "kdrrf/bench/host_info.h"
#include "kdrrf/bench/merge.h"
#include "kdrrf/bench/ompl_log.h"
#include "kdrrf/bench/paired_comparison.h"
#include "kdrrf/bench/parallel_runner.h"
#include "kdrrf/bench/progress.h"
#include "kdrrf/bench/report.h"
#include "kdrrf/bench/results_file.h"
#include "kdrrf/bench/shard.h"
#include "kdrrf/bench/success_plot.h"
#include "kdrrf/bench/suite.h"
#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/cli/stop_signals.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::cli {
namespace {

using namespace kdrrf::bench;

// The lines of each file; a torn last line (an interrupted run) is left out with a warning.
std::vector<NamedLines> loadFiles(const std::vector<std::string>& files) {
  std::vector<NamedLines> out;
  for (const std::string& file : files) {
    if (!std::filesystem::exists(file)) throw std::runtime_error(file + ": no such file");
    ResultsText text = readResultsFile(file);
    if (!text.torn.empty())
      std::fprintf(stderr, "kdrrf: warning: %s: ignoring a torn last line (%zu bytes)\n", file.c_str(),
                   text.torn.size());
    out.push_back({file, std::move(text.lines)});
  }
  return out;
}

std::vector<TrialRecord> loadRecords(const std::vector<std::string>& files) {
  std::vector<TrialRecord> records;
  for (const nlohmann::json& line : mergeLines(loadFiles(files))) records.push_back(parseRecord(line));
  if (records.empty()) throw std::runtime_error("no results in " + fmt::format("{}", fmt::join(files, ", ")));
  return records;
}

// ---------------------------------------------------------------------------------------------
// kdrrf bench run

struct RunArgs {
  std::string suite;
  std::string output;
  TrialRequest request;
  int jobs = 0;  // 0: defaultJobs(threads), chosen when the run starts
  int threads = 1;
  std::string shard = "1/1";
  std::string runs_dir;
  bool dry_run = false;
  std::string executor = "simple";
  std::string friction_cone = "pyramidal";
};

// The trials of the request that the results file does not hold yet. A key that is there with
// other settings (another budget, other parameters) is an error: its line would not belong.
std::vector<Trial> trialsToRun(const std::vector<Trial>& wanted, const ResultsText& existing,
                               const std::string& output) {
  std::map<std::string, std::string> configs;  // key -> settings fingerprint
  for (size_t i = 0; i < existing.lines.size(); ++i) {
    try {
      const TrialRecord r = parseRecord(existing.lines[i]);
      configs[r.key] = r.config;
    } catch (const RecordError& e) {
      throw std::runtime_error(fmt::format("{}: line {}: {}", output, i + 1, e.what()));
    }
  }
  std::vector<Trial> out;
  for (const Trial& t : wanted) {
    const auto it = configs.find(t.key());
    if (it == configs.end()) {
      out.push_back(t);
    } else if (it->second != t.fingerprint()) {
      throw std::runtime_error(fmt::format(
          "{} holds trial {} run with other settings (budget, parameters, scene or executor options); "
          "write to another file or run with the settings it was made with",
          output, t.key()));
    }
  }
  return out;
}

void runBench(const RunArgs& args) {
  const Suite& suite = findSuite(args.suite);
  const Shard shard = parseShard(args.shard);
  TrialRequest request = args.request;
  request.executor = parseExecutorKind(args.executor);
  if (request.smooth && request.executor != ExecutorKind::Full)
    throw std::invalid_argument("--smooth works with --executor full only");
  request.friction_cone = *parseFrictionCone(args.friction_cone);  // CLI11 checked the name
  const std::vector<Trial> all = planTrials(suite, request);
  std::vector<Trial> mine;
  for (size_t i : shardPositions(all.size(), shard)) mine.push_back(all[i]);

  // The lock comes first: repairing cuts the file, which only its one writer may do. Opening the
  // file is also the check that -o can be written, before any trial runs.
  std::unique_ptr<ResultsAppender> results;
  if (!args.dry_run) {
    if (!args.runs_dir.empty()) requireWritableFolder("--runs-dir", args.runs_dir);
    requireWritableFile("-o", args.output);
    results = std::make_unique<ResultsAppender>(args.output);
  }
  const ResultsText existing = args.dry_run ? readResultsFile(args.output) : repairResultsFile(args.output);
  if (!existing.torn.empty())
    std::fprintf(stderr, "kdrrf: %s: %s a torn last line (%zu bytes) left by an interrupted run\n",
                 args.output.c_str(), args.dry_run ? "would cut off" : "cut off", existing.torn.size());
  const std::vector<Trial> todo = trialsToRun(mine, existing, args.output);
  const int wanted_jobs = args.jobs > 0 ? args.jobs : defaultJobs(args.threads);
  const int jobs = std::max(1, std::min<int>(wanted_jobs, std::max<int>(1, static_cast<int>(todo.size()))));
  // In place before the line below: once it is printed, a signal stops the run and keeps its lines.
  const StopSignals signals;
  fmt::print("suite {}: {} trials{}, {} already in {}, {} to run, {} at a time on {} thread{} each\n", suite.name,
             all.size(), shard.count > 1 ? fmt::format(" (shard {}/{}: {})", shard.index, shard.count, mine.size()) : "",
             mine.size() - todo.size(), args.output, todo.size(), jobs, args.threads, args.threads == 1 ? "" : "s");
  std::fflush(stdout);
  if (args.dry_run || todo.empty()) return;
  if (!args.runs_dir.empty()) std::filesystem::create_directories(args.runs_dir);
  // Mesa's llvmpipe rasterises on as many threads as the machine has cores, in each camera trial:
  // one trial rendering on all of them while the others plan oversubscribes the cores, and the
  // planning budget is wall time (measured: 80 % of a core per trial, 2 trials on 2 cores). The
  // cores are shared out among the trials instead; the pixels do not depend on the count. A value
  // the user set stays. Set before the first camera opens EGL, which reads it.
  if (args.request.perception != "gaussian") {
    const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    setenv("LP_NUM_THREADS", std::to_string(std::max(1, cores / (jobs * std::max(1, args.threads)))).c_str(), 0);
  }

  ParallelRunOptions options;
  options.jobs = jobs;
  options.runs_dir = args.runs_dir;
  options.where = {hostName(), cpuModel(), jobs, args.threads};
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (tty) {
    options.on_tick = [](const Progress& p) {
      std::fprintf(stderr, "\r\033[K%s", progressBar(p).c_str());
      std::fflush(stderr);
    };
    options.on_done = [](const Trial&, const nlohmann::json& line, const Progress& p) {
      if (line.value("outcome", "") == kErrorOutcome) std::fprintf(stderr, "\r\033[K%s\n", progressLine(line, p).c_str());
      std::fprintf(stderr, "\r\033[K%s", progressBar(p).c_str());
      std::fflush(stderr);
    };
  } else {
    options.on_done = [](const Trial&, const nlohmann::json& line, const Progress& p) {
      std::fprintf(stderr, "%s\n", progressLine(line, p).c_str());
      std::fflush(stderr);
    };
  }

  options.cancel = &signals.flag();
  const ParallelRunSummary summary = runTrialsInParallel(todo, *results, options);
  if (tty) std::fprintf(stderr, "\n");

  const Progress& p = summary.progress;
  fmt::print("{} {} of {} trials in {} ({} successes, {} errors) -> {}\n", summary.cancelled ? "interrupted after" : "ran",
             p.done, todo.size(), formatDuration(p.elapsed_s), p.successes, p.errors, args.output);
  if (summary.cancelled) {
    fmt::print("the trials in flight were dropped; run the same command again to resume\n");
    std::fflush(stdout);
    throw CLI::RuntimeError(signals.exitCode());
  }
}

void addRunCommand(CLI::App& bench) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* run = bench.add_subcommand("run", "Run a benchmark suite, appending one JSON line per trial");
  run->add_option("--suite", args->suite, "sim (Table I), real (Table II emulation) or quick")
      ->required()
      ->check(CLI::IsMember(suiteNames()));
  run->add_option("-o,--output", args->output, "results file (JSON Lines); resumed when it exists")->required();
  run->add_option("--tasks", args->request.tasks, "tasks to run (comma-separated; default: the suite's)")
      ->delimiter(',')
      ->check(CLI::IsMember(taskTypes()));
  // Checked against the registry and the suite's variants when the trials are planned.
  run->add_option("--planners", args->request.planners,
                  "planners or the suite's variants to run (comma-separated; default: the suite's)")
      ->delimiter(',');
  run->add_option("--trials", args->request.trials, "trials per task and planner (default: the suite's)")
      ->check(CLI::PositiveNumber);
  run->add_option("--budget-scale", args->request.budget_scale, "multiply every planning-time budget")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  run->add_option("--seeds", args->request.first_seed, "scene seed of trial 0 (trial t uses FIRST + t)")
      ->capture_default_str();
  run->add_option("--threads", args->threads, "planner threads per trial (the same results for every count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  run->add_option("--jobs", args->jobs,
                  fmt::format("trials run at the same time (each with --threads threads); default: the cores / "
                              "--threads, and at most MemAvailable / {} MiB (one trial's measured peak, with room) "
                              "- here now {}",
                              kTrialFootprintBytes >> 20, defaultJobs(1)))
      ->check(CLI::PositiveNumber);
  run->add_option("--shard", args->shard, "run only the K-th of N slices of the trial list (K/N)")
      ->capture_default_str();
  run->add_option("--param", args->request.params, "planner parameter name=value for every planner (repeatable)");
  run->add_option("--executor", args->executor,
                  "simple (the planner's model, perturbed) or full (free boxes under gravity, a torque-limited "
                  "arm with a collision reflex); full trials are keyed and reported as <planner>@full")
      ->check(CLI::IsMember({"simple", "full"}))
      ->capture_default_str();
  run->add_flag("--smooth", args->request.smooth,
                "with --executor full: the arm follows jerk-limited 1 kHz trajectories (docs/robot.md); trials are "
                "keyed and reported as <planner>@full@smooth");
  run->add_option("--perception", args->request.perception,
                  "how the executor observes objects: gaussian (the suite's noise) or camera (AprilTags), "
                  "camera+predict, camera+confirm, camera+predict+confirm (docs/perception.md); camera trials "
                  "are keyed and reported as <planner>@<perception>")
      ->check(CLI::IsMember(perceptionNames()))
      ->capture_default_str();
  run->add_option("--friction-cone", args->friction_cone,
                  "the scenes' physics.friction_cone: pyramidal (the paper's model) or elliptic (Coulomb's circle), "
                  "for the planner's model and the simple executor alike (the full executor is always elliptic); "
                  "elliptic trials are keyed and reported as <planner>@elliptic")
      ->check(CLI::IsMember({"pyramidal", "elliptic"}))
      ->capture_default_str();
  run->add_option("--robot-friction", args->request.robot_friction,
                  "the scenes' physics.robot_friction, the arm-object sliding friction, for the planner's model and "
                  "both executors; trials with another than the default are keyed and reported as "
                  "<planner>@robot-mu<value>")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  run->add_option("--runs-dir", args->runs_dir, "also write each trial's full run JSON (with trajectory) here");
  run->add_flag("--dry-run", args->dry_run, "print how many trials would run, run none");
  run->callback([args] { runBench(*args); });
}

// ---------------------------------------------------------------------------------------------
// kdrrf bench merge / report / compare / export-ompl

void addMergeCommand(CLI::App& bench) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>();
  CLI::App* merge = bench.add_subcommand("merge", "Join results files (shards), one line per trial");
  merge->add_option("files", *files, "results files")->required();
  merge->add_option("-o,--output", *output, "merged results file to write")->required();
  merge->callback([files, output] {
    requireWritableFile("-o", *output);
    const std::vector<NamedLines> inputs = loadFiles(*files);
    size_t read = 0;
    for (const NamedLines& in : inputs) read += in.lines.size();
    const std::vector<nlohmann::json> merged = mergeLines(inputs);
    std::string text;
    for (const nlohmann::json& line : merged) text += line.dump() + "\n";
    writeFileAtomically(*output, text);
    fmt::print("merged {} lines of {} file{} into {} trials ({} duplicates dropped) -> {}\n", read, inputs.size(),
               inputs.size() == 1 ? "" : "s", merged.size(), read - merged.size(), *output);
  });
}

void addReportCommand(CLI::App& bench) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto format = std::make_shared<std::string>("md");
  auto output = std::make_shared<std::string>();
  auto plot = std::make_shared<std::string>();
  auto phases = std::make_shared<bool>(false);
  CLI::App* report = bench.add_subcommand("report", "Print the paper's tables for results, with its figures beside");
  report->add_option("files", *files, "results files (several are merged)")->required();
  report->add_option("--format", *format, "md or csv")->check(CLI::IsMember({"md", "csv"}))->capture_default_str();
  report->add_option("-o,--output", *output, "write the table here instead of printing it");
  report->add_option("--plot", *plot, "also write an SVG of success rate against planning-time budget");
  report->add_flag("--phases", *phases, "also give the share of planning time per phase (markdown)");
  report->callback([files, format, output, plot, phases] {
    if (!output->empty()) requireWritableFile("-o", *output);
    if (!plot->empty()) requireWritableFile("--plot", *plot);
    const std::vector<TrialRecord> records = loadRecords(*files);
    const std::vector<GroupSummary> groups = summarizeGroups(records);
    std::string table = *format == "csv" ? csvReport(groups) : markdownReport(groups);
    if (*phases) table += phaseReport(groups);
    if (output->empty()) {
      fmt::print("{}", table);
    } else {
      writeFileAtomically(*output, table);
      fmt::print("wrote {}\n", *output);
    }
    if (!plot->empty()) {
      writeFileAtomically(*plot, successPlotSvg(records));
      fmt::print("wrote {}\n", *plot);
    }
  });
}

void addCompareCommand(CLI::App& bench) {
  auto before = std::make_shared<std::string>();
  auto after = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  CLI::App* compare = bench.add_subcommand(
      "compare", "Set two results files of the same trials side by side: same decisions, paired time ratios");
  compare->add_option("before", *before, "results file of the first run (the reference)")->required();
  compare->add_option("after", *after, "results file of the second run (the same trials, another build, thread "
                                       "count or day)")
      ->required();
  compare->add_option("-o,--output", *output, "write the table here instead of printing it");
  compare->callback([before, after, output] {
    if (!output->empty()) requireWritableFile("-o", *output);
    const std::vector<TrialRecord> first = loadRecords({*before});
    const std::vector<TrialRecord> second = loadRecords({*after});
    PairedComparison comparison;
    try {
      comparison = compareRuns(first, second);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(fmt::format("{} and {}: {}", *before, *after, e.what()));
    }
    const std::string table = pairedMarkdown(comparison, *before, *after);
    if (output->empty()) {
      fmt::print("{}", table);
    } else {
      writeFileAtomically(*output, table);
      fmt::print("wrote {}\n", *output);
    }
  });
}

// results.log -> results.sim-grasping.log when there are several experiments.
std::string experimentFile(const std::string& output, const std::string& experiment, size_t count) {
  if (count == 1) return output;
  const std::filesystem::path p(output);
  return (p.parent_path() / (p.stem().string() + "." + experiment + p.extension().string())).string();
}

void addExportCommand(CLI::App& bench) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>();
  CLI::App* exp = bench.add_subcommand(
      "export-ompl", "Write OMPL benchmark logs (one per suite and task) for ompl_benchmark_statistics.py");
  exp->add_option("files", *files, "results files (several are merged)")->required();
  exp->add_option("-o,--output", *output,
                  "log file; with several experiments, one file each: NAME.<suite>-<task>.EXT")
      ->required();
  exp->callback([files, output] {
    requireWritableFile("-o", *output);
    const std::vector<OmplExperiment> experiments = omplExperiments(loadRecords(*files));
    for (const OmplExperiment& e : experiments) {
      const std::string file = experimentFile(*output, e.name, experiments.size());
      writeFileAtomically(file, omplLog(e));
      fmt::print("experiment {}: {} runs -> {}\n", e.name, e.records.size(), file);
    }
  });
}

}  // namespace

void registerBenchCommands(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Reproduce the paper's experiments (run, merge, report, compare, export-ompl)");
  bench->require_subcommand(1);
  addRunCommand(*bench);
  addMergeCommand(*bench);
  addReportCommand(*bench);
  addCompareCommand(*bench);
  addExportCommand(*bench);
}

}  // namespace kdrrf::cli
