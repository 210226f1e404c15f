// kdrrf trajectory: every executed segment of a run (each transit path, each cycle's executed
// pushes) as a jerk-limited joint trajectory sampled for a robot controller
// (execution/time_parametrization.h): one CSV per segment and an index.json (docs/robot.md).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "kdrrf/cli/commands.h"
#include "kdrrf/cli/output_check.h"
#include "kdrrf/execution/time_parametrization.h"
#include "kdrrf/model/atomic_file.h"
#include "kdrrf/planners/planner_parameters.h"
#include "kdrrf/viz/run_file.h"

namespace kdrrf::cli {
namespace {

using nlohmann::json;

struct ExportOptions {
  std::string run, output;
  SmoothingOptions smoothing;
};

struct ExportedSegment {
  int cycle = 0;
  std::string reason;
  int controls = 0;  // pushes: how many
  SmoothSegment smooth;
};

// t, q1..q7, dq1..dq7, ddq1..ddq7; every number in the shortest form that reads back exactly.
std::string csvOf(const JointTrajectory& t) {
  const std::vector<JointVector> dq = t.derivative(1), ddq = t.derivative(2);
  std::string out = "t";
  for (const char* name : {"q", "dq", "ddq"})
    for (int j = 1; j <= panda::kDof; ++j) out += fmt::format(",{}{}", name, j);
  out += '\n';
  for (size_t k = 0; k < t.q.size(); ++k) {
    out += fmt::format("{}", static_cast<double>(k) / t.rate);
    for (const std::vector<JointVector>* x : {&t.q, &dq, &ddq})
      for (int j = 0; j < panda::kDof; ++j) out += fmt::format(",{}", (*x)[k][j]);
    out += '\n';
  }
  return out;
}

json limitsJson(const TrajectoryLimits& l) {
  const auto joints = [](const JointVector& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  return {{"joint_velocity", joints(l.velocity)},       {"joint_acceleration", joints(l.acceleration)},
          {"joint_jerk", joints(l.jerk)},               {"tool_speed", l.tool_speed},
          {"tool_acceleration", l.tool_acceleration},   {"tool_jerk", l.tool_jerk},
          {"tool_angular_speed", l.tool_angular_speed}, {"tool_angular_acceleration", l.tool_angular_acceleration},
          {"tool_angular_jerk", l.tool_angular_jerk}};
}

// "joint velocity" -> "joint_velocity".
std::string keyOf(LimitKind k) {
  std::string s = toString(k);
  for (char& c : s)
    if (c == ' ') c = '_';
  return s;
}

json segmentJson(const ExportedSegment& e, const std::string& file) {
  const SmoothSegment& s = e.smooth;
  json peaks = json::object();
  for (const LimitPeak& p : s.peaks) {
    json entry = {{"fraction", p.fraction()}, {"value", p.value}, {"limit", p.limit}, {"t", p.time}};
    if (p.joint >= 0) entry["joint"] = p.joint + 1;
    peaks[keyOf(p.kind)] = entry;
  }
  json out = {{"file", file},
              {"kind", toString(s.kind)},
              {"cycle", e.cycle},
              {"reason", e.reason},
              {"samples", s.trajectory.q.size()},
              {"duration_s", s.trajectory.duration()},
              {"planned_s", s.planned_s},
              {"speed_scale", s.speed_scale},
              {"start", toJoints(s.trajectory.q.front())},
              {"end", toJoints(s.trajectory.q.back())},
              {"filter_samples", s.filter_samples},
              {"rests", s.rests},
              {"peaks", peaks}};
  if (s.kind == SmoothSegment::Kind::Pushes) {
    out["controls"] = e.controls;
    out["tool_deviation"] = {{"max_mm", s.deviation.max_mm},
                             {"p99_mm", s.deviation.p99_mm},
                             {"max_deg", s.deviation.max_deg},
                             {"p99_deg", s.deviation.p99_deg}};
  } else {
    out["path_deviation_rad"] = s.path_deviation_rad;
  }
  return out;
}

// The settings the run was planned with: its parameters over the defaults.
ForestSettings runSettings(const viz::RunFile& run) {
  ParamSet params = forestPlannerParams();
  for (const std::string& a : run.params) {
    try {
      params.setAssignment(a);
    } catch (const ParamError& e) {
      throw viz::RunFileError(fmt::format("{}: field 'params': {}", run.source, e.what()));
    }
  }
  return ForestSettings::from(params);
}

void exportTrajectories(const ExportOptions& o) {
  const viz::RunFile run = viz::readRunFile(o.run);
  const ForestSettings settings = runSettings(run);
  const World world(run.scene);
  const TrajectoryGenerator generator(ArmModel::of(world), run.scene.robot.push_height, settings.gamma, o.smoothing);

  // Everything is made before anything is written: a refused segment leaves no partial export.
  std::vector<ExportedSegment> segments;
  for (const viz::RunCycle& c : run.cycles) {
    const auto fail = [&](const std::string& what, const std::string& why) {
      throw TrajectoryError(fmt::format("{}: cycle {}{}: {}", o.run, c.cycle, what.empty() ? "" : " " + what, why));
    };
    if (!c.has_execution)
      fail("", "the run file does not say what was executed (field executed_controls)");
    if (c.transit_path.size() >= 2) {
      try {
        segments.push_back({c.cycle, c.reason, 0, generator.transit(c.transit_path)});
      } catch (const TrajectoryError& e) {
        fail("transit", e.what());
      }
    }
    if (c.executed_controls == 0) continue;
    std::optional<panda::Joints> start = c.root_robot;
    if (!start) fail("pushes", "the run file has no root_robot for this cycle (written by an older kdrrf)");
    const double duration = c.control_duration > 0 ? c.control_duration : settings.control_duration;
    std::vector<Twist2> controls;
    for (int k = 0; k < c.executed_controls; ++k) controls.push_back({c.controls[k][0], c.controls[k][1], c.controls[k][2]});
    try {
      segments.push_back({c.cycle, c.reason, c.executed_controls, generator.pushes(*start, controls, duration)});
    } catch (const TrajectoryError& e) {
      fail("pushes", e.what());
    }
  }

  std::filesystem::create_directories(o.output);
  json index = {{"format", "kdrrf-trajectories/1"},
                {"run", o.run},
                {"rate_hz", o.smoothing.rate},
                {"margin", o.smoothing.margin},
                {"transit_tolerance_rad", o.smoothing.transit_tolerance},
                {"limits", limitsJson(o.smoothing.limits)},
                {"limits_with_margin", limitsJson(generator.limits())},
                {"segments", json::array()}};
  for (size_t i = 0; i < segments.size(); ++i) {
    const ExportedSegment& e = segments[i];
    const std::string file = fmt::format("segment_{:03}_cycle_{}_{}.csv", i, e.cycle, toString(e.smooth.kind));
    writeFileAtomically((std::filesystem::path(o.output) / file).string(), csvOf(e.smooth.trajectory));
    index["segments"].push_back(segmentJson(e, file));
  }
  writeFileAtomically((std::filesystem::path(o.output) / "index.json").string(), index.dump(2) + "\n");

  double worst = 0;
  for (const ExportedSegment& e : segments)
    for (const LimitPeak& p : e.smooth.peaks) worst = std::max(worst, p.fraction());
  // The peaks are fractions of the limits with the margin; the line gives the published limits'.
  fmt::print("{}: {} segments written to {} ({:g} Hz, margin {:g}); the closest to a published limit reaches {:.0f} % "
             "of it\n",
             o.run, segments.size(), o.output, o.smoothing.rate, o.smoothing.margin,
             100 * worst * (1 - o.smoothing.margin));
}

}  // namespace

void registerTrajectoryCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "trajectory", "Write a run's executed segments as jerk-limited joint trajectories for a robot controller");
  auto o = std::make_shared<ExportOptions>();
  cmd->add_option("RUN", o->run, "Run file (JSON, format kdrrf-run/1)")->required();
  cmd->add_option("-o,--output", o->output, "Folder for the CSV files and index.json (created when missing)")
      ->required();
  cmd->add_option("--rate", o->smoothing.rate, "Samples per second")->check(CLI::Range(100.0, 10000.0))->capture_default_str();
  cmd->add_option("--margin", o->smoothing.margin, "Stay this fraction below every limit")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  cmd->add_option("--transit-tolerance", o->smoothing.transit_tolerance,
                  "rad: how far a transit may leave its path's lines (joint space) where it passes a turn at speed")
      ->check(CLI::Range(1e-6, 0.1))
      ->capture_default_str();
  cmd->callback([o] {
    requireWritableFolder("-o", o->output);
    exportTrajectories(*o);
  });
}

}  // namespace kdrrf::cli
