#include "kdrrf/world/free_space_check.h"

#include <algorithm>
#include <cmath>

#include "kdrrf/world/kinematics.h"

namespace kdrrf {
namespace {

bool bitsMeet(const mjModel* m, int a, int b) {
  return (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
}

// Whether MuJoCo's collision filter lets bodies a and b collide: not one welded body, not parent and
// child (unless the parent is welded to the world; opt-out flag honoured), not excluded.
bool bodiesMayCollide(const mjModel* m, int a, int b) {
  const int wa = m->body_weldid[a], wb = m->body_weldid[b];
  if (wa == wb) return false;
  const int pa = m->body_weldid[m->body_parentid[wa]], pb = m->body_weldid[m->body_parentid[wb]];
  const bool filter_parent = !(m->opt.disableflags & mjDSBL_FILTERPARENT);
  if (filter_parent && wa != 0 && wb != 0 && (wa == pb || wb == pa)) return false;
  for (int e = 0; e < m->nexclude; ++e) {
    // mjmodel.h: (body1 + 1) << 16 + body2 + 1.
    const int sig = m->exclude_signature[e];
    if (sig == ((a + 1) << 16) + b + 1 || sig == ((b + 1) << 16) + a + 1) return false;
  }
  return true;
}

using Vec3 = std::array<double, 3>;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// Squared distance between segments p0 + s u and q0 + t v, s, t in [0, 1] (the closest points by
// clamping the unconstrained solution, then each parameter against the other's clamp).
double segmentDistance2(const Vec3& p0, const Vec3& u, const Vec3& q0, const Vec3& v) {
  const Vec3 w = sub(p0, q0);
  const double a = dot(u, u), b = dot(u, v), c = dot(v, v), d = dot(u, w), e = dot(v, w);
  const double den = a * c - b * b;
  double s = den > 1e-14 ? std::clamp((b * e - c * d) / den, 0.0, 1.0) : 0.0;
  double t = c > 1e-14 ? (b * s + e) / c : 0.0;
  if (t < 0 || t > 1) {
    t = std::clamp(t, 0.0, 1.0);
    s = a > 1e-14 ? std::clamp((b * t - d) / a, 0.0, 1.0) : 0.0;
  }
  const Vec3 diff = {w[0] + s * u[0] - t * v[0], w[1] + s * u[1] - t * v[1], w[2] + s * u[2] - t * v[2]};
  return dot(diff, diff);
}

}  // namespace

FreeSpaceCheck::FreeSpaceCheck(const World& world) : world_(world), full_data_(world.makeData()) {
  mujocoCall(nullptr, "mj_makeData", [&] { arm_data_.reset(mj_makeData(world.armModel())); });
  if (!arm_data_) throw MujocoError("mj_makeData failed");
  const mjModel* m = world.model();
  for (int g = 0; g < m->ngeom; ++g)
    if (world.canTouchRobot(g)) static_geoms_.push_back(g);
  // Arm geoms and their self pairs, in the arm model. A superset of the pairs MuJoCo tests would
  // only cost time; a subset would be wrong, and the comparison test against the full check
  // guards it.
  const mjModel* am = world.armModel();
  for (int a : world.armGeoms())
    if (am->geom_contype[a] || am->geom_conaffinity[a]) arm_geoms_.push_back(a);
  for (size_t i = 0; i < arm_geoms_.size(); ++i)
    for (size_t k = i + 1; k < arm_geoms_.size(); ++k) {
      const int a = arm_geoms_[i], b = arm_geoms_[k];
      if (bitsMeet(am, a, b) && bodiesMayCollide(am, am->geom_bodyid[a], am->geom_bodyid[b]))
        self_pairs_.push_back({static_cast<int>(i), static_cast<int>(k)});
    }
  boxes_.resize(static_geoms_.size());
  volumes_.resize(arm_geoms_.size());
}

void FreeSpaceCheck::setObstacles(const State& q) {
  world_.loadState(q, full_data_.get());
  const mjModel* m = world_.model();
  const mjData* d = full_data_.get();
  for (size_t k = 0; k < static_geoms_.size(); ++k) {
    const int g = static_geoms_[k];
    Box& b = boxes_[k];
    for (int i = 0; i < 3; ++i) b.centre[i] = d->geom_xpos[3 * g + i];
    if (m->geom_type[g] == mjGEOM_BOX) {
      for (int i = 0; i < 3; ++i) b.half[i] = m->geom_size[3 * g + i];
      for (int i = 0; i < 9; ++i) b.rot[i] = d->geom_xmat[9 * g + i];
    } else {
      // Any other shape: the cube around its bounding sphere.
      b.half = {m->geom_rbound[g], m->geom_rbound[g], m->geom_rbound[g]};
      b.rot = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    }
    b.margin = m->geom_margin[g];
    b.is_object = world_.isObjectGeom(g);
  }
}

// Squared distance from point c to the box (0 inside).
double FreeSpaceCheck::Box::distance2(const double* c) const {
  const double dx = c[0] - centre[0], dy = c[1] - centre[1], dz = c[2] - centre[2];
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    // Coordinate along the box's axis i (column i of its rotation), beyond the face if outside.
    const double p = dx * rot[i] + dy * rot[3 + i] + dz * rot[6 + i];
    const double out = std::abs(p) - half[i];
    if (out > 0) d2 += out * out;
  }
  return d2;
}

void FreeSpaceCheck::placeArm(const panda::Joints& q) {
  const mjModel* am = world_.armModel();
  mjData* ad = arm_data_.get();
  for (int j = 0; j < panda::kDof; ++j) ad->qpos[world_.armQpos(j)] = q[j];
  mujocoCall(ad, "mj_kinematics", [&] { mj_kinematics(am, ad); });
  for (size_t k = 0; k < arm_geoms_.size(); ++k) {
    const int a = arm_geoms_[k];
    ArmVolume& v = volumes_[k];
    const double* c = ad->geom_xpos + 3 * a;
    v.centre = {c[0], c[1], c[2]};
    v.reach = am->geom_rbound[a] + am->geom_margin[a];
    v.capsule = am->geom_type[a] == mjGEOM_CAPSULE;
    if (!v.capsule) continue;
    // Capsule: the segment along the geom's z axis (column 2 of xmat), half length size[1].
    const double* R = ad->geom_xmat + 9 * a;
    const double h = am->geom_size[3 * a + 1];
    v.radius = am->geom_size[3 * a] + am->geom_margin[a];
    v.half_length = h;
    v.axis = {R[2] * h, R[5] * h, R[8] * h};
  }
}

bool FreeSpaceCheck::meetsBox(const ArmVolume& v, const Box& b) const {
  const double reach = v.reach + b.margin;
  if (b.distance2(v.centre.data()) > reach * reach) return false;
  if (!v.capsule) return true;
  // Refined: the capsule lies in three spheres of radius r + h / 2 at its ends and middle.
  const double r = v.radius + v.half_length / 2 + b.margin;
  for (const double s : {-1.0, 0.0, 1.0}) {
    const double p[3] = {v.centre[0] + s * v.axis[0], v.centre[1] + s * v.axis[1], v.centre[2] + s * v.axis[2]};
    if (b.distance2(p) <= r * r) return true;
  }
  return false;
}

bool FreeSpaceCheck::meetsArm(const ArmVolume& a, const ArmVolume& b) const {
  const Vec3 d = sub(a.centre, b.centre);
  const double reach = a.reach + b.reach;
  if (dot(d, d) > reach * reach) return false;
  if (!a.capsule || !b.capsule) return true;
  // Two capsules: exact distance between their segments.
  const Vec3 pa = sub(a.centre, a.axis), pb = sub(b.centre, b.axis);
  const Vec3 ua = {2 * a.axis[0], 2 * a.axis[1], 2 * a.axis[2]}, ub = {2 * b.axis[0], 2 * b.axis[1], 2 * b.axis[2]};
  const double r = a.radius + b.radius;
  // A hair of slack for rounding: a pair this close goes to the full check.
  return segmentDistance2(pa, ua, pb, ub) <= r * r + 1e-12;
}

bool FreeSpaceCheck::volumesMeet(const panda::Joints& q, bool& object_only) {
  placeArm(q);
  object_only = true;
  bool meet = false;
  for (const ArmVolume& v : volumes_)
    for (const Box& b : boxes_) {
      if (!meetsBox(v, b)) continue;
      meet = true;
      if (!b.is_object) {
        object_only = false;
        return true;
      }
    }
  for (const auto& [a, b] : self_pairs_)
    if (meetsArm(volumes_[a], volumes_[b])) {
      object_only = false;
      return true;
    }
  return meet;
}

ContactSummary FreeSpaceCheck::fullCheck(const panda::Joints& q) {
  ++full_checks_;
  setArm(world_, full_data_.get(), q);
  return world_.collideRobot(full_data_.get());
}

bool FreeSpaceCheck::isFree(const panda::Joints& q) {
  ++checks_;
  if (!panda::withinLimits(q)) return false;
  bool object_only = false;
  if (!volumesMeet(q, object_only)) return true;
  const ContactSummary s = fullCheck(q);
  return s.validity == Validity::Valid && !s.robot_touches_object;
}

bool FreeSpaceCheck::isValidTouchingObjects(const panda::Joints& q) {
  ++checks_;
  if (!panda::withinLimits(q)) return false;
  bool object_only = false;
  if (!volumesMeet(q, object_only) || object_only) return true;
  return fullCheck(q).validity == Validity::Valid;
}

}  // namespace kdrrf
