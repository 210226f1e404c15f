#include "kdrrf/world/full_world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/mjcf_builder.h"

namespace kdrrf {

int TipWatch::update(const std::vector<int>& tilted, double time) {
  int tipped = -1;
  for (size_t i = 0, k = 0; i < since_.size(); ++i) {
    const bool now = k < tilted.size() && tilted[k] == static_cast<int>(i);
    if (!now) {
      since_[i] = -1;
      continue;
    }
    ++k;
    if (since_[i] < 0) since_[i] = time;
    if (tipped < 0 && time - since_[i] >= FullWorld::kTipHoldS - 1e-9) tipped = static_cast<int>(i);
  }
  return tipped;
}

FullWorld::FullWorld(Scene scene) : scene_(std::move(scene)) {
  installMujocoHandlers();
  mjcf_ = buildSceneMjcf(scene_, {.full_physics = true});
  model_ = loadModelFromXml(mjcf_, "full-physics world of scene '" + scene_.name + "'");
  const mjModel* m = model_.get();
  tcp_site_ = requireId(m, mjOBJ_SITE, "tcp");
  for (int j = 0; j < panda::kDof; ++j) {
    const int id = requireId(m, mjOBJ_JOINT, fmt::format("joint{}", j + 1));
    arm_qpos_[j] = m->jnt_qposadr[id];
    arm_dof_[j] = m->jnt_dofadr[id];
    // The motors are written in joint order, so motor j drives joint j (ctrl[j]).
    if (m->actuator_trnid[2 * requireId(m, mjOBJ_ACTUATOR, fmt::format("motor{}", j + 1))] != id)
      throw MujocoError(fmt::format("motor{} does not drive joint{}", j + 1, j + 1));
  }
  for (int i = 0; i < numObjects(); ++i) {
    const int jnt = requireId(m, mjOBJ_JOINT, fmt::format("obj{}", i));
    object_qpos_.push_back(m->jnt_qposadr[jnt]);
    object_dof_.push_back(m->jnt_dofadr[jnt]);
    object_body_.push_back(requireId(m, mjOBJ_BODY, objectBodyName(i)));
    const int geom = m->body_geomadr[object_body_.back()];
    int pair = -1;
    for (int p = 0; p < m->npair && pair < 0; ++p)
      if (m->pair_geom2[p] == geom && m->geom_type[m->pair_geom1[p]] == mjGEOM_PLANE) pair = p;
    if (pair < 0) throw MujocoError(fmt::format("object {} has no table-top contact pair", i));
    table_pair_.push_back(pair);
  }
  geom_object_.assign(m->ngeom, -1);
  for (int g = 0; g < m->ngeom; ++g)
    for (int i = 0; i < numObjects(); ++i)
      if (m->geom_bodyid[g] == object_body_[i]) geom_object_[g] = i;
  role_.assign(m->ngeom, Role::Other);
  const int robot_root = requireId(m, mjOBJ_BODY, "robot_base");
  const int table = requireId(m, mjOBJ_GEOM, "table");
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    if (g == table) role_[g] = Role::Table;
    else if (m->geom_contype[g] == kBitObstacle) role_[g] = Role::Obstacle;
    else if (b > 0 && m->body_jntnum[b] == 1 && m->jnt_type[m->body_jntadr[b]] == mjJNT_FREE) role_[g] = Role::Object;
    while (b > 0 && b != robot_root) b = m->body_parentid[b];
    if (b == robot_root) role_[g] = Role::Robot;
  }
}

MjDataPtr FullWorld::makeData() const { return makeDataFor(model_.get()); }

void FullWorld::loadState(const State& q, mjData* d) const {
  const mjModel* m = model_.get();
  if (q.numObjects() != numObjects())
    throw std::invalid_argument(fmt::format("state has {} objects, the world {}", q.numObjects(), numObjects()));
  mj_resetData(m, d);
  const panda::Joints r = q.robot();
  for (int j = 0; j < panda::kDof; ++j) d->qpos[arm_qpos_[j]] = r[j];
  for (int i = 0; i < numObjects(); ++i) {
    const Pose2 p = q.object(i);
    const Twist2 v = q.objectVelocity(i);
    mjtNum* qp = d->qpos + object_qpos_[i];
    qp[0] = p.x, qp[1] = p.y, qp[2] = restingHeight(scene_.objects[i]);
    qp[3] = std::cos(p.yaw / 2), qp[4] = 0, qp[5] = 0, qp[6] = std::sin(p.yaw / 2);
    mjtNum* qv = d->qvel + object_dof_[i];
    qv[0] = v.vx, qv[1] = v.vy, qv[5] = v.omega;  // flat: the body's z is the world's
  }
  mujocoCall(d, "mj_kinematics", [&] { mj_kinematics(m, d); });
}

State FullWorld::readState(const mjData* d) const {
  State q(numObjects());
  panda::Joints r;
  for (int j = 0; j < panda::kDof; ++j) r[j] = d->qpos[arm_qpos_[j]];
  q.setRobot(r);
  for (int i = 0; i < numObjects(); ++i) {
    const mjtNum* p = d->qpos + object_qpos_[i];
    const mjtNum* v = d->qvel + object_dof_[i];
    // Yaw of the body's x axis in the plane; the world-frame spin is the body rate rotated by R.
    double mat[9];
    mju_quat2Mat(mat, p + 3);
    const double yaw = std::atan2(mat[3], mat[0]);
    const double omega_z = mat[6] * v[3] + mat[7] * v[4] + mat[8] * v[5];
    q.setObject(i, {p[0], p[1], yaw});
    q.setObjectVelocity(i, {v[0], v[1], omega_z});
  }
  return q;
}

Pose3 FullWorld::objectPose(const mjData* d, int i) const {
  Pose3 p;
  for (int k = 0; k < 7; ++k) p[k] = d->qpos[object_qpos_[i] + k];
  return p;
}

double FullWorld::objectTilt(const mjData* d, int i) const {
  const mjtNum zz = d->xmat[9 * object_body_[i] + 8];  // the body z axis' world z component
  return std::acos(std::clamp(zz, -1.0, 1.0));
}

std::string FullWorld::describeTip(const mjData* d, int i) const {
  const mjtNum* p = d->qpos + object_qpos_[i];
  return fmt::format("object {} '{}' tipped over ({:.0f} deg) at ({:.3f}, {:.3f})", i, scene_.objects[i].id,
                     objectTilt(d, i) * 180 / kPi, p[0], p[1]);
}

FullStepCheck FullWorld::checkStep(const mjData* d) const {
  FullStepCheck c;
  for (int k = 0; k < d->ncon; ++k) {
    Role a = role_[d->contact[k].geom1], b = role_[d->contact[k].geom2];
    if (b == Role::Robot) std::swap(a, b);
    if (a != Role::Robot) continue;
    Validity v = Validity::Valid;
    if (b == Role::Robot) v = Validity::SelfCollision;
    else if (b == Role::Table) v = Validity::RobotTable;
    else if (b == Role::Obstacle) v = Validity::RobotObstacle;
    else if (b == Role::Object) c.robot_touches_object = true;
    if (c.validity == Validity::Valid) c.validity = v;
  }
  for (int j = 0; j < panda::kDof && c.validity == Validity::Valid; ++j) {
    const double qj = d->qpos[arm_qpos_[j]];
    if (qj < panda::kJointLower[j] || qj > panda::kJointUpper[j]) c.validity = Validity::JointLimit;
  }
  const TableSpec& t = scene_.table;
  for (int i = 0; i < numObjects(); ++i) {
    const mjtNum* p = d->qpos + object_qpos_[i];
    const bool on_top = std::abs(p[0] - t.center_x) <= t.size_x / 2 && std::abs(p[1] - t.center_y) <= t.size_y / 2;
    const double drop = restingHeight(scene_.objects[i]) - p[2];
    if ((!on_top || drop > kFallDepth) && c.object_lost < 0) {
      c.object_lost = i;
      c.lost = fmt::format("object {} '{}' left the table at ({:.3f}, {:.3f}, {:.3f})", i, scene_.objects[i].id, p[0],
                           p[1], p[2]);
    }
    if (!on_top) c.off_table.push_back(i);
    if (objectTilt(d, i) > kTipAngle) c.tilted.push_back(i);
  }
  return c;
}

void FullWorld::releaseFromTable(int i) {
  // A contact is made where the distance is below the pair's margin; none is below -1 km.
  model_.get()->pair_margin[table_pair_.at(i)] = -1e3;
}

Eigen::Vector3d FullWorld::armContactForce(const mjData* d) const {
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int k = 0; k < d->ncon; ++k) {
    const mjContact& con = d->contact[k];
    const bool first = isRobotGeom(con.geom1), second = isRobotGeom(con.geom2);
    if (first == second) continue;  // not the arm's, or the arm against itself
    mjtNum f[6];
    mj_contactForce(model_.get(), d, k, f);
    // f is in the contact frame (rows of con.frame: normal, then tangents), acting on geom2.
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    for (int r = 0; r < 3; ++r)
      for (int a = 0; a < 3; ++a) world[a] += con.frame[3 * r + a] * f[r];
    total += second ? world : Eigen::Vector3d(-world);
  }
  return total;
}

std::vector<int> FullWorld::armTouchedObjects(const mjData* d) const {
  std::vector<int> out;
  for (int k = 0; k < d->ncon; ++k) {
    const mjContact& con = d->contact[k];
    if (isRobotGeom(con.geom1) && geom_object_[con.geom2] >= 0) out.push_back(geom_object_[con.geom2]);
    if (isRobotGeom(con.geom2) && geom_object_[con.geom1] >= 0) out.push_back(geom_object_[con.geom1]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace kdrrf
