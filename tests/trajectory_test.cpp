// Jerk-limited trajectories (execution/time_parametrization.h, `kdrrf trajectory`, --smooth).
// The exported files are checked by a checker written here from Franka's published limits alone:
// finite differences of the CSV positions and the tool's position from the Craig DH kinematics,
// none of the generator's own numbers.
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "fixtures.h"
#include "scratch_dir.h"
#include "kdrrf/execution/run_json.h"
#include "kdrrf/execution/simulated_run.h"
#include "kdrrf/execution/time_parametrization.h"
#include "kdrrf/planners/planner_registry.h"

namespace kdrrf {
namespace {

using Sample = std::array<double, 7>;

// Franka's "Robot and interface specifications": per joint, then the end effector's.
constexpr double kVelocity[7] = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
constexpr double kAcceleration[7] = {15, 7.5, 10, 12.5, 15, 20, 20};
constexpr double kJerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
constexpr double kTool[3] = {1.7, 13, 6500};         // m/s, m/s^2, m/s^3
constexpr double kToolAngular[3] = {2.5, 25, 12500};  // rad/s, rad/s^2, rad/s^3

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

Csv readCsv(const std::string& path) {
  std::ifstream in(path);
  Csv csv;
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) csv.header.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream r(line);
    for (std::string cell; std::getline(r, cell, ',');) row.push_back(std::stod(cell));
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

std::vector<Sample> positions(const Csv& csv) {
  std::vector<Sample> q;
  for (const auto& row : csv.rows) {
    Sample s;
    for (int j = 0; j < 7; ++j) s[j] = row[1 + j];
    q.push_back(s);
  }
  return q;
}

// Why the positions, held at rest before the first and after the last, break a limit (times
// 1 - margin), or "" when they do not: backward differences of the joints, and of the tool centre
// point (0.1034 m beyond the DH flange) and its rotation.
std::string limitViolation(std::vector<Sample> q, double rate, double margin) {
  const double s = 1 - margin, slack = 1 + 1e-9;
  for (int k = 0; k < 3; ++k) q.insert(q.begin(), q.front()), q.push_back(q.back());
  std::vector<Sample> x = q;
  const double* joint_limits[3] = {kVelocity, kAcceleration, kJerk};
  const char* names[3] = {"velocity", "acceleration", "jerk"};
  for (int order = 0; order < 3; ++order) {
    std::vector<Sample> d(x.size(), Sample{});
    for (size_t k = 1; k < x.size(); ++k)
      for (int j = 0; j < 7; ++j) d[k][j] = (x[k][j] - x[k - 1][j]) * rate;
    x = d;
    for (size_t k = 0; k < x.size(); ++k)
      for (int j = 0; j < 7; ++j)
        if (std::abs(x[k][j]) > joint_limits[order][j] * s * slack)
          return fmt::format("joint {} {} {} at sample {}", j + 1, names[order], x[k][j], k);
  }
  std::vector<Eigen::Vector3d> p, w;
  Eigen::Matrix3d prev;
  for (size_t k = 0; k < q.size(); ++k) {
    const Eigen::Isometry3d flange = panda::dhFlangePose(q[k]);
    p.push_back(flange * Eigen::Vector3d(0, 0, panda::kFlangeToTcp));
    if (k == 0) prev = flange.linear();
    const Eigen::AngleAxisd turn(prev.transpose() * flange.linear());
    w.push_back(prev * turn.axis() * turn.angle() * rate);
    prev = flange.linear();
  }
  w[0].setZero();
  for (int order = 0; order < 3; ++order) {
    std::vector<Eigen::Vector3d> d(p.size(), Eigen::Vector3d::Zero());
    for (size_t k = 1; k < p.size(); ++k) d[k] = (p[k] - p[k - 1]) * rate;
    p = d;
    for (size_t k = 0; k < p.size(); ++k) {
      if (p[k].norm() > kTool[order] * s * slack) return fmt::format("tool {} {} at sample {}", names[order], p[k].norm(), k);
      if (w[k].norm() > kToolAngular[order] * s * slack)
        return fmt::format("tool angular {} {} at sample {}", names[order], w[k].norm(), k);
    }
    if (order < 2) {
      std::vector<Eigen::Vector3d> e(w.size(), Eigen::Vector3d::Zero());
      for (size_t k = 1; k < w.size(); ++k) e[k] = (w[k] - w[k - 1]) * rate;
      w = e;
    }
  }
  return "";
}

double distance(const Sample& a, const panda::Joints& b) {
  double s = 0;
  for (int j = 0; j < 7; ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return std::sqrt(s);
}

// A run on the poll clock (the same run on any machine), written as a run file.
std::string writeRun(const Scene& scene, ExecutorKind executor, bool smooth, const std::string& path) {
  SimulatedRunSpec spec;
  spec.executor = executor;
  spec.smooth = smooth;
  spec.planner_seed = 2, spec.executor_seed = 3;
  spec.run.budget_s = 20;
  spec.run.clock = pollClock(2e-3);
  const RunResult r = runSimulated(scene, plannerParams("kdrrf", scene.task.type), spec);
  std::ofstream(path) << toJson(r).dump();
  return path;
}

class TrajectoryExport : public testing::ScratchDirTest {
 protected:
  // Exports `run` and checks every segment: the independent limit check, the columns' own
  // derivatives, the ends where the plan puts them, one segment per executed part of a cycle.
  void exportAndCheck(const std::string& run) {
    const testing::CommandResult r = testing::kdrrf(fmt::format("trajectory '{}' -o traj", run), dir_.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json index = nlohmann::json::parse(testing::readText(path("traj/index.json")));
    const nlohmann::json runj = nlohmann::json::parse(testing::readText(run));
    const double rate = index.at("rate_hz"), margin = index.at("margin");
    ASSERT_EQ(rate, 1000);
    ASSERT_EQ(margin, 0.1);
    size_t expected = 0;
    for (const auto& c : runj.at("cycles"))
      expected += (c.at("transit_path").size() >= 2 ? 1 : 0) + (c.at("executed_controls").get<int>() > 0 ? 1 : 0);
    ASSERT_GT(expected, 1u);
    ASSERT_EQ(index.at("segments").size(), expected);
    int transits = 0, pushes = 0;
    for (const auto& seg : index.at("segments")) {
      SCOPED_TRACE(seg.at("file").get<std::string>());
      const Csv csv = readCsv(path("traj/" + seg.at("file").get<std::string>()));
      ASSERT_EQ(csv.header.size(), 22u);
      EXPECT_EQ(csv.header[0], "t");
      EXPECT_EQ(csv.header[1], "q1");
      EXPECT_EQ(csv.header[8], "dq1");
      EXPECT_EQ(csv.header[15], "ddq1");
      ASSERT_EQ(csv.rows.size(), seg.at("samples").get<size_t>());
      const std::vector<Sample> q = positions(csv);
      EXPECT_EQ(limitViolation(q, rate, margin), "");
      // The velocity and acceleration columns are the positions' differences.
      for (size_t k = 1; k < csv.rows.size(); ++k) {
        EXPECT_NEAR(csv.rows[k][0], k / rate, 1e-12);
        for (int j = 0; j < 7; ++j) {
          const double v = (q[k][j] - q[k - 1][j]) * rate;
          ASSERT_NEAR(csv.rows[k][8 + j], v, 1e-6);
          ASSERT_NEAR(csv.rows[k][15 + j], (v - csv.rows[k - 1][8 + j]) * rate, 1e-3);
        }
      }
      const auto& c = runj.at("cycles").at(seg.at("cycle").get<int>() - runj.at("cycles")[0].at("cycle").get<int>());
      if (seg.at("kind") == "transit") {
        ++transits;
        const auto& p = c.at("transit_path");
        EXPECT_LT(distance(q.front(), p.front().get<panda::Joints>()), 1e-12);
        EXPECT_LT(distance(q.back(), p.back().get<panda::Joints>()), 1e-9);
      } else {
        ++pushes;
        EXPECT_EQ(seg.at("kind"), "pushes");
        EXPECT_LT(distance(q.front(), c.at("root_robot").get<panda::Joints>()), 1e-12);
        EXPECT_LE(seg.at("tool_deviation").at("max_mm").get<double>(), 1.0 + 1e-9);
      }
    }
    EXPECT_GT(pushes, 0);
    (void)transits;
  }
};

TEST_F(TrajectoryExport, EverySegmentOfEveryTaskPassesTheIndependentLimitCheck) {
  const Scene scenes[] = {testing::relocatingScene(), testing::graspingScene(), testing::sortingScene(),
                          testing::sortingGoalsScene()};
  for (const Scene& scene : scenes) {
    SCOPED_TRACE(scene.task.type);
    exportAndCheck(writeRun(scene, ExecutorKind::Simple, false, path(scene.task.type + ".json")));
  }
}

TEST_F(TrajectoryExport, TheFullExecutorsRunsPassToo) {
  exportAndCheck(writeRun(testing::relocatingScene(), ExecutorKind::Full, false, path("full.json")));
  exportAndCheck(writeRun(testing::sortingScene(), ExecutorKind::Full, false, path("full-sorting.json")));
}

// --smooth: the full executor follows the smoothed trajectories, reaches the goal, and its run's
// segments export and pass the check as well.
TEST_F(TrajectoryExport, TheSmoothedFullExecutorReachesTheGoal) {
  for (const Scene& scene : {testing::relocatingScene(), testing::sortingScene()}) {
    SCOPED_TRACE(scene.task.type);
    const std::string run = writeRun(scene, ExecutorKind::Full, true, path(scene.task.type + "-smooth.json"));
    const nlohmann::json j = nlohmann::json::parse(testing::readText(run));
    EXPECT_EQ(j.at("smooth"), true);
    EXPECT_EQ(j.at("outcome"), "goal") << j.at("message");
    EXPECT_EQ(j.at("success_true"), true);
    EXPECT_GT(j.at("num_actions").get<int>(), 0);
    exportAndCheck(run);
  }
}

// The checker is not blind: one sample moved by 1 mrad breaks it.
TEST_F(TrajectoryExport, TheCheckerFailsOnOneSampleShiftedByOneMilliradian) {
  const std::string run = writeRun(testing::relocatingScene(), ExecutorKind::Simple, false, path("run.json"));
  ASSERT_EQ(testing::kdrrf(fmt::format("trajectory '{}' -o traj", run), dir_.string()).exit_code, 0);
  const nlohmann::json index = nlohmann::json::parse(testing::readText(path("traj/index.json")));
  for (const auto& seg : index.at("segments")) {
    std::vector<Sample> q = positions(readCsv(path("traj/" + seg.at("file").get<std::string>())));
    ASSERT_EQ(limitViolation(q, 1000, 0.1), "");
    for (int j : {0, 6}) {
      std::vector<Sample> shifted = q;
      shifted[shifted.size() / 2][j] += 1e-3;
      EXPECT_NE(limitViolation(shifted, 1000, 0.1), "") << "joint " << j + 1;
    }
  }
}

TEST_F(TrajectoryExport, RefusesWhatItCannotReadNamingTheFieldAndWritesNothing) {
  const std::string run = writeRun(testing::relocatingScene(), ExecutorKind::Simple, false, path("run.json"));
  nlohmann::json j = nlohmann::json::parse(testing::readText(run));
  int pushing = -1;
  for (size_t i = 0; i < j["cycles"].size() && pushing < 0; ++i)
    if (j["cycles"][i]["executed_controls"].get<int>() > 0) pushing = static_cast<int>(i);
  ASSERT_GE(pushing, 0);
  nlohmann::json no_root = j;
  no_root["cycles"][pushing]["root_robot"] = nullptr;
  std::ofstream(path("no-root.json")) << no_root.dump();
  testing::CommandResult r = testing::kdrrf("trajectory no-root.json -o out", dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(fmt::format("cycle {} pushes", j["cycles"][pushing]["cycle"].get<int>())), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("root_robot"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("out/index.json")));

  nlohmann::json bad = j;
  bad["cycles"][pushing]["controls"][0] = {0.1, 0.0};
  std::ofstream(path("bad.json")) << bad.dump();
  r = testing::kdrrf("trajectory bad.json -o out", dir_.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find(fmt::format("bad.json: field 'cycles[{}].controls[0]': expected 3 numbers", pushing)),
            std::string::npos)
      << r.output;

  r = testing::kdrrf("trajectory run.json -o out --margin 1.5", dir_.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--margin"), std::string::npos) << r.output;
}

// The generator on its own: a transit stops at its path's corners and moves along its lines.
TEST(TimeParametrization, ATransitStopsAtEachCornerAndKeepsToItsLines) {
  const Scene scene = testing::relocatingScene();
  const World world(scene);
  const TrajectoryGenerator gen(ArmModel::of(world), scene.robot.push_height, TransitionParams{});
  const panda::Joints a = *scene.robot.initial_joints;
  panda::Joints b = a, c = a;
  b[0] += 0.4, b[3] += 0.2;
  c = b, c[1] -= 0.3, c[5] += 0.3;  // a right angle at b
  const SmoothSegment s = gen.transit({a, b, c});
  std::vector<Sample> q;
  for (const JointVector& x : s.trajectory.q) q.push_back(toJoints(x));
  EXPECT_EQ(limitViolation(q, 1000, 0.1), "");
  EXPECT_EQ(s.rests, 1);
  double nearest_b = 1;
  for (const Sample& x : q) {
    nearest_b = std::min(nearest_b, distance(x, b));
    // On segment a-b or on b-c: joints 2 and 6 stay at a's until b, then 1 and 4 stay at b's.
    const bool first_leg = std::abs(x[1] - a[1]) < 1e-9 && std::abs(x[5] - a[5]) < 1e-9;
    const bool second_leg = std::abs(x[0] - b[0]) < 1e-9 && std::abs(x[3] - b[3]) < 1e-9;
    ASSERT_TRUE(first_leg || second_leg);
  }
  EXPECT_LT(nearest_b, 1e-9);
  EXPECT_LT(distance(q.back(), c), 1e-12);
}

// Pushes keep the planned speed where the limits allow: one slow straight push takes its planned
// time plus the ramps, at its full speed in the middle.
TEST(TimeParametrization, APushKeepsItsPlannedSpeed) {
  const Scene scene = testing::relocatingScene();
  const World world(scene);
  const TrajectoryGenerator gen(ArmModel::of(world), scene.robot.push_height, TransitionParams{});
  const SmoothSegment s = gen.pushes(*scene.robot.initial_joints, {{0.05, 0, 0}}, 1.0);
  EXPECT_EQ(s.speed_scale, 1);
  EXPECT_GT(s.trajectory.duration(), 1.0);
  EXPECT_LT(s.trajectory.duration(), 1.2);
  // The tool's speed in the middle, from the DH kinematics: the planned 0.05 m/s.
  const size_t mid = s.trajectory.q.size() / 2;
  const Eigen::Vector3d p0 = panda::dhFlangePose(toJoints(s.trajectory.q[mid - 10])) * Eigen::Vector3d(0, 0, panda::kFlangeToTcp);
  const Eigen::Vector3d p1 = panda::dhFlangePose(toJoints(s.trajectory.q[mid + 10])) * Eigen::Vector3d(0, 0, panda::kFlangeToTcp);
  EXPECT_NEAR((p1 - p0).x() / 0.02, 0.05, 1e-3);
  EXPECT_NEAR((p1 - p0).y() / 0.02, 0.0, 1e-3);
  EXPECT_LT(s.deviation.max_mm, 0.1);
}

// A limit no speed can meet (a waypoint past joint 4's upper limit, as a hand-edited run file may
// hold) is refused naming the joint, the time and the value.
TEST(TimeParametrization, RefusesWhatTheLimitsForbidNamingJointTimeAndValue) {
  const Scene scene = testing::relocatingScene();
  const World world(scene);
  const TrajectoryGenerator gen(ArmModel::of(world), scene.robot.push_height, TransitionParams{});
  panda::Joints b = *scene.robot.initial_joints;
  b[3] = panda::kJointUpper[3] + 0.05;
  try {
    gen.transit({*scene.robot.initial_joints, b});
    FAIL() << "a transit past joint 4's limit was made";
  } catch (const TrajectoryError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("joint 4 position -0.0198 rad at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("exceeds its limit -0.0698 rad"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace kdrrf
