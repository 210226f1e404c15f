// A run file ("kdrrf-run/1", written by execution/run_json.cpp) read back for drawing and for the
// trajectory export: only the fields those use, each checked, so that a broken file names the field that is wrong
// ("run.json: field 'trajectory[3].tcp': expected 4 numbers") instead of drawing nonsense.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/scene.h"

namespace kdrrf::viz {

// A run file that cannot be read, or a field of it that is missing or malformed.
class RunFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One recorded instant of the executed trajectory.
struct RunFrame {
  enum class Phase { Start, Transit, Rearrange };
  double time = 0;
  Phase phase = Phase::Start;
  int cycle = 0;
  int action = 0;
  panda::Joints robot{};        // arm joint angles (rad), joint1 to joint7
  std::array<double, 4> tcp{};  // x, y, z, yaw of the tool centre point
  std::vector<Pose2> objects;   // one per scene object
  // [x, y, z, qw, qx, qy, qz] per scene object, from the full-physics executor; empty otherwise.
  std::vector<std::array<double, 7>> objects_3d;
};

// The forest of one planning cycle: each node's tool position, its parent (-1 at a root) and tree,
// and the branch that was executed (node indices from its root on; empty when none was chosen).
struct ForestSnapshot {
  std::vector<Eigen::Vector2d> node_xy;
  std::vector<int> parent;
  std::vector<int> tree;
  std::vector<int> chosen_branch;
};

struct RunCycle {
  int cycle = 0;
  double planning_time_s = 0;
  bool planned = false;
  std::string reason;
  int tree = -1;
  int num_controls = 0;
  bool transit = false;
  double heuristic_start = 0;     // on the state the cycle planned from; NaN when the file holds null
  double heuristic_observed = 0;  // on the state observed after its execution; NaN as above
  std::optional<ForestSnapshot> forest;  // present when the run recorded forests
  // What was executed (has_execution: the file holds executed_controls): the transit's joint waypoints
  // (empty without one), the controls [vx, vy, omega] with the time each was applied for, how many
  // of them were executed, and the arm where they start (absent for an arm move, or in a file
  // written before the field).
  bool has_execution = false;
  std::vector<panda::Joints> transit_path;
  std::vector<std::array<double, 3>> controls;
  double control_duration = 0;
  int executed_controls = 0;
  std::optional<panda::Joints> root_robot;
};

// One observation of a run perceived by camera (the run file's perception.observations[k]).
struct RunObservation {
  int cycle = -1;  // the cycle whose execution it followed; -1: the first observation
  double time = 0;
  panda::Joints robot{};
  std::vector<bool> detected;
  std::vector<Pose2> observed, truth;
};

// The run file's "perception" block, present for --perception camera.
struct RunPerception {
  CameraSpec camera;
  std::vector<std::array<double, 3>> object_sizes;  // in the executor's world
  std::vector<RunObservation> observations;
};

struct RunFile {
  std::string source;  // the file name errors were reported against
  bool success = false;
  std::string outcome, planner, task, scene_name;
  std::string executor = "simple";  // "simple" when the file predates the field
  int reflex_stops = 0;
  Scene scene;         // parsed from scene_yaml
  std::uint64_t seed = 0;
  double budget_s = 0, planning_time_s = 0, execution_time_s = 0;
  int num_actions = 0, num_transit_motions = 0;
  double transit_path_m = 0, rearrange_path_m = 0;  // ee_path_length_m
  double heuristic_start = 0, heuristic_final = 0;  // NaN when the file holds null
  std::vector<Pose2> final_objects;                 // final_state.objects
  std::vector<RunCycle> cycles;
  std::vector<RunFrame> trajectory;
  std::optional<RunPerception> perception;
  // The planner's parameters as `name=value` assignments (ParamSet::setAssignment takes them).
  std::vector<std::string> params;
};

// Parses the text of a run file; `source_name` starts every error message. Throws RunFileError.
RunFile parseRunFile(const std::string& json_text, const std::string& source_name);
// Reads and parses the file at `path` (errors are reported against the path as given).
RunFile readRunFile(const std::string& path);

}  // namespace kdrrf::viz
