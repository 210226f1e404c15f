// The full-physics world: the scene compiled with MjcfOptions::full_physics, objects as
// free bodies on the table under gravity and a torque-driven arm, with the ids the executor needs
// resolved once and the planar view of its state that the planner observes. Only the executor
// uses it; the planner keeps its own simple World.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/world.h"

namespace kdrrf {

// An object's full pose: x, y, z, qw, qx, qy, qz.
using Pose3 = std::array<double, 7>;

// What one step of the full world did to the arm and the objects.
struct FullStepCheck {
  Validity validity = Validity::Valid;  // robot contacts (self, table, obstacle) and joint limits
  bool robot_touches_object = false;
  int object_lost = -1;                 // an object that left the table, or -1
  std::string lost;                     // how, naming it
  std::vector<int> tilted;              // objects tilted more than kTipAngle now (a tip, or a rock)
  std::vector<int> off_table;           // objects whose centre is past the table top's edge
};

// Which tilt is a tip: an object tilted past FullWorld::kTipAngle for kTipHoldS without a break.
class TipWatch {
 public:
  explicit TipWatch(int num_objects) : since_(num_objects, -1.0) {}
  // The tilted objects of the step that ended at `time` (ascending, as FullStepCheck::tilted);
  // the first object whose tilt has lasted long enough, or -1.
  int update(const std::vector<int>& tilted, double time);

 private:
  std::vector<double> since_;  // per object: when its present tilt began, or -1
};

class FullWorld {
 public:
  explicit FullWorld(Scene scene);
  FullWorld(const FullWorld&) = delete;
  FullWorld& operator=(const FullWorld&) = delete;

  const Scene& scene() const { return scene_; }
  const mjModel* model() const { return model_.get(); }
  const std::string& mjcf() const { return mjcf_; }
  int numObjects() const { return static_cast<int>(scene_.objects.size()); }
  MjDataPtr makeData() const;

  int tcpSite() const { return tcp_site_; }
  const ArmIndices& armQpos() const { return arm_qpos_; }
  const ArmIndices& armDofs() const { return arm_dof_; }
  int objectQpos(int i) const { return object_qpos_[i]; }  // x y z qw qx qy qz
  int objectDof(int i) const { return object_dof_[i]; }    // vx vy vz (world), wx wy wz (body)

  // The arm at q at rest and every object resting flat on the table at its planar pose with its
  // planar velocity; time 0, a cold solver, no forces; kinematics current.
  void loadState(const State& q, mjData* d) const;
  // The planar view: arm joints, each object's (x, y, yaw of its x axis) and planar velocity.
  State readState(const mjData* d) const;
  Pose3 objectPose(const mjData* d, int i) const;
  // Angle between object i's z axis and the vertical (rad); its kinematics must be current.
  double objectTilt(const mjData* d, int i) const;

  // After a step: the contacts it found (robot against itself, the table or an obstacle), joint
  // limits, objects that fell (centre off the table top or kFallDepth below its resting height),
  // and objects tilted more than kTipAngle. A tilt is a tip only once it has lasted kTipHoldS (the
  // executor judges that): a box that rocks past the angle and falls back has not tipped.
  FullStepCheck checkStep(const mjData* d) const;
  static constexpr double kFallDepth = 0.02;  // m
  static constexpr double kTipAngle = 0.5;    // rad (29 deg): past it a pushed box does not right itself
  std::string describeTip(const mjData* d, int i) const;  // "object i 'id' tipped over (deg) at (x, y)"
  static constexpr double kTipHoldS = 0.25;   // s: a 5 cm box rocking back on its edge is down within it

  // Object i no longer rests on the table top (its centre has left it): its table contact is
  // dropped so that it falls past the edge (the top is an unbounded plane, mjcf_builder.cpp says
  // why). Idempotent; it changes this world's model, which only its executor uses.
  void releaseFromTable(int i);

  // The contact force on the arm's geoms (world frame, summed over contacts, N) in d's contacts.
  Eigen::Vector3d armContactForce(const mjData* d) const;
  // The objects the arm's geoms touch in d's contacts, ascending, no repeats.
  std::vector<int> armTouchedObjects(const mjData* d) const;
  // Object i's contacts in d (the table's among them) with their forces.
  std::vector<ObjectContact> objectContacts(const mjData* d, int i) const {
    return contactsOfObject(model_.get(), d, geom_object_, i);
  }
  bool isRobotGeom(int g) const { return role_[g] == Role::Robot; }

 private:
  enum class Role : signed char { Other, Robot, Object, Obstacle, Table };
  Scene scene_;
  std::string mjcf_;
  MjModelPtr model_;
  int tcp_site_ = -1;
  ArmIndices arm_qpos_{}, arm_dof_{};
  std::vector<int> object_qpos_, object_dof_, object_body_, table_pair_;
  std::vector<Role> role_;
  std::vector<int> geom_object_;  // object index of an object's geom, -1 otherwise
};

}  // namespace kdrrf
