// The world: a scene compiled into a MuJoCo model, shared read-only by every thread, with the
// name-to-id lookups resolved once, conversions between State and mjData, and the validity test
// Q_valid of the paper (Sec. III-A). Each thread brings its own mjData (makeData()).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

// Why a state is not in Q_valid (or Valid).
// Squeezed is only ever reported by Gamma with TransitionParams::max_penetration set (an option).
enum class Validity { Valid, JointLimit, SelfCollision, RobotTable, RobotObstacle, ObjectOffTable, Squeezed };
const char* toString(Validity v);

// What collides with what in the contacts of one mjData.
struct ContactSummary {
  Validity validity = Validity::Valid;
  bool robot_touches_object = false;
  std::vector<int> touched_objects;  // objects the robot touches, ascending, no repeats
  // The contacts an edge makes (the paper's Sec. VII, "the number of concurrent contacts made by a
  // tree edge"): distinct geom pairs in contact that involve an object, with the robot, another
  // object or an obstacle (the table's are not counted), and the deepest of their penetrations (m).
  int object_contact_pairs = 0;
  double deepest_object_penetration = 0;
};

// One contact of an object after an mj_step, with the force the step's constraint solution gave it
// (mj_contactForce): a run file's account of what moved the object.
struct ObjectContact {
  std::string with;             // the other geom's name (a link of the hand, another object, the table)
  double depth_m = 0;           // penetration, positive where the two geoms overlap
  double normal_force_n = 0;    // along the contact normal, pressing the geoms apart
  double friction_force_n = 0;  // the tangential force's magnitude
  std::array<double, 3> normal{};  // unit, world frame, from the object towards the other geom
};

// The contacts in d between object `object` (the geoms g with geom_object[g] == object) and any
// other geom, with their forces: World's and FullWorld's objectContacts.
std::vector<ObjectContact> contactsOfObject(const mjModel* m, const mjData* d, const std::vector<int>& geom_object,
                                            int object);

class World {
 public:
  explicit World(Scene scene);
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const Scene& scene() const { return scene_; }
  const mjModel* model() const { return model_.get(); }
  int numObjects() const { return static_cast<int>(scene_.objects.size()); }
  MjDataPtr makeData() const;

  // The MJCF the model was compiled from (for export and debugging).
  const std::string& mjcf() const { return mjcf_; }

  // Writes q into d as the start of a rollout: qpos, object velocities, arm at rest, a cold
  // solver (qacc_warmstart = 0), no applied forces, time 0, warnings cleared; then runs
  // mj_kinematics so that positions and frames are current.
  void loadState(const State& q, mjData* d) const;
  // Reads q from d's qpos and qvel.
  State readState(const mjData* d) const;
  // The scene's objects at rest and the arm at its initial joints. Throws if the scene gives no
  // initial joints (tasks/scene_generator computes them).
  State initialState() const;

  // Q_valid for the contacts currently in d (after mj_collision or mj_step); positions unchecked.
  ContactSummary summarizeContacts(const mjData* d) const;
  // Q_valid after an mj_step: the contacts it found, then the positions it reached.
  ContactSummary summarizeStep(const mjData* d) const;
  // Object i's contacts in d (after mj_step, whose contacts and forces d still holds).
  std::vector<ObjectContact> objectContacts(const mjData* d, int object) const;
  // Collides d's current kinematics (mj_collision), treats a full buffer as an error, summarizes.
  ContactSummary collide(mjData* d) const;
  // As collide(), but only the geom pairs that involve the robot are tested (object-object and
  // object-table pairs are filtered out before the narrow phase): the same robot contacts, so the
  // same validity and robot_touches_object, at a fraction of the cost. For transit checks.
  ContactSummary collideRobot(mjData* d) const;
  // The robot-object geom pairs of d's current kinematics (after mj_kinematics) nearer than
  // `margin` (m). Box pairs (the hand's palm and fingers, every object) by the separating axis
  // test (box_separation.h: exact face to face, a lower bound otherwise); other pairs by MuJoCo's
  // own narrow phase called with that margin (its box-box collider returns nothing for boxes a
  // millimetre apart face to face, whatever the margin). For the near objects a transit must
  // clear (transit_planner.h), not for simulation.
  struct NearPoint {
    int robot_geom = -1, object_geom = -1;
    double gap = 0;                // m, negative: penetrating
    std::array<double, 3> away{};  // unit, from the object towards the robot's geom
  };
  std::vector<NearPoint> robotObjectsWithin(const mjData* d, double margin) const;
  // Joint limits, and objects on the table: where they are, and where they will coast to rest.
  Validity checkPositions(const mjData* d) const;
  // The signed distance an object's slide joint `dof` at velocity v coasts before its friction
  // loss and damping stop it.
  double coastingDistance(int dof, double v) const;
  // Q_valid of a state: loads it into scratch, runs mj_kinematics + mj_collision, checks.
  Validity validity(const State& q, mjData* scratch) const;
  // Whether the arm at q touches anything at all (table, obstacle, object or itself): Q^R_free.
  bool robotInCollision(const State& q, mjData* scratch) const;

  // The arm alone (no objects, obstacles or goal markers), for the forward kinematics of transit
  // checks (free_space_check.h): its joints are at armQpos(j), and armGeoms() are the ids in it of
  // the arm's geoms.
  const mjModel* armModel() const { return arm_model_.get(); }
  int armQpos(int j) const { return arm_qpos_[j]; }
  const std::vector<int>& armGeoms() const { return arm_geoms_; }
  bool isRobotGeom(int g) const { return geom_role_[g] == GeomRole::Robot; }
  bool isObjectGeom(int g) const { return geom_role_[g] == GeomRole::Object; }
  // The table or an obstacle: what never moves.
  bool isStaticGeom(int g) const { return geom_role_[g] == GeomRole::Table || geom_role_[g] == GeomRole::Obstacle; }
  // A geom that is not the robot's but can collide with some robot geom (table, obstacle, object).
  bool canTouchRobot(int g) const { return !isRobotGeom(g) && robot_pairs_model_->geom_conaffinity[g] != 0; }

  // Ids resolved at construction.
  int tcpSite() const { return tcp_site_; }
  int robotDof(int j) const { return robot_dof_[j]; }
  int robotQpos(int j) const { return robot_qpos_[j]; }
  int objectQpos(int i) const { return object_qpos_[i]; }  // x; y and yaw follow
  int objectDof(int i) const { return object_dof_[i]; }
  int objectBody(int i) const { return object_body_[i]; }

  // True when the point lies on the table top.
  bool onTable(double x, double y) const;
  // The first object of q whose centre is off the table top, or will coast off it, or -1.
  int objectOffTable(const State& q) const;
  // Where object i of q comes to rest if nothing touches it.
  Pose2 coastingRest(const State& q, int i) const;
  // "object 3 'c3' at (0.512, -0.401) is off the table" (or "is sliding off the table") for that
  // object, "" when every one is on it to stay.
  std::string describeOffTable(const State& q) const;

 private:
  enum class GeomRole : signed char { Other, Robot, Object, Obstacle, Table };

  Scene scene_;
  std::string mjcf_;
  MjModelPtr model_;
  MjModelPtr robot_pairs_model_;  // model_ with contype/conaffinity keeping robot pairs only
  MjModelPtr arm_model_;
  std::vector<int> arm_qpos_, arm_geoms_;
  int tcp_site_ = -1;
  std::vector<int> robot_qpos_, robot_dof_;
  std::vector<int> object_qpos_, object_dof_, object_body_;
  std::vector<GeomRole> geom_role_;
  std::vector<int> geom_object_;  // object index of an object geom, -1 otherwise
};

}  // namespace kdrrf
