#include "kdrrf/planners/transit_planner.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "kdrrf/planners/tool_line.h"
#include "kdrrf/world/kinematics.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace kdrrf {
namespace {

// OMPL's samplers draw their seeds from a process-wide sequence, which depends on the order in
// which threads create them. This one takes its seed from us, so a query is reproducible.
class SeededJointSampler : public ob::RealVectorStateSampler {
 public:
  SeededJointSampler(const ob::StateSpace* space, std::uint_fast32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

}  // namespace

struct TransitPlanner::Ompl {
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  std::uint_fast32_t next_seed = 1;
};

TransitPlanner::TransitPlanner(const World& world, TransitParams params, std::uint64_t seed)
    : world_(world),
      params_(params),
      rng_(seed),
      data_(world.makeData()),
      free_(world),
      exit_(world, params_, rng_, data_.get(), free_),
      ompl_(std::make_unique<Ompl>()) {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl_->space = std::make_shared<ob::RealVectorStateSpace>(panda::kDof);
  ob::RealVectorBounds bounds(panda::kDof);
  for (int j = 0; j < panda::kDof; ++j) {
    bounds.setLow(j, panda::kJointLower[j]);
    bounds.setHigh(j, panda::kJointUpper[j]);
  }
  ompl_->space->setBounds(bounds);
  Ompl* o = ompl_.get();
  ompl_->space->setStateSamplerAllocator(
      [o](const ob::StateSpace* s) { return std::make_shared<SeededJointSampler>(s, o->next_seed); });
  ompl_->si = std::make_shared<ob::SpaceInformation>(ompl_->space);
  ompl_->si->setStateValidityChecker([this](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    panda::Joints q;
    for (int j = 0; j < panda::kDof; ++j) q[j] = v->values[j];
    return ompl_->space->satisfiesBounds(s) && isFree(q);
  });
  // OMPL's resolution is a fraction of the space's extent (its diameter).
  ompl_->si->setStateValidityCheckingResolution(params_.check_resolution / ompl_->space->getMaximumExtent());
  ompl_->si->setup();
}

TransitPlanner::~TransitPlanner() = default;

void TransitPlanner::setObstacles(const State& q) {
  world_.loadState(q, data_.get());
  free_.setObstacles(q);
  start_cached_ = false;
}

bool TransitPlanner::isFree(const panda::Joints& q) { return free_.isFree(q); }

bool TransitPlanner::segmentFree(const panda::Joints& a, const panda::Joints& b, double resolution) {
  return holdsAlong(a, b, resolution, [this](const panda::Joints& q) { return isFree(q); });
}

const JointPath& TransitPlanner::startOf(const panda::Joints& from) {
  if (start_cached_ && cached_from_ == from) return cached_start_;
  cached_from_ = from;
  start_cached_ = true;
  // The retreat draws from rng_ (IK restarts): once per start, so a cycle's later queries see the
  // same stream whatever the order of the earlier ones' outcomes.
  cached_start_ = exit_.startFrom(from);
  return cached_start_;
}

void TransitPlanner::adoptStart(const TransitPlanner& other) {
  start_cached_ = other.start_cached_;
  cached_from_ = other.cached_from_;
  cached_start_ = other.cached_start_;
}

std::optional<JointPath> TransitPlanner::plan(const panda::Joints& from, const panda::Joints& to,
                                              const std::function<bool()>& stop) {
  ++queries_;
  if (!isFree(to)) return std::nullopt;
  const JointPath& start = startOf(from);
  if (start.empty()) return std::nullopt;
  // The straight line is the common case between nearby roots: no tree needed.
  if (segmentFree(start.back(), to, params_.check_resolution)) return joined(start, {start.back(), to});
  auto rest = rrtConnect(start.back(), to, stop, false, 0);
  if (!rest) return std::nullopt;
  return joined(start, std::move(*rest));
}

std::optional<JointPath> TransitPlanner::refine(const panda::Joints& from, const JointPath& path,
                                                const std::function<bool()>& stop) {
  const JointPath& start = startOf(from);
  if (start.empty() || path.size() < start.size()) return std::nullopt;
  JointPath rest(path.begin() + static_cast<long>(start.size()) - 1, path.end());
  shortcut(rest, params_.shortcut_attempts);
  if (denselyFree(rest)) return joined(start, std::move(rest));
  auto again = rrtConnect(start.back(), path.back(), stop, true, params_.shortcut_attempts);
  if (!again) return std::nullopt;
  return joined(start, std::move(*again));
}

bool TransitPlanner::denselyFree(const JointPath& path) {
  for (size_t k = 1; k < path.size(); ++k)
    if (!segmentFree(path[k - 1], path[k], params_.final_check_resolution)) return false;
  return true;
}

std::optional<JointPath> TransitPlanner::rrtConnect(const panda::Joints& from, const panda::Joints& to,
                                                    const std::function<bool()>& stop, bool dense, int attempts) {
  ompl_->next_seed = static_cast<std::uint_fast32_t>(rng_() & 0xffffffffu);
  auto pdef = std::make_shared<ob::ProblemDefinition>(ompl_->si);
  ob::ScopedState<ob::RealVectorStateSpace> start(ompl_->space), goal(ompl_->space);
  for (int j = 0; j < panda::kDof; ++j) start[j] = from[j], goal[j] = to[j];
  pdef->setStartAndGoalStates(start, goal);
  auto rrt = std::make_shared<og::RRTConnect>(ompl_->si);
  rrt->setProblemDefinition(pdef);
  rrt->setup();
  // The iteration bound ends a query, so that its answer does not depend on the machine's speed;
  // only the planning budget (or a cancel) may end it sooner.
  long iterations = 0;
  const ob::PlannerTerminationCondition ptc(
      [&] { return ++iterations > params_.transit_iterations || (stop && stop()); });
  const ob::PlannerStatus status = rrt->solve(ptc);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;

  auto* found = pdef->getSolutionPath()->as<og::PathGeometric>();
  JointPath path;
  for (const ob::State* s : found->getStates()) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    panda::Joints q;
    for (int j = 0; j < panda::kDof; ++j) q[j] = v->values[j];
    path.push_back(q);
  }
  path.front() = from;
  path.back() = to;
  if (!dense) return path;
  shortcut(path, attempts);
  // Dense re-check at the final resolution: RRT-Connect checked only at the planning resolution.
  if (!denselyFree(path)) return std::nullopt;
  return path;
}

// The natural transit of a pushing arm: up clear of the objects, across, down to the root. Each
// waypoint is an IK solution seeded by the one before, so the arm moves continuously. The descent
// is solved upwards from the root's own joints, since the root's IK may have chosen another arm
// posture (elbow, wrist) than the one the lift continues; where the move across arrives in another
// posture than the descent starts from, a straight joint-space move at the top joins the two. The
// path is then checked like any other.
std::optional<JointPath> TransitPlanner::liftMoveDescend(const panda::Joints& from, const panda::Joints& to,
                                                         double lift) {
  setArm(world_, data_.get(), from);
  const TcpPose a = tcpPose(world_, data_.get());
  setArm(world_, data_.get(), to);
  const TcpPose b = tcpPose(world_, data_.get());
  const double top = std::max(a.position.z(), b.position.z()) + lift;
  const auto steps = [this](double distance) {
    return std::max(1, static_cast<int>(std::ceil(distance / params_.waypoint_spacing)));
  };
  const Pose2 above_a{a.position.x(), a.position.y(), a.yaw()}, above_b{b.position.x(), b.position.y(), b.yaw()};
  JointPath path{from}, descent{to};
  if (!appendToolLine(path, above_a, top, steps(top - a.position.z()))) return std::nullopt;
  if (!appendToolLine(descent, above_b, top, steps(top - b.position.z()))) return std::nullopt;
  const double across = std::hypot(b.position.x() - a.position.x(), b.position.y() - a.position.y());
  JointPath moved = path;
  if (appendToolLine(moved, above_b, top, steps(across)) && jointDistance(moved.back(), descent.back()) <= kMaxWaypointJump) {
    moved.pop_back();  // the descent's top waypoint stands for it
    path = std::move(moved);
  }
  path.insert(path.end(), descent.rbegin(), descent.rend());
  if (!denselyFree(path)) return std::nullopt;
  return path;
}

bool TransitPlanner::appendToolLine(JointPath& path, const Pose2& target, double height, int steps) {
  return kdrrf::appendToolLine(world_, data_.get(), rng_, params_.transit_line_refinement, path, target, height, steps);
}

std::optional<JointPath> TransitPlanner::pathTo(const panda::Joints& from, const panda::Joints& to, bool natural,
                                                const std::function<bool()>& stop, double* lift_m, std::string* why) {
  if (lift_m) *lift_m = 0;
  std::optional<JointPath> path;
  if (natural) path = executedPath(from, to, stop, lift_m);
  if (path) return path;
  if (lift_m) *lift_m = 0;
  if (const std::optional<JointPath> witness = plan(from, to, stop)) path = refine(from, *witness, stop);
  if (!path && why) {
    // In the order plan() tests them; startOf is cached by then, so asking draws nothing from the
    // random stream.
    if (!isFree(to))
      *why = "the configuration to move to touches an object, an obstacle or the table";
    else if (startOf(from).empty())
      *why = "the arm cannot leave the contact it is in (no back-off, no retreat)";
    else
      *why = "no free path found before the budget or the iteration limit";
  }
  return path;
}

panda::Joints TransitPlanner::freeOrRaised(const panda::Joints& at) {
  if (isFree(at)) return at;
  for (const double height : {params_.transit_lift, 2 * params_.transit_lift})
    if (const std::optional<panda::Joints> raised = exit_.raisedFree(at, height)) return *raised;
  return at;
}

std::optional<JointPath> TransitPlanner::executedPath(const panda::Joints& from, const panda::Joints& to,
                                                      const std::function<bool()>& stop, double* lift_m) {
  if (lift_m) *lift_m = 0;
  if (!isFree(to)) return std::nullopt;
  const JointPath& start = startOf(from);
  if (start.empty()) return std::nullopt;
  std::optional<JointPath> rest;
  if (params_.lift_move_descend) {
    for (const double lift : {params_.transit_lift, 2 * params_.transit_lift}) {
      if ((rest = liftMoveDescend(start.back(), to, lift))) {
        if (lift_m) *lift_m = lift;
        break;
      }
    }
  }
  if (!rest && segmentFree(start.back(), to, params_.final_check_resolution)) rest = JointPath{start.back(), to};
  if (!rest) rest = rrtConnect(start.back(), to, stop, true, params_.executed_shortcut_attempts);
  if (!rest) return std::nullopt;
  return joined(start, std::move(*rest));
}

// Random shortcutting with our own generator (OMPL's PathSimplifier seeds itself globally).
void TransitPlanner::shortcut(JointPath& path, int attempts) {
  for (int attempt = 0; attempt < attempts && path.size() > 2; ++attempt) {
    const int n = static_cast<int>(path.size());
    int a = uniformIndex(rng_, n), b = uniformIndex(rng_, n);
    if (a > b) std::swap(a, b);
    if (b - a < 2) continue;
    if (segmentFree(path[a], path[b], params_.check_resolution)) path.erase(path.begin() + a + 1, path.begin() + b);
  }
}

}  // namespace kdrrf