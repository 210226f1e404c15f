// Gamma's active set. In one rollout the arm reaches only the objects near its tool; every other
// object rests where it is, yet each costs three friction-loss rows in the constraint solver and
// its pairs in the collision test at every step. ObjectFreeze keeps a per-thread copy of the
// world's model in which the objects a rollout cannot reach are frozen: their geoms out of
// collision, their dofs' friction loss off. A frozen object has no force on it and no velocity, so
// it stays exactly where it started, as it would in the full model as long as nothing comes
// within contact distance of it. threatened() checks that at every step; where it fails, the
// rollout is redone with the threatened objects live (TransitionFunction), so the freeze changes
// no rollout's outcome, only its cost.
#pragma once

#include <array>
#include <vector>

#include <mujoco/mujoco.h>

#include "kdrrf/model/geometry.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

class ObjectFreeze {
 public:
  // `reach_margin_m`: how much farther than the tool's sweep an object is predicted reachable;
  // `chain`: the share of its remaining travel a pushed object is predicted to pass on (0: none).
  ObjectFreeze(const World& world, double reach_margin_m, double chain = 0);
  ObjectFreeze(const ObjectFreeze&) = delete;
  ObjectFreeze& operator=(const ObjectFreeze&) = delete;

  // The model to step: world's, with the current freeze. An mjData of the world's model serves it.
  const mjModel* model() const { return model_.get(); }

  // Freezes every object that a rollout from the start in d (loaded, kinematics current) with
  // twist v over `duration` s is not predicted to reach, and returns how many. Kept live: moving
  // objects, those touching an obstacle or another object, and those within the sweep of a robot
  // geom (the tool's travel and its turn at the geom's distance, plus the reach margin) or, with
  // `chain`, within that share of what is left of it after the gaps of a chain of objects.
  int freezeUnreachable(const mjData* d, const Twist2& v, double duration);
  // Makes `objects` live too; returns how many stay frozen.
  int thaw(const std::vector<int>& objects);
  void thawAll();
  int frozenCount() const { return frozen_count_; }

  // The frozen objects that a live geom (the robot's, a live object's) in d may touch at d's
  // current kinematics (a lower bound on their distance within the contact margin), ascending.
  // Empty: the frozen objects are as they would be with every object live.
  std::vector<int> threatened(const mjData* d) const;

 private:
  void setFrozen(int object, bool frozen);
  // A lower bound on the distance between geoms a and b in d: each geom's enclosing box (its own
  // for a box, r x r x (h + r) for a capsule, ...) by the separating axis test, after a bounding
  // sphere test.
  double gapLowerBound(const mjData* d, int a, int b) const;
  // A lower bound on how far object i's geoms are from geom g beyond their contact distance
  // (negative: MuJoCo may make a contact between them).
  double objectGap(const mjData* d, int i, int g) const;
  // World-axis boxes around a geom's enclosing box, and around an object, padded by the contact
  // distance: a cheap first test before the separating axis one.
  struct Aabb {
    std::array<double, 3> lo, hi;
  };
  Aabb geomBox(const mjData* d, int g) const;
  Aabb objectBox(const mjData* d, int i) const;
  void apply(const std::vector<char>& live);

  const World& world_;
  const double reach_margin_m_;
  const double chain_;
  MjModelPtr model_;
  std::vector<std::vector<int>> object_geoms_;  // per object
  std::vector<int> robot_geoms_;               // robot geoms that can collide with an object
  std::vector<int> static_geoms_;              // obstacles that can collide with an object
  std::vector<std::array<double, 3>> enclosing_half_;  // per geom, in the geom's frame
  std::vector<char> frozen_;
  std::vector<Aabb> frozen_box_;  // per object, valid while it is frozen
  struct Mover {
    int geom;
    Aabb box;
  };
  mutable std::vector<Mover> movers_;  // threatened()'s scratch
  int frozen_count_ = 0;
};

}  // namespace kdrrf
