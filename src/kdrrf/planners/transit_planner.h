// Transit motions in Q^R_free (paper Sec. III): collision-free joint-space paths for the arm with
// every object where the current state has it, found with OMPL's RRT-Connect. In transit the arm
// touches nothing: not the table, obstacles, objects, nor itself.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/random.h"
#include "kdrrf/planners/contact_exit.h"
#include "kdrrf/planners/joint_path.h"
#include "kdrrf/planners/transit_params.h"
#include "kdrrf/world/free_space_check.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

class TransitPlanner {
 public:
  // The planner owns its scratch mjData: use one per thread.
  TransitPlanner(const World& world, TransitParams params, std::uint64_t seed);
  ~TransitPlanner();
  TransitPlanner(const TransitPlanner&) = delete;
  TransitPlanner& operator=(const TransitPlanner&) = delete;

  // Fixes the objects' poses that transit must avoid (the arm's joints in q are ignored).
  void setObstacles(const State& q);
  // Whether the arm at joints q touches nothing, with the objects set by setObstacles.
  bool isFree(const panda::Joints& q);
  // ContactExit::isClear: where a transit may start without backing off, and where a root may be.
  bool isClear(const panda::Joints& q) { return exit_.isClear(q); }
  // Whether the straight joint-space segment a -> b is free, checked every `resolution` rad, in
  // bisection order (ends, middle, quarters, ...) so that a blocked segment fails early.
  bool segmentFree(const panda::Joints& a, const panda::Joints& b, double resolution);
  // ExistsPath(q_a, q_b) of Alg. 2: a witness path, checked at check_resolution only (RRT-Connect's
  // own resolution; the straight line likewise), or nullopt when none was found within the limits
  // or `to` is not free. It answers whether a root is reachable; only the chosen tree's path is
  // worth the dense re-check and the shortcuts (refine, executedPath), so the forest's other roots
  // do not pay for them. A `from` that touches objects (as after a push) starts by backing off from
  // them (or, where it cannot, a straight-up retreat); every other point of the path touches
  // nothing. The start's check and its retreat are computed once per setObstacles and start, not
  // once per query. A query ends after transit_iterations RRT-Connect iterations, or early when `stop`
  // (the planning budget, a cancel) fires: never on a clock of its own, so that its answer does not
  // depend on the machine's load.
  std::optional<JointPath> plan(const panda::Joints& from, const panda::Joints& to,
                                const std::function<bool()>& stop = {});
  // The witness `path` that plan(from, ...) returned, made fit to execute: shortcut
  // (shortcut_attempts) and re-checked every final_check_resolution rad. Where the dense check
  // finds a contact the coarse one stepped over, a new RRT-Connect path to the same end, densely
  // checked; nullopt when that fails too.
  std::optional<JointPath> refine(const panda::Joints& from, const JointPath& path,
                                  const std::function<bool()>& stop = {});

  // The path the arm executes to reach `to` (computed for the chosen tree only, so it may cost more
  // than plan()): the lift-move-descend primitive when it is free, else an RRT-Connect path with
  // executed_shortcut_attempts shortcuts. Same start as plan() (the back-off or retreat).
  // `lift_m` receives the primitive's lift height, 0 for an RRT-Connect path.
  std::optional<JointPath> executedPath(const panda::Joints& from, const panda::Joints& to,
                                        const std::function<bool()>& stop, double* lift_m = nullptr);

  // The path the arm executes from `from` to `to` outside a forest (an arm move of the closed
  // loop): executedPath when `natural`, else, or where that finds none, an RRT-Connect path,
  // refined; nullopt when none is found before `stop`. `lift_m` receives the lift of a
  // lift-move-descend path, 0 for any other; where none is found, `why` (if given) the reason: `to`
  // touches something, the arm cannot leave the contact it starts in, or no path was found.
  std::optional<JointPath> pathTo(const panda::Joints& from, const panda::Joints& to, bool natural,
                                  const std::function<bool()>& stop, double* lift_m = nullptr,
                                  std::string* why = nullptr);
  // `at` when it is free; else the same configuration with the tool transit_lift, then twice that,
  // straight above (raisedFree) when that is free; else `at`.
  panda::Joints freeOrRaised(const panda::Joints& at);
  // The start as a path's first waypoints: {from} when it is free, {from, backed off or lifted}
  // after a push, empty when neither works. Cached for the current obstacles.
  const JointPath& startOf(const panda::Joints& from);
  // Takes `other`'s cached start (from the same obstacles), so that planners on other threads
  // answer queries from the same start without computing it again.
  void adoptStart(const TransitPlanner& other);
  // Restarts the planner's random stream (the OMPL seeds, shortcuts, IK restarts): a query's answer
  // then depends only on the seed, the obstacles and the start, not on earlier queries.
  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }

  // The moves out of a contact that start this planner's paths (startOf), for the closed loop's
  // recoveries (a static contact, a raised look): the same obstacles and random stream.
  ContactExit& contactExit() { return exit_; }
  const TransitParams& params() const { return params_; }
  long queries() const { return queries_; }
  long collisionChecks() const { return free_.checks(); }
  long fullCollisionChecks() const { return free_.fullChecks(); }

 private:
  struct Ompl;
  void shortcut(JointPath& path, int attempts);
  bool appendToolLine(JointPath& path, const Pose2& target, double height, int steps);
  std::optional<JointPath> liftMoveDescend(const panda::Joints& from, const panda::Joints& to, double lift);
  // RRT-Connect between two free configurations; with `dense`, shortcut `attempts` times and
  // re-checked at final_check_resolution, else RRT-Connect's path as it is (checked at
  // check_resolution).
  std::optional<JointPath> rrtConnect(const panda::Joints& from, const panda::Joints& to,
                                      const std::function<bool()>& stop, bool dense, int attempts);
  // Whether every segment of `path` is free at final_check_resolution.
  bool denselyFree(const JointPath& path);
  const World& world_;
  TransitParams params_;
  Rng rng_;
  MjDataPtr data_;  // for the retreat's IK
  FreeSpaceCheck free_;
  ContactExit exit_;
  std::unique_ptr<Ompl> ompl_;
  long queries_ = 0;
  bool start_cached_ = false;
  panda::Joints cached_from_{};
  JointPath cached_start_;
};

}  // namespace kdrrf
