#include "kdrrf/model/mjcf_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>

#include <fmt/format.h>

namespace kdrrf {
namespace {

// Quaternion (w x y z) of a rotation by yaw about z.
std::string yawQuat(double yaw) { return fmt::format("{:.17g} 0 0 {:.17g}", std::cos(yaw / 2), std::sin(yaw / 2)); }

// Mean distance of a point of an a x b rectangle from its centre, for uniform pressure: the lever
// arm of the friction torque that resists an object's rotation. Exact for a square (0.3826 a);
// for a rectangle we use the square of the mean edge, which is within 5% up to aspect ratio 2.
double meanFrictionRadius(double a, double b) { return 0.3826 * 0.5 * (a + b); }

// The default class of the arm's geoms (buildSceneMjcf).
constexpr const char* kRobotClass = "robot";

}  // namespace

int contactBufferSize(int objects) { return 60 + 8 * objects; }
int constraintBufferSize(int objects) { return 3 * objects + 4 * contactBufferSize(objects); }

// mj_makeData's arena (nbuffer) plus its stack (8 nstack bytes), measured with MuJoCo 2.2.2 for
// N objects: N = 0: 3.3 MB, 9: 18.2 MB, 20: 53.0 MB, 36: 136.0 MB, 50: 240.1 MB, 64: 373.7 MB,
// 100: 851.9 MB, 150: 1838.6 MB. Both parts follow njmax^2 (the dense efc_AR, and a default stack
// sized for it); this quadratic in njmax is fitted to them, within 1.5% from N = 9 on, 4% at N = 0.
double estimatedMjDataBytes(int objects) {
  const double njmax = constraintBufferSize(objects);
  return 61.15 * njmax * njmax - 926 * njmax;
}

int fullPhysicsSubsteps(const Scene& scene) {
  return std::max(1, static_cast<int>(std::ceil(scene.physics.timestep / 0.002 - 1e-9)));
}
double fullPhysicsTimestep(const Scene& scene) { return scene.physics.timestep / fullPhysicsSubsteps(scene); }
// The body floats 0.1 mm above the table (buildSceneMjcf); the tag plate is 0.2 mm thick.
double tagFaceHeight(double size_z) { return size_z + 1e-4 + 2e-4; }

std::string objectBodyName(int i) { return fmt::format("obj{}", i); }
std::string obstacleGeomName(int i) { return fmt::format("obstacle{}", i); }

namespace {

// The solver options: the planner's world (no gravity, the scene's friction cone) or the full
// world (gravity, elliptic cones, substeps of at most 2 ms).
std::string optionMjcf(const Scene& scene, bool full) {
  if (!full) {
    return fmt::format(
        "  <option timestep=\"{:.17g}\" gravity=\"0 0 0\" integrator=\"Euler\" cone=\"{}\" "
        "solver=\"Newton\" jacobian=\"sparse\" iterations=\"50\" tolerance=\"1e-10\"/>\n",
        scene.physics.timestep, toString(scene.physics.friction_cone));
  }
  // Resting and stacked boxes: a step of at most 2 ms (a tenth of the contacts' 20 ms time
  // constant), elliptic friction cones (Coulomb's circle, where pyramids let a resting box creep
  // along their edges), the Newton solver run to a tight tolerance with enough iterations for
  // dozens of touching boxes, and Euler integration: the arm's stiffness is in our own servo
  // (full_executor.cpp), and the only passive damping is the objects' none, so the implicit
  // integrator would buy nothing. No noslip pass: at this step a resting box creeps less than
  // 0.1 mm in 2 s (tests/full_world_test.cpp), and noslip would add solver passes to every step.
  return fmt::format(
      "  <option timestep=\"{:.17g}\" gravity=\"0 0 {:.17g}\" integrator=\"Euler\" cone=\"elliptic\" "
      "solver=\"Newton\" jacobian=\"sparse\" iterations=\"100\" tolerance=\"1e-10\"/>\n",
      fullPhysicsTimestep(scene), -kGravity);
}

// The contact and constraint buffers for a scene of n objects.
std::string sizeMjcf(int n, bool full) {
  // MuJoCo 2.2.2 keeps dense njmax x njmax matrices in mjData (efc_AR), so the buffers are sized for
  // what a scene can use, not generously: frictionloss rows (3 per object) plus 4 rows per
  // pyramidal contact, with room for about 8 contacts per object. A full buffer is reported as an
  // error (checkSimulationWarnings), never silently truncated.
  // The full world adds each box's table contacts (up to 8 from MuJoCo's box-box test, 4 at rest)
  // and its rows (3 per elliptic condim-3 contact, fewer than the 4 of a pyramidal one).
  const int nconmax = contactBufferSize(n) + (full ? 8 * n : 0);
  const int njmax = constraintBufferSize(n) + (full ? 3 * 8 * n : 0);
  return fmt::format("  <size nconmax=\"{}\" njmax=\"{}\"/>\n", nconmax, njmax);
}

// The offscreen buffer must hold the camera's image.
std::string visualMjcf(const std::optional<CameraSpec>& camera) {
  const int offwidth = std::max(1280, camera ? camera->width : 0);
  const int offheight = std::max(960, camera ? camera->height : 0);
  return fmt::format("  <visual><global offwidth=\"{}\" offheight=\"{}\"/></visual>\n", offwidth, offheight);
}

// The arm's geoms (the robot_base body's childclass) win their contacts' parameters (priority 1),
// so robot-object contacts have exactly physics.robot_friction; MuJoCo would otherwise take the
// larger of the two geoms' frictions. Condim, solref and solimp stay MuJoCo's defaults, as the
// objects' are.
std::string defaultMjcf(const PhysicsSpec& physics) {
  return fmt::format(
      "  <default>\n    <default class=\"{}\">\n      <geom priority=\"1\" friction=\"{:.17g} 0.005 0.0001\"/>\n"
      "    </default>\n  </default>\n",
      kRobotClass, physics.robot_friction);
}

// The floor's grid, and a texture and material for each object's tag (tags[i] is its image file).
std::string assetMjcf(const std::vector<std::string>& tags) {
  std::string xml =
      "  <asset>\n"
      "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\".25 .26 .28\" rgb2=\".3 .31 .33\" "
      "width=\"256\" height=\"256\"/>\n"
      "    <material name=\"grid\" texture=\"grid\" texrepeat=\"8 8\"/>\n";
  // Matte, so that the light's highlight does not wash a tag out.
  for (size_t i = 0; i < tags.size(); ++i)
    xml += fmt::format(
        "    <texture name=\"tag{0}\" type=\"2d\" file=\"{1}\"/>\n"
        "    <material name=\"tag{0}\" texture=\"tag{0}\" specular=\"0\" shininess=\"0\" reflectance=\"0\"/>\n",
        i, tags[i]);
  xml += "  </asset>\n";
  return xml;
}

// The fixed camera the perception renders from, named kPerceptionCamera.
std::string cameraMjcf(const CameraSpec& c) {
  const std::array<double, 6> axes = cameraXyAxes(c);
  return fmt::format(
      "    <camera name=\"{}\" pos=\"{:.17g} {:.17g} {:.17g}\" xyaxes=\"{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} "
      "{:.17g}\" fovy=\"{:.17g}\"/>\n",
      kPerceptionCamera, c.position[0], c.position[1], c.position[2], axes[0], axes[1], axes[2], axes[3], axes[4],
      axes[5], c.fovy_deg);
}

// The arm inside its base body, whose childclass puts every arm geom in the robot class.
std::string robotMjcf(const Scene& scene, bool full) {
  std::string xml =
      fmt::format("    <body name=\"robot_base\" childclass=\"{}\" pos=\"{:.17g} {:.17g} 0\" quat=\"{}\">\n",
                  kRobotClass, scene.robot.base.x, scene.robot.base.y, yawQuat(scene.robot.base.yaw));
  if (!full) {
    xml += panda::bodyMjcf();
  } else {
    // The planner's arm is made heavy (armature 5) so that contacts cannot move it; the full world's
    // arm has a rotor inertia of the order of the real Panda's reflected motor inertia (0.1 kg m^2,
    // as in common MuJoCo Panda models) and yields to what it meets, within its torque limits.
    std::string body = panda::bodyMjcf();
    for (size_t at = body.find("armature=\"5\""); at != std::string::npos; at = body.find("armature=\"5\"", at))
      body.replace(at, 12, "armature=\"0.1\"");
    xml += body;
  }
  xml += "\n    </body>\n";
  return xml;
}

// Table: a slab whose top face is z = 0.
std::string tableMjcf(const TableSpec& t, bool full) {
  std::string xml = fmt::format(
      "    <geom name=\"table\" type=\"box\" pos=\"{:.17g} {:.17g} -0.025\" size=\"{:.17g} {:.17g} 0.025\" "
      "rgba=\"0.76 0.62 0.45 1\" contype=\"{}\" conaffinity=\"0\"/>\n",
      t.center_x, t.center_y, t.size_x / 2, t.size_y / 2, kBitTable);
  // In the full world the table's top carries the objects through explicit contact pairs (below),
  // each with that object's own table friction; the slab's contype/conaffinity keep only the robot.
  // The top is a plane, not the slab: MuJoCo 2.2.2's box-box collider returns phantom contacts, as
  // deep as the slab is wide (0.5-0.8 m), for a box resting face down on it, and their forces throw
  // the box into the air at the first step (mujoco issue 3476 describes the same collider fault).
  // Plane-box contacts have no such fault. A plane has no edge: FullWorld::releaseFromTable drops
  // an object's pair once it has left the table top, so that it falls past the edge.
  if (full)
    xml += fmt::format(
        "    <geom name=\"{}\" type=\"plane\" pos=\"{:.17g} {:.17g} 0\" size=\"{:.17g} {:.17g} 0.01\" "
        "rgba=\"0 0 0 0\" contype=\"0\" conaffinity=\"0\"/>\n",
        kTableTopGeom, t.center_x, t.center_y, t.size_x / 2, t.size_y / 2);
  return xml;
}

// Goal regions: markers only, they collide with nothing.
std::string goalRegionsMjcf(const std::vector<GoalRegion>& goal_regions) {
  std::string xml;
  for (size_t g = 0; g < goal_regions.size(); ++g) {
    const GoalRegion& r = goal_regions[g];
    xml += fmt::format(
        "    <geom name=\"goal{}\" type=\"box\" pos=\"{:.17g} {:.17g} 0.0005\" size=\"{:.17g} {:.17g} 0.0005\" "
        "rgba=\"0.3 0.8 0.3 0.35\" contype=\"0\" conaffinity=\"0\"/>\n",
        g, r.center_x, r.center_y, r.size_x / 2, r.size_y / 2);
  }
  return xml;
}

// The obstacles: boxes of the world body standing on the table, which the objects collide with
// at the scene's contact friction.
std::string obstaclesMjcf(const Scene& scene) {
  std::string xml;
  for (size_t k = 0; k < scene.obstacles.size(); ++k) {
    const ObstacleSpec& o = scene.obstacles[k];
    xml += fmt::format(
        "    <geom name=\"{}\" type=\"box\" pos=\"{:.17g} {:.17g} {:.17g}\" quat=\"{}\" "
        "size=\"{:.17g} {:.17g} {:.17g}\" rgba=\"0.35 0.6 0.35 1\" contype=\"{}\" conaffinity=\"{}\" "
        "friction=\"{:.17g} 0.005 0.0001\"/>\n",
        obstacleGeomName(static_cast<int>(k)), o.pose.x, o.pose.y, o.size_z / 2, yawQuat(o.pose.yaw),
        o.size_x / 2, o.size_y / 2, o.size_z / 2, kBitObstacle, kBitObject, scene.physics.contact_friction);
  }
  return xml;
}

// Object i's joints: a free joint in the full world, else the two slides and the hinge whose
// friction loss and damping stand in for the table (buildSceneMjcf); `at` is the body's pose.
std::string objectJointsMjcf(const ObjectSpec& o, int i, const Pose2& at, bool full) {
  // A free body starts where its body is placed (qpos0 is the body's pose).
  if (full) return fmt::format("      <freejoint name=\"obj{}\"/>\n", i);
  const double slide_loss = o.friction * o.mass * kGravity;
  const double hinge_loss = slide_loss * meanFrictionRadius(o.size_x, o.size_y);
  const double damping = 0.5 * o.mass;
  return fmt::format(
      "      <joint name=\"obj{0}_x\" type=\"slide\" axis=\"1 0 0\" frictionloss=\"{1:.17g}\" damping=\"{3:.17g}\" "
      "ref=\"{5:.17g}\"/>\n"
      "      <joint name=\"obj{0}_y\" type=\"slide\" axis=\"0 1 0\" frictionloss=\"{1:.17g}\" damping=\"{3:.17g}\" "
      "ref=\"{6:.17g}\"/>\n"
      "      <joint name=\"obj{0}_yaw\" type=\"hinge\" axis=\"0 0 1\" frictionloss=\"{2:.17g}\" "
      "damping=\"{4:.17g}\" ref=\"{7:.17g}\"/>\n",
      i, slide_loss, hinge_loss, damping, damping * 0.01, at.x, at.y, at.yaw);
}

// Object i's body: its joints, its box and, where the camera needs one, its tag.
std::string objectBodyMjcf(const Scene& scene, const MjcfOptions& options, int i) {
  const bool full = options.full_physics;
  const ObjectSpec& o = scene.objects[i];
  // The joints' zero is the world origin, so qpos holds the world pose (x, y, yaw) directly. An
  // exported model places the body at the pose with references equal to it: the same qpos.
  const Pose2 at = options.for_export || full ? o.pose : Pose2{0, 0, 0};
  std::string xml = fmt::format("    <body name=\"{}\" pos=\"{:.17g} {:.17g} {:.17g}\" quat=\"{}\">\n",
                                objectBodyName(i), at.x, at.y, full ? restingHeight(o) : o.size_z / 2 + 1e-4,
                                yawQuat(at.yaw));
  xml += objectJointsMjcf(o, i, at, full);
  const char* rgba = o.target ? "0.95 0.8 0.1 1" : "0.25 0.45 0.85 1";
  xml += fmt::format(
      "      <geom name=\"obj{}_geom\" type=\"box\" size=\"{:.17g} {:.17g} {:.17g}\" mass=\"{:.17g}\" "
      "rgba=\"{}\" contype=\"{}\" conaffinity=\"{}\" condim=\"3\" friction=\"{:.17g} 0.005 0.0001\"/>\n",
      i, o.size_x / 2, o.size_y / 2, o.size_z / 2, o.mass, rgba, kBitObject, kBitObject,
      scene.physics.contact_friction);
  // The tag: a 0.2 mm plate on the top face; MuJoCo maps a 2D texture onto each face of a box with
  // the image's columns along the box's x axis, so the tag's x axis is the object's.
  if (static_cast<size_t>(i) < options.tags.size())
    xml += fmt::format(
        "      <geom name=\"obj{0}_tag\" type=\"box\" size=\"{1:.17g} {1:.17g} 0.0001\" pos=\"0 0 {2:.17g}\" "
        "material=\"tag{0}\" mass=\"0\" contype=\"0\" conaffinity=\"0\"/>\n",
        i, options.tag_squares[i] / 2, o.size_z / 2 + 0.0001);
  xml += "    </body>\n";
  return xml;
}

// The world body: light, camera and floor, then the robot, the table, the goal markers, the
// obstacles and the objects.
std::string worldbodyMjcf(const Scene& scene, const MjcfOptions& options) {
  std::string xml = "  <worldbody>\n";
  xml += "    <light pos=\"0.5 0 2\" dir=\"0 0 -1\" directional=\"true\"/>\n";
  if (options.camera) xml += cameraMjcf(*options.camera);
  xml += "    <geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 -0.75\" material=\"grid\" "
         "contype=\"0\" conaffinity=\"0\"/>\n";

  // The robot comes first so that qpos and qvel start with its 7 joints.
  xml += robotMjcf(scene, options.full_physics);
  xml += tableMjcf(scene.table, options.full_physics);
  xml += goalRegionsMjcf(scene.goal_regions);
  xml += obstaclesMjcf(scene);
  for (int i = 0; i < static_cast<int>(scene.objects.size()); ++i) xml += objectBodyMjcf(scene, options, i);

  xml += "  </worldbody>\n";
  return xml;
}

// The contacts MuJoCo should skip, and in the full world the ones it should add.
std::string contactMjcf(const Scene& scene, bool full) {
  // Link pairs whose capsules overlap at every configuration (they meet at a shared joint housing)
  // are not self-collisions. MuJoCo skips parent-child pairs, except under a body welded to the
  // world (link0 is), so link0-link1 is listed too.
  std::string xml = "  <contact>\n";
  static constexpr std::pair<const char*, const char*> kExcluded[] = {
      {"link0", "link1"}, {"link0", "link2"}, {"link2", "link4"}, {"link3", "link5"},
      {"link4", "link6"}, {"link5", "link7"}, {"link6", "hand"}};
  for (const auto& [a, b] : kExcluded) {
    xml += fmt::format("    <exclude body1=\"{}\" body2=\"{}\"/>\n", a, b);
  }
  // The table-object contacts of the full world, at the object's own table friction (the mu of the
  // planner's friction loss), sliding friction only (condim 3): a box's several corner contacts
  // resist its turning as the pressure under a real box does.
  const int n = static_cast<int>(scene.objects.size());
  for (int i = 0; full && i < n; ++i) {
    const ObjectSpec& o = scene.objects[i];
    xml += fmt::format(
        "    <pair geom1=\"{}\" geom2=\"obj{}_geom\" condim=\"3\" friction=\"{:.17g} {:.17g} 0.005 0.0001 0.0001\"/>\n",
        kTableTopGeom, i, o.friction, o.friction);
  }
  xml += "  </contact>\n";
  return xml;
}

// Joint torque motors (ctrl = Nm) clamped at the published limits; the servo is ours.
std::string actuatorMjcf() {
  std::string xml = "  <actuator>\n";
  for (int j = 0; j < 7; ++j)
    xml += fmt::format(
        "    <motor name=\"motor{0}\" joint=\"joint{0}\" ctrllimited=\"true\" ctrlrange=\"{1} {2}\"/>\n", j + 1,
        -kPandaTorqueLimit[j], kPandaTorqueLimit[j]);
  xml += "  </actuator>\n";
  return xml;
}

// The start: the arm's joints, then each object's (x, y, yaw) or free pose, in qpos order.
std::string keyframeMjcf(const Scene& scene, bool full) {
  std::string qpos;
  for (double q : *scene.robot.initial_joints) qpos += fmt::format("{}{:.17g}", qpos.empty() ? "" : " ", q);
  for (const ObjectSpec& o : scene.objects) {
    if (!full) qpos += fmt::format(" {:.17g} {:.17g} {:.17g}", o.pose.x, o.pose.y, o.pose.yaw);
    else
      qpos += fmt::format(" {:.17g} {:.17g} {:.17g} {}", o.pose.x, o.pose.y, restingHeight(o), yawQuat(o.pose.yaw));
  }
  return fmt::format("  <keyframe>\n    <key name=\"start\" qpos=\"{}\"/>\n  </keyframe>\n", qpos);
}

}  // namespace

// Modelling choice for the objects (measured against free joints resting on the table with
// gravity, the alternative): each object has two slide joints (x, y) and a hinge (yaw) and floats
// a hair above a table it never collides with. Table friction is each joint's frictionloss,
// mu * m * g for the slides and mu * m * g * r for the hinge, plus a small viscous damping that
// removes the creep soft friction constraints allow. This keeps objects exactly on the plane, needs
// no table contacts (4 per box and the bulk of the contact work with 36 objects) and lets gravity
// be off, so the arm needs no gravity compensation. The cost is a friction force that acts per
// axis (a square friction limit instead of a circle), within 30% of Coulomb's in any direction.
std::string buildSceneMjcf(const Scene& scene, const MjcfOptions& options) {
  const bool full = options.full_physics;
  std::string xml;
  xml += fmt::format("<mujoco model=\"{}\">\n", scene.name);
  xml += "  <compiler angle=\"radian\"/>\n";
  xml += optionMjcf(scene, full);
  xml += sizeMjcf(static_cast<int>(scene.objects.size()), full);
  xml += visualMjcf(options.camera);
  xml += defaultMjcf(scene.physics);
  xml += assetMjcf(options.tags);
  xml += worldbodyMjcf(scene, options);
  xml += contactMjcf(scene, full);
  if (full) xml += actuatorMjcf();
  if ((options.for_export || full) && scene.robot.initial_joints) xml += keyframeMjcf(scene, full);
  xml += "</mujoco>\n";
  return xml;
}

}  // namespace kdrrf
