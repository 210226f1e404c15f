#include "kdrrf/planners/planner_parameters.h"

#include <functional>
#include <type_traits>
#include <utility>

#include <fmt/format.h>

namespace kdrrf {

const char* ParamSource::kindName(Kind kind) {
  switch (kind) {
    case Kind::Paper: return "paper";
    case Kind::DhrrtPaper: return "dhRRT paper";
    case Kind::Ours: return "ours";
    case Kind::Engine: return "engine";
  }
  return "unknown";
}

namespace {

// The ForestSettings member a parameter sets, as a reference from the settings (const or not).
#define KDRRF_MEMBER(path) [](auto& s) -> auto& { return s.path; }

enum class Kind { Real, Int, Bool, Choice };

// How a parameter reads and writes its member: numbers, booleans and choices (the enum's
// underlying value indexes `words`) all pass through a double.
struct Binding {
  Kind kind = Kind::Real;
  double lo = 0, hi = 0;
  std::vector<std::string> words;
  std::function<double(const ForestSettings&)> get;
  std::function<void(ForestSettings&, double)> set;
};

template <class Member>
Binding bindMember(Member member) {
  Binding b;
  b.get = [member](const ForestSettings& s) { return static_cast<double>(member(s)); };
  b.set = [member](ForestSettings& s, double v) {
    using T = std::remove_reference_t<decltype(member(s))>;
    member(s) = static_cast<T>(v);
  };
  return b;
}

// A number in [lo, hi]: a real for a double member, an integer for an integral one.
template <class Member>
Binding number(Member member, double lo, double hi) {
  using T = std::remove_cvref_t<decltype(member(std::declval<ForestSettings&>()))>;
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  Binding b = bindMember(member);
  b.kind = std::is_floating_point_v<T> ? Kind::Real : Kind::Int;
  b.lo = lo, b.hi = hi;
  return b;
}

template <class Member>
Binding flag(Member member) {
  using T = std::remove_cvref_t<decltype(member(std::declval<ForestSettings&>()))>;
  static_assert(std::is_same_v<T, bool>);
  Binding b = bindMember(member);
  b.kind = Kind::Bool;
  return b;
}

// One of `words`, in the order of the enum's values.
template <class Member>
Binding choice(Member member, std::vector<std::string> words) {
  using T = std::remove_cvref_t<decltype(member(std::declval<ForestSettings&>()))>;
  static_assert(std::is_enum_v<T>);
  Binding b;
  b.kind = Kind::Choice;
  b.words = std::move(words);
  b.get = [member](const ForestSettings& s) { return static_cast<double>(static_cast<int>(member(s))); };
  b.set = [member](ForestSettings& s, double v) { member(s) = static_cast<T>(static_cast<int>(v)); };
  return b;
}

struct Declaration {
  PlannerParameter info;
  Binding binding;
};

// Where the papers leave a value or a choice open (docs/planners.md, "Values the papers leave open").
const char* const kOpen = "the paper gives no value (docs/planners.md, Values the papers leave open)";
const char* const kSampleState = "Alg. 3 leaves SampleState open: plain kinodynamic RRT, no heuristic in q_rand";

// The table is built on first use (no static initialisation order to rely on).
const std::vector<Declaration>& declarations() {
  static const std::vector<Declaration> table = {
      // Forest shape and horizon (Alg. 1, 2, 4).
      {{"trees", "", "N_tree: trees in the forest, the current state's included", ours(kOpen)},
       number(KDRRF_MEMBER(trees), 1, 1000)},
      {{"transit", "", "spawn roots away from the current state, reached by transit motions",
        fromPaper("Alg. 1, lines 7-8: FollowRobotPath, then ExecuteControls")},
       flag(KDRRF_MEMBER(transit))},
      {{"horizon", "", "dynamic: a cycle ends at progress p or S_max nodes; goal: only at the goal",
        fromPaper("Alg. 4: progress p or S_max")},
       choice(KDRRF_MEMBER(horizon), {"dynamic", "goal"})},
      {{"replan", "", "observe and replan after executing (false: open loop)",
        fromPaper("Alg. 1, lines 8-13: observe the real state, spawn a new forest")},
       flag(KDRRF_MEMBER(replan))},
      {{"progress", "", "p: heuristic decrease that ends a cycle, in the heuristic's units", ours(kOpen)},
       number(KDRRF_MEMBER(progress), 0.0, 1e6)},
      {{"no_transit_progress", "", "share of p that ends a cycle at a node of the tree that needs no transit",
        fromPaper("Alg. 4, line 3: one threshold p for every tree (1)")},
       number(KDRRF_MEMBER(no_transit_progress), 0.01, 1.0)},
      {{"max_forest_size", "nodes", "S_max: forest size that ends a cycle (dynamic horizon)", ours(kOpen)},
       number(KDRRF_MEMBER(max_forest_size), 2, 10000000)},
      // Controls (Alg. 3) and Gamma.
      {{"controls", "", "C: controls sampled per expansion", ours(kOpen)}, number(KDRRF_MEMBER(controls), 1, 1000)},
      {{"steered_controls", "", "of the C controls, how many steer the tool straight at q_rand's tool",
        fromPaper("Alg. 3, line 4: every control is sampled")},
       number(KDRRF_MEMBER(steered_controls), 0, 1000)},
      {{"control_duration", "s", "duration of one control (a multiple of the timestep)",
        fromDhrrtPaper("0.2 s pushes")},
       number(KDRRF_MEMBER(control_duration), 1e-3, 10.0)},
      {{"max_linear_speed", "m/s", "bound on |vx| and |vy|", fromPaper("Sec. VI: [-0.2, 0.2] m/s in simulation")},
       number(KDRRF_MEMBER(gamma.max_linear_speed), 1e-3, 1.0)},
      {{"max_angular_speed", "rad/s", "bound on |omega|", fromPaper("Sec. VI: [-1, 1] rad/s")},
       number(KDRRF_MEMBER(gamma.max_angular_speed), 1e-3, 10.0)},
      {{"min_manipulability", "", "the Jacobian projection fails below this sqrt(det(J J^T))",
        ours("Alg. 3, line 9 lets the projection fail (u* = Null); the threshold is ours")},
       number(KDRRF_MEMBER(gamma.min_manipulability), 0.0, 1.0)},
      {{"joint_limit_margin", "rad", "a push that brings a joint this near its limit is outside Q_valid (0: off)",
        fromPaper("Sec. III-A: a valid state is within its bounds (0)")},
       number(KDRRF_MEMBER(gamma.joint_limit_margin), 0.0, 0.2)},
      {{"max_penetration", "m", "a step whose contact involving an object penetrates deeper is outside Q_valid (0: off)",
        fromPaper("Sec. III-A: contacts between objects, obstacles and the robot are allowed (0)")},
       number(KDRRF_MEMBER(gamma.max_penetration), 0.0, 0.1)},
      {{"freeze_unreachable", "", "a rollout freezes the objects it cannot reach (the same outcome, checked every step)",
        fromEngine("the cost of simulating Gamma, not what it computes")},
       flag(KDRRF_MEMBER(gamma.freeze_unreachable))},
      {{"freeze_reach_margin", "m", "how far beyond the tool's sweep an object is kept live in a rollout",
        fromEngine("the cost of simulating Gamma, not what it computes")},
       number(KDRRF_MEMBER(gamma.freeze_reach_margin), 0.0, 1.0)},
      {{"freeze_chain", "", "share of its remaining travel a pushed object is predicted to pass on to the next (0: none)",
        fromEngine("the cost of simulating Gamma, not what it computes")},
       number(KDRRF_MEMBER(gamma.freeze_chain), 0.0, 1.0)},
      {{"expand_ahead", "", "with threads > 1, the next expansion's rollouts start before this one ends (the same expansions)",
        fromEngine("how the threads share the work, not what is computed")},
       flag(KDRRF_MEMBER(expand_ahead))},
      // Roots (Alg. 2, Sec. IV-A).
      {{"root_selection", "", "which object a root is sampled near: uniform P(i) = 1/N or task-oriented",
        fromPaper("Sec. IV-A: task-oriented root sampling")},
       choice(KDRRF_MEMBER(roots.root_selection), {"uniform", "task"})},
      {{"stretch", "", "f of task-oriented selection: e^x or x^k",
        fromPaper("Sec. IV-A: f = e^x avoids zero probability")},
       choice(KDRRF_MEMBER(roots.stretch), {"exp", "power"})},
      {{"stretch_power", "", "k of the power stretch", ours(kOpen)},
       number(KDRRF_MEMBER(roots.stretch_power), 0.0, 100.0)},
      {{"root_min_distance", "m", "nearest a sampled root's tool is to its object",
        ours("Sec. IV-A: near the object \"to some ranged distance\"; the range is ours")},
       number(KDRRF_MEMBER(roots.root_min_distance), 0.0, 1.0)},
      {{"root_max_distance", "m", "farthest a sampled root's tool is from its object",
        ours("Sec. IV-A: near the object \"to some ranged distance\"; the range is ours")},
       number(KDRRF_MEMBER(roots.root_max_distance), 0.0, 1.0)},
      {{"root_bearing", "", "where around its object a root's tool is: uniform, or behind it along +grad h",
        fromPaper("Sec. IV-A: a pose near the object, no bearing given (uniform)")},
       choice(KDRRF_MEMBER(roots.root_bearing), {"uniform", "behind"})},
      {{"root_yaw", "", "which of a root's two equivalent yaws: nearest the tool's, or the least wrist turn",
        fromPaper("Sec. IV-A: the root's pose is sampled, its yaw included, and solved by IK (tool)")},
       choice(KDRRF_MEMBER(roots.root_yaw), {"tool", "wrist"})},
      {{"root_attempts", "", "samples tried per root before giving up on it",
        ours("Alg. 2, lines 4-9 try until a root is found; the bound is ours")},
       number(KDRRF_MEMBER(root_attempts), 1, 100000)},
      {{"ik_restarts", "", "random restarts of the IK solver per root sample",
        fromEngine("Sec. IV-A solves roots by IK and leaves the solver open")},
       number(KDRRF_MEMBER(ik_restarts), 0, 1000)},
      {{"root_joint_margin", "rad", "how far inside every joint limit a sampled root's arm must be",
        fromEngine("the IK solver's own margin")},
       number(KDRRF_MEMBER(root_joint_margin), 1e-3, 1.0)},
      // Transit motions (Alg. 2 ExistsPath, Alg. 4 GeneratePath, Alg. 1 FollowRobotPath).
      {{"transit_iterations", "", "RRT-Connect iterations per ExistsPath query",
        fromEngine("Sec. IV-A checks ExistsPath with RRT-Connect and gives no limit")},
       number(KDRRF_MEMBER(transit_paths.transit_iterations), 1, 10000000)},
      {{"transit_execution", "", "the executed transit: natural (lift, move across, descend) or planned (as found)",
        fromEngine("Alg. 4 GeneratePath: any path in Q^R_free")},
       choice(KDRRF_MEMBER(transit_execution), {"natural", "planned"})},
      {{"transit_lift", "m", "how high above the push height a natural transit moves across",
        fromEngine("the executed path's shape")},
       number(KDRRF_MEMBER(transit_paths.transit_lift), 0.0, 1.0)},
      {{"transit_clearance", "m",
        "how clear of objects a transit starts (backing off) and a root ends (else rejected); 0: only free",
        fromPaper("Alg. 2, line 7: a root is valid in Q^R_free (0)")},
       number(KDRRF_MEMBER(transit_paths.transit_clearance), 0.0, 0.03)},
      {{"transit_separation", "m", "how far a transit that starts touching objects first moves out of the contacts",
        fromEngine("leaving a contact before a transit")},
       number(KDRRF_MEMBER(transit_paths.transit_separation), 0.0, 0.01)},
      {{"transit_separation_axis", "", "which way the separation moves: the normals' sum, or the widest opening",
        fromEngine("leaving a contact before a transit")},
       choice(KDRRF_MEMBER(transit_paths.transit_separation_axis), {"sum", "widest"})},
      {{"transit_contact_margin", "m", "objects this near the arm at a transit's start count as touching it",
        fromEngine("leaving a contact before a transit, with the executor's objects not quite where modelled")},
       number(KDRRF_MEMBER(transit_paths.transit_contact_margin), 0.0, 0.01)},
      {{"transit_line_refinement", "", "times a transit's straight tool line may halve a step whose IK jumps",
        fromEngine("the executed path's shape")},
       number(KDRRF_MEMBER(transit_paths.transit_line_refinement), 0, 8)},
      {{"transit_upright_recovery", "", "a transit start left tilted may first move the tool upright",
        fromEngine("leaving a contact before a transit")},
       flag(KDRRF_MEMBER(transit_paths.transit_upright_recovery))},
      // SampleState and Distance of Alg. 3.
      {{"object_sample_radius", "m", "how far q_rand moves its chosen object", ours(kOpen)},
       number(KDRRF_MEMBER(object_sample_radius), 0.0, 2.0)},
      {{"rand_object_selection", "", "which object q_rand moves: uniform, or by the roots' task-oriented P(i)",
        ours(kSampleState)},
       choice(KDRRF_MEMBER(rand_object_selection), {"uniform", "task"})},
      {{"descent_bias", "", "probability that q_rand moves its object along -grad h", ours(kSampleState)},
       number(KDRRF_MEMBER(descent_bias), 0.0, 1.0)},
      {{"tool_near_object", "", "probability that q_rand's tool is near its object", ours(kOpen)},
       number(KDRRF_MEMBER(tool_near_object), 0.0, 1.0)},
      {{"yaw_weight", "m/rad", "weight of the tool yaw in the state distance",
        ours("Alg. 3 leaves Distance open (planners/state_metric.h)")},
       number(KDRRF_MEMBER(metric.yaw_weight), 0.0, 10.0)},
      {{"object_weight", "", "weight of object positions in the state distance",
        ours("Alg. 3 leaves Distance open (planners/state_metric.h)")},
       number(KDRRF_MEMBER(metric.object_weight), 0.0, 100.0)},
      {{"contact_penalty", "", "metric units added per concurrent object contact pair of an expansion's edge",
        fromPaper("Sec. VII names contact-aware edges as future work (0: off)")},
       number(KDRRF_MEMBER(contact_penalty), 0.0, 1000.0)},
      {{"forest_limit_node", "", "at S_max without progress, the branch ends at the best leaf or the best node",
        fromPaper("Alg. 4, line 8: the leaf with the best heuristic")},
       choice(KDRRF_MEMBER(forest_limit_node), {"leaf", "best"})},
      {{"record_forest", "", "keep a per-cycle forest snapshot (node positions, edges) for pictures",
        fromEngine("what a run records, not what it plans")},
       flag(KDRRF_MEMBER(record_forest))},
  };
  return table;
}

#undef KDRRF_MEMBER

}  // namespace

const std::vector<PlannerParameter>& plannerParameters() {
  static const std::vector<PlannerParameter> infos = [] {
    std::vector<PlannerParameter> out;
    for (const Declaration& d : declarations()) out.push_back(d.info);
    return out;
  }();
  return infos;
}

ParamSet forestPlannerParams() {
  const ForestSettings defaults{};
  ParamSet p;
  for (const auto& [info, b] : declarations()) {
    const double value = b.get(defaults);
    switch (b.kind) {
      case Kind::Real: p.declareReal(info.name, value, b.lo, b.hi, info.help, info.unit); break;
      case Kind::Int:
        p.declareInt(info.name, static_cast<long>(value), static_cast<long>(b.lo), static_cast<long>(b.hi), info.help,
                     info.unit);
        break;
      case Kind::Bool: p.declareBool(info.name, value != 0, info.help); break;
      case Kind::Choice: p.declareChoice(info.name, b.words.at(static_cast<size_t>(value)), b.words, info.help); break;
    }
  }
  return p;
}

ParamSet paramsOf(const ForestSettings& settings) {
  ParamSet p = forestPlannerParams();
  for (const auto& [info, b] : declarations()) {
    const double value = b.get(settings);
    switch (b.kind) {
      case Kind::Real: p.set(info.name, fmt::format("{}", value)); break;
      case Kind::Int: p.set(info.name, fmt::format("{}", static_cast<long>(value))); break;
      case Kind::Bool: p.set(info.name, value != 0 ? "true" : "false"); break;
      case Kind::Choice: p.set(info.name, b.words.at(static_cast<size_t>(value))); break;
    }
  }
  return p;
}

ForestSettings ForestSettings::from(const ParamSet& p) {
  ForestSettings s;
  for (const auto& [info, b] : declarations()) {
    const std::string& name = info.name;
    switch (b.kind) {
      case Kind::Real: b.set(s, p.real(name)); break;
      case Kind::Int: b.set(s, static_cast<double>(p.integer(name))); break;
      case Kind::Bool: b.set(s, p.boolean(name) ? 1.0 : 0.0); break;
      case Kind::Choice: {
        const std::string& word = p.choice(name);
        size_t index = 0;
        while (index < b.words.size() && b.words[index] != word) ++index;
        b.set(s, static_cast<double>(index));
        break;
      }
    }
  }
  if (s.roots.root_min_distance > s.roots.root_max_distance)
    throw ParamError("parameter 'root_min_distance' must not exceed 'root_max_distance'");
  if (s.horizon == Horizon::Dynamic && s.max_forest_size <= s.trees)
    throw ParamError("parameter 'max_forest_size' must exceed 'trees'");
  return s;
}

bool ForestSettings::readsGradient() const {
  const bool roots_read = transit && trees > 1 &&
                          (roots.root_selection == ObjectSelection::Task || roots.root_bearing == RootBearing::Behind);
  return roots_read || rand_object_selection == ObjectSelection::Task || descent_bias > 0;
}

}  // namespace kdrrf
