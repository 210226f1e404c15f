// Leaving a contact before a transit: after a push the fingers usually still touch an object (or,
// in the full executor, an obstacle or the table), where no transit path may start. The moves out
// of it (separate, back off, lift straight up, upright recovery, the line out of a static contact)
// are what executing on a robot needs, not part of the paper's algorithm (planners/planner_parameters.cpp
// gives each of their parameters its source).
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/random.h"
#include "kdrrf/planners/joint_path.h"
#include "kdrrf/planners/transit_params.h"
#include "kdrrf/world/free_space_check.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

// The unit direction d whose least dot product with the unit `normals` is greatest, and that
// least value (cos of the widest angle to any of them); {0, -1} for no normals. A move along d
// opens each contact whose normal is in `normals` at cos(angle) of its speed and slips along it at
// sin(angle): opening at least as fast as slipping needs a least value of cos 45 degrees. The
// optimum is equally near one, two or three of the normals (the axis of the smallest cone holding
// them all), so those candidates are all tried.
std::pair<Eigen::Vector3d, double> widestOpening(const std::vector<Eigen::Vector3d>& normals);

// The moves out of contact for one TransitPlanner: it shares that planner's settings, random stream,
// scratch mjData and free-space check (with the obstacles it set), so that it draws from the same
// stream in the same order as one planner would.
class ContactExit {
 public:
  ContactExit(const World& world, const TransitParams& params, Rng& rng, mjData* data, FreeSpaceCheck& free);

  // A transit's start from `from` as a path's first waypoints: {from} when it is free and clear;
  // from a free start within transit_contact_margin or transit_clearance of an object, the
  // separation and back-off where one is found; from a start that touches something, the retreat
  // (separate then back off, back off, lift straight up, upright recovery); empty when none works.
  JointPath startFrom(const panda::Joints& from);
  // Free, and no object beside the arm within transit_clearance (nearObjects): where a
  // transit may start without backing off, and where it may end (a root) without its descent
  // brushing an object that is a little larger, or a little nearer, than the model has it.
  bool isClear(const panda::Joints& q);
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

 private:
  bool isFree(const panda::Joints& q) { return free_.isFree(q); }
  bool appendToolLine(JointPath& path, const Pose2& target, double height, int steps);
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

  const World& world_;
  const TransitParams& params_;
  Rng& rng_;
  mjData* data_;
  FreeSpaceCheck& free_;
};

}  // namespace kdrrf
