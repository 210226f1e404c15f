// Q^R_free for transit motions (paper Sec. III): whether the arm at joints q touches nothing (the
// table, obstacles, objects where setObstacles put them, itself). The answer is exactly that of the
// full MuJoCo check (World::robotInCollision on the same state; tests compare them on 10,000+
// configurations), at a fraction of its cost:
//   1. forward kinematics of the arm alone, in a model that holds only the arm (World::armModel),
//      instead of every object's body;
//   2. conservative bounding-volume tests: each arm geom's bounding sphere (grown by the margins)
//      against every other geom's oriented box, and against every arm geom that MuJoCo would test
//      it with (not the same or an adjacent body, not excluded);
//   3. only when some pair's volumes meet, the full check: mj_kinematics and mj_collision of the
//      pairs that involve the robot (World::collideRobot).
// A bounding volume that does not meet another cannot give a contact, so step 2 never changes an
// answer; it only saves step 3. One per thread (it owns its mjData).
#pragma once

#include <array>
#include <vector>

#include "kdrrf/world/world.h"

namespace kdrrf {

class FreeSpaceCheck {
 public:
  explicit FreeSpaceCheck(const World& world);

  // Fixes the poses of the objects to avoid (the arm's joints in q are ignored).
  void setObstacles(const State& q);
  // The arm at q touches nothing and its joints are within their limits: Q^R_free.
  bool isFree(const panda::Joints& q);
  // The arm at q may touch objects but nothing else (table, obstacles, itself), joints within
  // limits: what the straight-up retreat from a push needs.
  bool isValidTouchingObjects(const panda::Joints& q);

  long checks() const { return checks_; }
  long fullChecks() const { return full_checks_; }  // how many needed MuJoCo's collision

 private:
  struct Box {  // an oriented box around a non-arm geom: centre, rotation (row-major), half sizes
    std::array<double, 3> centre, half;
    std::array<double, 9> rot;
    double margin = 0;
    bool is_object = false;
    double distance2(const double* point) const;
  };
  struct ArmVolume {  // an arm geom where the arm is: its bounding sphere, and its segment if a capsule
    std::array<double, 3> centre, axis;  // axis: from the centre to one end of the segment
    double reach = 0;                    // bounding radius plus margin
    bool capsule = false;
    double radius = 0, half_length = 0;  // of a capsule, the radius with the margin
  };
  // Forward kinematics of the arm model and the arm geoms' volumes.
  void placeArm(const panda::Joints& q);
  bool meetsBox(const ArmVolume& v, const Box& b) const;
  bool meetsArm(const ArmVolume& a, const ArmVolume& b) const;
  // Places the arm at q and tells whether any volume pair meets; when it does, `object_only` says
  // whether all such pairs are arm-object pairs.
  bool volumesMeet(const panda::Joints& q, bool& object_only);
  ContactSummary fullCheck(const panda::Joints& q);

  const World& world_;
  MjDataPtr arm_data_, full_data_;
  std::vector<int> arm_geoms_;                     // geoms of the arm that can collide (arm model ids)
  std::vector<ArmVolume> volumes_;                 // theirs, at the last placeArm
  std::vector<std::array<int, 2>> self_pairs_;     // pairs (indices into arm_geoms_) MuJoCo would test
  std::vector<int> static_geoms_;                  // geoms an arm geom can collide with
  std::vector<Box> boxes_;                         // their volumes at the current obstacles
  long checks_ = 0, full_checks_ = 0;
};

}  // namespace kdrrf
