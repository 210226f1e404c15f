#include "kdrrf/world/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/world/box_separation.h"

namespace kdrrf {
const char* toString(Validity v) {
  switch (v) {
    case Validity::Valid: return "valid";
    case Validity::JointLimit: return "joint limit";
    case Validity::SelfCollision: return "robot self-collision";
    case Validity::RobotTable: return "robot touches the table";
    case Validity::RobotObstacle: return "robot touches a static obstacle";
    case Validity::ObjectOffTable: return "object off the table";
    case Validity::Squeezed: return "an object squeezed past the penetration bound";
  }
  return "unknown";
}

World::World(Scene scene) : scene_(std::move(scene)) {
  installMujocoHandlers();
  mjcf_ = buildSceneMjcf(scene_);
  model_ = loadModelFromXml(mjcf_, "scene '" + scene_.name + "'");
  const mjModel* m = model_.get();

  tcp_site_ = requireId(m, mjOBJ_SITE, "tcp");
  for (int j = 0; j < panda::kDof; ++j) {
    const int id = requireId(m, mjOBJ_JOINT, fmt::format("joint{}", j + 1));
    robot_qpos_.push_back(m->jnt_qposadr[id]);
    robot_dof_.push_back(m->jnt_dofadr[id]);
  }
  for (int i = 0; i < numObjects(); ++i) {
    const int jx = requireId(m, mjOBJ_JOINT, fmt::format("obj{}_x", i));
    object_qpos_.push_back(m->jnt_qposadr[jx]);
    object_dof_.push_back(m->jnt_dofadr[jx]);
    object_body_.push_back(requireId(m, mjOBJ_BODY, objectBodyName(i)));
  }

  // Classify geoms once so that contact checks are table lookups.
  geom_role_.assign(m->ngeom, GeomRole::Other);
  geom_object_.assign(m->ngeom, -1);
  const int robot_root = requireId(m, mjOBJ_BODY, "robot_base");
  const int table = requireId(m, mjOBJ_GEOM, "table");
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    if (g == table) {
      geom_role_[g] = GeomRole::Table;
      continue;
    }
    if (m->geom_contype[g] == kBitObstacle) geom_role_[g] = GeomRole::Obstacle;
    for (int i = 0; i < numObjects(); ++i)
      if (b == object_body_[i]) geom_role_[g] = GeomRole::Object, geom_object_[g] = i;
    while (b > 0 && b != robot_root) b = m->body_parentid[b];
    if (b == robot_root) geom_role_[g] = GeomRole::Robot;
  }

  // The arm alone: the scene without objects, obstacles or goal markers. Its joints and geoms are
  // found by name (their ids differ from the full model's: world geoms come first there).
  Scene arm = scene_;
  arm.objects.clear(), arm.obstacles.clear(), arm.goal_regions.clear();
  arm_model_ = loadModelFromXml(buildSceneMjcf(arm), "arm of scene '" + scene_.name + "'");
  for (int j = 0; j < panda::kDof; ++j)
    arm_qpos_.push_back(arm_model_->jnt_qposadr[requireId(arm_model_.get(), mjOBJ_JOINT, fmt::format("joint{}", j + 1))]);
  // World geoms (table, obstacles, markers) come first, so arm geom ids differ: match by name.
  for (int g = 0; g < m->ngeom; ++g) {
    if (geom_role_[g] != GeomRole::Robot) continue;
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (!name) throw MujocoError(fmt::format("arm geom {} has no name", g));
    arm_geoms_.push_back(requireId(arm_model_.get(), mjOBJ_GEOM, name));
  }

  // The robot-pairs model: a geom pair collides when (contype_a & conaffinity_b) or (contype_b &
  // conaffinity_a). Robot geoms keep their bits; every other geom gets contype 0 and, if it could
  // collide with some robot geom, conaffinity = that robot geom's contype bits: pairs of non-robot
  // geoms then never collide, and robot pairs collide exactly as before. The kinematic tree, sizes
  // and margins are the same, so an mjData of model_ serves both.
  mujocoCall(nullptr, "mj_copyModel", [&] { robot_pairs_model_.reset(mj_copyModel(nullptr, m)); });
  if (!robot_pairs_model_) throw MujocoError("mj_copyModel failed");
  int robot_contype = 0, robot_conaffinity = 0;
  for (int g = 0; g < m->ngeom; ++g)
    if (geom_role_[g] == GeomRole::Robot) robot_contype |= m->geom_contype[g], robot_conaffinity |= m->geom_conaffinity[g];
  for (int g = 0; g < m->ngeom; ++g) {
    if (geom_role_[g] == GeomRole::Robot) continue;
    const bool meets_robot = (m->geom_contype[g] & robot_conaffinity) || (robot_contype & m->geom_conaffinity[g]);
    robot_pairs_model_->geom_contype[g] = 0;
    robot_pairs_model_->geom_conaffinity[g] = meets_robot ? robot_contype : 0;
  }
}

MjDataPtr World::makeData() const { return makeDataFor(model_.get()); }

void World::loadState(const State& q, mjData* d) const {
  const mjModel* m = model_.get();
  if (q.numObjects() != numObjects())
    throw std::invalid_argument(fmt::format("state has {} objects, the world {}", q.numObjects(), numObjects()));
  d->time = 0;
  mju_zero(d->qvel, m->nv);
  mju_zero(d->qacc_warmstart, m->nv);
  mju_zero(d->qfrc_applied, m->nv);
  mju_zero(d->xfrc_applied, 6 * m->nbody);
  if (m->nu) mju_zero(d->ctrl, m->nu);
  std::memset(d->warning, 0, sizeof(d->warning));
  const panda::Joints r = q.robot();
  for (int j = 0; j < panda::kDof; ++j) d->qpos[robot_qpos_[j]] = r[j];
  for (int i = 0; i < numObjects(); ++i) {
    const Pose2 p = q.object(i);
    const Twist2 v = q.objectVelocity(i);
    mjtNum* qp = d->qpos + object_qpos_[i];
    mjtNum* qv = d->qvel + object_dof_[i];
    qp[0] = p.x, qp[1] = p.y, qp[2] = p.yaw;
    qv[0] = v.vx, qv[1] = v.vy, qv[2] = v.omega;
  }
  mujocoCall(d, "mj_kinematics", [&] { mj_kinematics(m, d); });
}

State World::readState(const mjData* d) const {
  State q(numObjects());
  panda::Joints r;
  for (int j = 0; j < panda::kDof; ++j) r[j] = d->qpos[robot_qpos_[j]];
  q.setRobot(r);
  for (int i = 0; i < numObjects(); ++i) {
    const mjtNum* qp = d->qpos + object_qpos_[i];
    const mjtNum* qv = d->qvel + object_dof_[i];
    q.setObject(i, {qp[0], qp[1], qp[2]});
    q.setObjectVelocity(i, {qv[0], qv[1], qv[2]});
  }
  return q;
}

State World::initialState() const {
  if (!scene_.robot.initial_joints)
    throw std::invalid_argument("scene '" + scene_.name + "': robot.initial_joints is not set");
  State q(numObjects());
  q.setRobot(*scene_.robot.initial_joints);
  for (int i = 0; i < numObjects(); ++i) q.setObject(i, scene_.objects[i].pose);
  return q;
}

bool World::onTable(double x, double y) const {
  const TableSpec& t = scene_.table;
  return std::abs(x - t.center_x) <= t.size_x / 2 && std::abs(y - t.center_y) <= t.size_y / 2;
}

ContactSummary World::summarizeContacts(const mjData* d) const {
  ContactSummary s;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    GeomRole a = geom_role_[con.geom1], b = geom_role_[con.geom2];
    int obj = geom_object_[con.geom1] >= 0 ? geom_object_[con.geom1] : geom_object_[con.geom2];
    if ((a == GeomRole::Object || b == GeomRole::Object) && a != GeomRole::Table && b != GeomRole::Table) {
      // The contacts of one geom pair are adjacent (one narrow-phase call makes them all).
      const bool new_pair = c == 0 || d->contact[c - 1].geom1 != con.geom1 || d->contact[c - 1].geom2 != con.geom2;
      s.object_contact_pairs += new_pair ? 1 : 0;
      s.deepest_object_penetration = std::max(s.deepest_object_penetration, -con.dist);
    }
    if (b == GeomRole::Robot) std::swap(a, b);
    if (a != GeomRole::Robot) continue;
    Validity v = Validity::Valid;
    switch (b) {
      case GeomRole::Robot: v = Validity::SelfCollision; break;
      case GeomRole::Table: v = Validity::RobotTable; break;
      case GeomRole::Obstacle: v = Validity::RobotObstacle; break;
      case GeomRole::Object:
        s.robot_touches_object = true;
        s.touched_objects.push_back(obj);
        break;
      case GeomRole::Other: break;
    }
    if (s.validity == Validity::Valid) s.validity = v;
  }
  std::sort(s.touched_objects.begin(), s.touched_objects.end());
  s.touched_objects.erase(std::unique(s.touched_objects.begin(), s.touched_objects.end()), s.touched_objects.end());
  return s;
}

ContactSummary World::summarizeStep(const mjData* d) const {
  ContactSummary s = summarizeContacts(d);
  if (s.validity == Validity::Valid) s.validity = checkPositions(d);
  return s;
}

std::vector<ObjectContact> World::objectContacts(const mjData* d, int object) const {
  return contactsOfObject(model_.get(), d, geom_object_, object);
}

std::vector<ObjectContact> contactsOfObject(const mjModel* m, const mjData* d, const std::vector<int>& geom_object,
                                            int object) {
  std::vector<ObjectContact> out;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const bool first = geom_object[con.geom1] == object, second = geom_object[con.geom2] == object;
    if (first == second) continue;  // not the object's (or one of its geoms against another)
    const int other = first ? con.geom2 : con.geom1;
    const char* name = mj_id2name(m, mjOBJ_GEOM, other);
    mjtNum f[6];
    mj_contactForce(m, d, c, f);  // contact frame: normal, then the two tangents
    // con.frame's first row is the normal from geom1 to geom2.
    const double sign = first ? 1.0 : -1.0;
    out.push_back({name ? name : fmt::format("geom {}", other), -con.dist, f[0], std::hypot(f[1], f[2]),
                   {sign * con.frame[0], sign * con.frame[1], sign * con.frame[2]}});
  }
  return out;
}

Validity World::checkPositions(const mjData* d) const {
  for (int j = 0; j < panda::kDof; ++j) {
    const double qj = d->qpos[robot_qpos_[j]];
    if (qj < panda::kJointLower[j] || qj > panda::kJointUpper[j]) return Validity::JointLimit;
  }
  for (int i = 0; i < numObjects(); ++i) {
    const mjtNum* qp = d->qpos + object_qpos_[i];
    if (!onTable(qp[0], qp[1])) return Validity::ObjectOffTable;
    // Where it will come to rest if nothing touches it: a push that sends an object sliding off the
    // edge has pushed it off, although its centre is still on the table when the push ends.
    const int dof = object_dof_[i];
    const double x = qp[0] + coastingDistance(dof, d->qvel[dof]), y = qp[1] + coastingDistance(dof + 1, d->qvel[dof + 1]);
    if (!onTable(x, y)) return Validity::ObjectOffTable;
  }
  return Validity::Valid;
}

// m dv/dt = -F sign(v) - c v on a slide joint with friction loss F and damping c, from speed v to 0:
// d = m v^2 / (2 F) without damping, else (m / c) (v - (F / c) ln(1 + c v / F)); signed as v.
double World::coastingDistance(int dof, double v) const {
  const mjModel* m = model_.get();
  const double speed = std::abs(v);
  if (speed == 0) return 0;
  const double mass = m->body_mass[m->dof_bodyid[dof]] + m->dof_armature[dof];
  const double f = m->dof_frictionloss[dof], c = m->dof_damping[dof];
  double distance = 0;
  if (c <= 0) distance = f > 0 ? mass * speed * speed / (2 * f) : std::numeric_limits<double>::infinity();
  else distance = f > 0 ? (mass / c) * (speed - (f / c) * std::log1p(c * speed / f)) : mass * speed / c;
  return v > 0 ? distance : -distance;
}

int World::objectOffTable(const State& q) const {
  for (int i = 0; i < q.numObjects(); ++i) {
    const Pose2 rest = coastingRest(q, i);
    if (!onTable(q.object(i).x, q.object(i).y) || !onTable(rest.x, rest.y)) return i;
  }
  return -1;
}

Pose2 World::coastingRest(const State& q, int i) const {
  const Pose2 p = q.object(i);
  const Twist2 v = q.objectVelocity(i);
  return {p.x + coastingDistance(object_dof_[i], v.vx), p.y + coastingDistance(object_dof_[i] + 1, v.vy), p.yaw};
}

std::string World::describeOffTable(const State& q) const {
  const int i = objectOffTable(q);
  if (i < 0) return "";
  const Pose2 p = q.object(i);
  return fmt::format("object {} '{}' at ({:.3f}, {:.3f}) {} the table", i, scene_.objects[i].id, p.x, p.y,
                     onTable(p.x, p.y) ? "is sliding off" : "is off");
}

Validity World::validity(const State& q, mjData* scratch) const {
  loadState(q, scratch);
  const Validity positions = checkPositions(scratch);
  if (positions != Validity::Valid) return positions;
  return collide(scratch).validity;
}

bool World::robotInCollision(const State& q, mjData* scratch) const {
  loadState(q, scratch);
  const ContactSummary s = collide(scratch);
  return s.validity != Validity::Valid || s.robot_touches_object;
}

ContactSummary World::collide(mjData* d) const {
  mujocoCall(d, "mj_collision", [&] { mj_collision(model_.get(), d); });
  checkSimulationWarnings(d);
  return summarizeContacts(d);
}

std::vector<World::NearPoint> World::robotObjectsWithin(const mjData* d, double margin) const {
  const mjModel* m = model_.get();
  const mjModel* pairs = robot_pairs_model_.get();
  std::vector<NearPoint> found;
  mjContact buffer[mjMAXCONPAIR];
  for (int r = 0; r < m->ngeom; ++r) {
    if (!isRobotGeom(r)) continue;
    for (int o = 0; o < m->ngeom; ++o) {
      if (!isObjectGeom(o)) continue;
      if (!(pairs->geom_contype[r] & pairs->geom_conaffinity[o]) && !(pairs->geom_contype[o] & pairs->geom_conaffinity[r]))
        continue;
      // Bounding spheres first: most pairs are far apart.
      const mjtNum* a = d->geom_xpos + 3 * r;
      const mjtNum* b = d->geom_xpos + 3 * o;
      const double reach = m->geom_rbound[r] + m->geom_rbound[o] + margin;
      if ((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]) > reach * reach)
        continue;
      if (m->geom_type[r] == mjGEOM_BOX && m->geom_type[o] == mjGEOM_BOX) {
        const BoxSeparation s = boxSeparation(a, d->geom_xmat + 9 * r, m->geom_size + 3 * r, b, d->geom_xmat + 9 * o,
                                              m->geom_size + 3 * o);
        if (s.gap < margin) found.push_back({r, o, s.gap, s.axis});
        continue;
      }
      // MuJoCo's table is filled for type1 <= type2 and its functions expect the geoms in that order.
      const bool robot_first = m->geom_type[r] <= m->geom_type[o];
      const int g1 = robot_first ? r : o, g2 = robot_first ? o : r;
      mjfCollision collide = mjCOLLISIONFUNC[m->geom_type[g1]][m->geom_type[g2]];
      if (!collide) continue;
      const int n = collide(m, d, buffer, g1, g2, margin);
      for (int i = 0; i < n; ++i) {
        // The normal points from geom1 to geom2.
        const double sign = robot_first ? -1 : 1;
        const mjtNum* f = buffer[i].frame;
        found.push_back({r, o, buffer[i].dist, {sign * f[0], sign * f[1], sign * f[2]}});
      }
    }
  }
  return found;
}

ContactSummary World::collideRobot(mjData* d) const {
  mujocoCall(d, "mj_collision", [&] { mj_collision(robot_pairs_model_.get(), d); });
  checkSimulationWarnings(d);
  return summarizeContacts(d);
}

}  // namespace kdrrf
