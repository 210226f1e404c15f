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
#include "kdrrf/world/free_space_check.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

using JointPath = std::vector<panda::Joints>;  // waypoints, linear interpolation between them

// Which way a transit start that touches objects separates from them (transit_separation).
enum class SeparationAxis {
  Sum,     // the unit sum of the contact normals
  Widest,  // the direction that opens the least-opened contact fastest (widestOpening)
};

// The members of the planner's parameters named transit_* are declared in
// planners/planner_parameters.cpp, and their initialisers here are those parameters' defaults; the
// other members are fixed settings of the transit planner.
struct TransitParams {
  long transit_iterations = 2000;      // RRT-Connect iterations per ExistsPath query
  double check_resolution = 0.02;      // rad (joint-space L2) between checked states while planning
  double final_check_resolution = 0.005;  // rad, dense re-check of the returned path
  int shortcut_attempts = 40;          // random shortcuts tried on a found path
  double retreat_height = 0.08;        // m, straight-up retreat when backing off is impossible
  double backoff_step = 0.005;         // m, increments of the horizontal back-off from touched objects
  double backoff_max = 0.03;           // m, the farthest the tool backs off before lifting
  // m: a transit start backs off (within backoff_max) until no object is this close beside the
  // arm (nearObjects), a free start this close to one too; where one is also this close under the
  // palm, the back-off rises at 45 degrees. Where that cannot be had, it ends where the arm first
  // touches nothing. A root this close to an object is rejected (isClear). The executor's objects
  // are not quite where the planner sees them, so a hand the model sees just clear may still drag
  // them (ours). 0: back off only from contact, until free; roots free as the paper's Q^R_free.
  double transit_clearance = 0;
  // m, 0 = off: a start that touches objects first moves this far straight out of every contact
  // (separate()), then backs off as above: fingers that slide along the face they touch faster
  // than they open it drag the box.
  double transit_separation = 0.002;
  // Sum: taken only where it is within 45 degrees of each normal, with straight up where an object
  // is within transit_clearance under the palm. Widest: within 45 degrees of every contact (each
  // opens at least as fast as it slips), coming within half its gap of no untouched object, at
  // transit_separation, else at half or a quarter of it; else (fingers wedged between boxes) within
  // 84 degrees, opening each at a tenth of the speed or more. An object within transit_clearance
  // under the palm counts as a contact straight up.
  SeparationAxis transit_separation_axis = SeparationAxis::Widest;
  // m, 0 = off: how far the executor's objects may be from where the model has them (observation
  // noise, larger or taller boxes). The start's separation opens every object within this distance
  // of the arm as if it touched it (normal: the pair's separating axis), and an object whose top is
  // within it below a hand geom, within it sideways too, counts as under the palm (nearObjects).
  double transit_contact_margin = 0.008;
  double leave_distance = 0.05;        // m, the longest line out of a static contact (leaveStaticContact)
  // Where a start that is not free has neither a back-off nor a straight-up retreat, one
  // joint-space line to the tool upright, a little higher and drawn in towards the base
  // (uprightNearby): a push stopped at a joint limit leaves the hand tilted, and no other transit
  // starts from there.
  bool transit_upright_recovery = true;
  // The executed path (executedPath): lift by transit_lift above the higher end, move across,
  // descend; a second try at twice the height clears the scene's obstacles.
  bool lift_move_descend = true;
  double transit_lift = 0.08;          // m, above the push height: clears the objects' tops
  double waypoint_spacing = 0.02;      // m of tool travel between the primitive's IK waypoints
  // 0 = off: how many times a tool line's step may be halved where the IK's next waypoint jumps
  // too far from the last (appendToolLine), as it does by the base where the arm is folded.
  int transit_line_refinement = 4;
  int executed_shortcut_attempts = 300;  // shortcuts of an RRT-Connect path that is executed
};

// Joint-space path length (sum of L2 distances between waypoints), rad.
double jointPathLength(const JointPath& path);

// The unit direction d whose least dot product with the unit `normals` is greatest, and that
// least value (cos of the widest angle to any of them); {0, -1} for no normals. A move along d
// opens each contact whose normal is in `normals` at cos(angle) of its speed and slips along it at
// sin(angle): opening at least as fast as slipping needs a least value of cos 45 degrees. The
// optimum is equally near one, two or three of the normals (the axis of the smallest cone holding
// them all), so those candidates are all tried.
std::pair<Eigen::Vector3d, double> widestOpening(const std::vector<Eigen::Vector3d>& normals);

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
  // Free, and no object beside the arm within transit_clearance (nearObjects): where a
  // transit may start without backing off, and where it may end (a root) without its descent
  // brushing an object that is a little larger, or a little nearer, than the model has it.
  bool isClear(const panda::Joints& q);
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
  // Out of a static contact: the full executor stops a push whose arm met an obstacle or the table
  // and holds the arm there, outside Q_valid, where no rollout or transit can start. The tool's
  // straight line (at its yaw, pointing down) away from the static geoms the arm touches, along
  // their contact normals, then those turned by 30 degrees either way, then (unless
  // `keep_height`) straight up and away-and-up, each at most leave_distance long; the first that
  // frees the arm of every static geom, touching on the way neither itself nor a static geom it
  // did not touch at the start, ends where it is first free. Objects may be touched (the
  // executor's transit tolerance watches them). {from} when the arm touches no static geom;
  // nullopt when it touches itself or no line frees it.
  std::optional<JointPath> leaveStaticContact(const panda::Joints& from, bool keep_height);
  // The arm with its tool `height` straight above where it is at `at` (IK along the tool's line,
  // seeded at `at`), when that configuration is free; nullopt when IK fails or it touches
  // something. camera+confirm looks from there when a box now lies where the run started.
  std::optional<panda::Joints> raisedFree(const panda::Joints& at, double height);
  // Takes `other`'s cached start (from the same obstacles), so that planners on other threads
  // answer queries from the same start without computing it again.
  void adoptStart(const TransitPlanner& other);
  // Restarts the planner's random stream (the OMPL seeds, shortcuts, IK restarts): a query's answer
  // then depends only on the seed, the obstacles and the start, not on earlier queries.
  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }

  const TransitParams& params() const { return params_; }
  long queries() const { return queries_; }
  long collisionChecks() const { return free_.checks(); }
  long fullCollisionChecks() const { return free_.fullChecks(); }

 private:
  struct Ompl;
  void shortcut(JointPath& path, int attempts);
  // Leaving a push: back off horizontally, away from the touched objects, until the arm touches
  // nothing; else straight up, sliding along them. nullopt when neither is possible.
  std::optional<JointPath> retreat(const panda::Joints& from);
  std::optional<JointPath> backOff(const panda::Joints& from);
  // retreat's straight lift: the tool's line retreat_height up, which may slide along objects but
  // must not meet the table, an obstacle or the arm itself, to a free end; nullopt otherwise.
  std::optional<JointPath> liftStraightUp(const panda::Joints& from);
  // The tool's straight line `height` up from `from` in backoff_step steps (IK seeded along it),
  // unchecked; nullopt when IK fails or jumps branch.
  std::optional<JointPath> toolLineUp(const panda::Joints& from, double height);
  // Whether the arm at q touches nothing, or only objects in `touched` (ascending) and nothing else
  // (no table, obstacle or itself): where a move out of contacts may pass.
  bool touchesOnly(const panda::Joints& q, const std::vector<int>& touched);
  // transit_upright_recovery's line: {from, q} to the first configuration q (IK seeded at from, within
  // kRecoveryLimitMargin of every limit) whose tool points down above a point up to 6 cm nearer the
  // base, 1-8 cm higher, that is free, within kRecoveryJump of from, and whose line from `from`
  // touches no object the arm did not touch at the start (nor the table, an obstacle or itself);
  // nullopt when none is.
  std::optional<JointPath> uprightNearby(const panda::Joints& from);
  // separate(), then the back-off from where it ends (or the separation alone where that end is
  // free but no back-off clears it); nullopt when no separation is possible.
  std::optional<JointPath> separateThenBackOff(const panda::Joints& from);
  // With transit_separation: the straight tool line that far from `from` along the unit sum of the
  // arm's object contact normals (and straight up, where an object is near under the palm: the
  // back-off's rise), or with transit_separation_axis=widest the first of openingMoves (those contacts too),
  // where that direction is within 45 degrees of each of them (openingMoves: or 84) and the
  // line touches no object it did not touch at the start (nor the table, an obstacle or itself);
  // nullopt otherwise, or without contacts. With transit_contact_margin, the objects within it count as
  // contacts too.
  std::optional<JointPath> separate(const panda::Joints& from);
  // A straight tool move out of contacts: unit direction and length (m).
  struct Separation {
    Eigen::Vector3d direction;
    double length;
  };
  // The widest axis's moves for the arm in data_ (after collideRobot) and its distinct object
  // contact normals (unit, towards the arm), best first (at most a few per length).
  std::vector<Separation> openingMoves(const std::vector<Eigen::Vector3d>& contacts);
  // The xy direction away from the objects the arm at d's joints touches (zero when none).
  Eigen::Vector2d awayFromContacts();
  // The arm at q's near points (World::robotObjectsWithin) within transit_clearance: those whose
  // directions are within 45 degrees of horizontal (beside it), and whether any is within 45
  // degrees of straight up (under it: the palm over a pushed box's top), or, with transit_contact_margin,
  // may be (mayBeUnder).
  struct NearObjects {
    std::vector<World::NearPoint> beside;
    bool under = false;
  };
  NearObjects nearObjects(const panda::Joints& q);
  // The xy direction away from near points beside the arm: their directions, each weighted by how
  // much nearer than the clearance it is (zero when none).
  Eigen::Vector2d awayFrom(const std::vector<World::NearPoint>& beside) const;
  // Whether a near point's object may be under its robot geom in the executor: both boxes, the
  // object within transit_contact_margin, and the geom's lowest point no lower than the object's top
  // (data_'s kinematics current). A palm just past a box's top edge has a sideways separating
  // axis, yet the executor's box, shifted or larger by that much, lies under it.
  bool mayBeUnder(const World::NearPoint& p) const;
  // The sum of the contact normals in data_ between the arm and geoms of `kind` (an object, a
  // static geom), each pointing from that geom towards the arm.
  Eigen::Vector3d normalsTowardsArm(bool (World::*kind)(int) const) const;
  // Those normals one by one, in contact order (unit; a geom pair's contacts share one).
  std::vector<Eigen::Vector3d> contactNormalsTowardsArm(bool (World::*kind)(int) const) const;
  std::vector<int> touchedObjects(const panda::Joints& q);  // ascending
  // The static geoms the arm at q touches (ascending), nullopt when it touches itself; the
  // contacts stay in data_.
  std::optional<std::vector<int>> touchedStaticGeoms(const panda::Joints& q);
  // Configurations along the tool's straight line from path.back() to `target` at `height`,
  // appended to `path` in `steps` equal steps (finer where transit_line_refinement halves one); false
  // when IK fails or jumps branch.
  bool appendToolLine(JointPath& path, const Pose2& target, double height, int steps);
  std::optional<JointPath> liftMoveDescend(const panda::Joints& from, const panda::Joints& to, double lift);
  // RRT-Connect between two free configurations; with `dense`, shortcut `attempts` times and
  // re-checked at final_check_resolution, else RRT-Connect's path as it is (checked at
  // check_resolution).
  std::optional<JointPath> rrtConnect(const panda::Joints& from, const panda::Joints& to,
                                      const std::function<bool()>& stop, bool dense, int attempts);
  // Whether every segment of `path` is free at final_check_resolution.
  bool denselyFree(const JointPath& path);
  // `start` followed by `rest` (whose first waypoint is start's last).
  static JointPath joined(const JointPath& start, JointPath rest);

  const World& world_;
  TransitParams params_;
  Rng rng_;
  MjDataPtr data_;  // for the retreat's IK
  FreeSpaceCheck free_;
  std::unique_ptr<Ompl> ompl_;
  long queries_ = 0;
  bool start_cached_ = false;
  panda::Joints cached_from_{};
  JointPath cached_start_;
};

}  // namespace kdrrf
