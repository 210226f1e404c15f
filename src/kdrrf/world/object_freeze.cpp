#include "kdrrf/world/object_freeze.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kdrrf/world/box_separation.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {
namespace {

// m: how much nearer than MuJoCo's contact distance (the pair's margin) a lower bound must keep
// two geoms to count them apart, so that rounding in either test cannot hide a contact.
constexpr double kContactGuard = 1e-5;

bool canCollide(const mjModel* m, int a, int b) {
  return (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
}

}  // namespace

ObjectFreeze::ObjectFreeze(const World& world, double reach_margin_m, double chain)
    : world_(world), reach_margin_m_(reach_margin_m), chain_(chain) {
  const mjModel* m = world.model();
  mujocoCall(nullptr, "mj_copyModel", [&] { model_.reset(mj_copyModel(nullptr, m)); });
  if (!model_) throw MujocoError("mj_copyModel failed");
  const int n = world.numObjects();
  object_geoms_.resize(n);
  enclosing_half_.resize(m->ngeom);
  for (int g = 0; g < m->ngeom; ++g) {
    const mjtNum* s = m->geom_size + 3 * g;
    const double r = m->geom_rbound[g];
    switch (m->geom_type[g]) {
      case mjGEOM_BOX:
      case mjGEOM_ELLIPSOID: enclosing_half_[g] = {s[0], s[1], s[2]}; break;
      case mjGEOM_CAPSULE: enclosing_half_[g] = {s[0], s[0], s[1] + s[0]}; break;
      case mjGEOM_CYLINDER: enclosing_half_[g] = {s[0], s[0], s[1]}; break;
      default: enclosing_half_[g] = {r, r, r}; break;  // a sphere, a mesh: the bounding sphere's cube
    }
  }
  for (int i = 0; i < n; ++i)
    for (int g = 0; g < m->ngeom; ++g)
      if (world.isObjectGeom(g) && m->geom_bodyid[g] == world.objectBody(i) && (m->geom_contype[g] || m->geom_conaffinity[g]))
        object_geoms_[i].push_back(g);
  for (int g = 0; g < m->ngeom; ++g) {
    const bool meets_object = std::any_of(object_geoms_.begin(), object_geoms_.end(), [&](const std::vector<int>& gs) {
      return std::any_of(gs.begin(), gs.end(), [&](int o) { return canCollide(m, g, o); });
    });
    if (!meets_object) continue;
    if (world.isRobotGeom(g)) robot_geoms_.push_back(g);
    else if (world.isStaticGeom(g)) static_geoms_.push_back(g);
  }
  frozen_.assign(n, 0);
  frozen_box_.resize(n);
}

double ObjectFreeze::gapLowerBound(const mjData* d, int a, int b) const {
  const mjModel* m = model_.get();
  const mjtNum* pa = d->geom_xpos + 3 * a;
  const mjtNum* pb = d->geom_xpos + 3 * b;
  const double centres = std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                                   (pa[2] - pb[2]) * (pa[2] - pb[2]));
  const double spheres = centres - m->geom_rbound[a] - m->geom_rbound[b];
  if (spheres > 0) return spheres;  // already apart; the boxes' gap is no smaller
  return boxSeparation(pa, d->geom_xmat + 9 * a, enclosing_half_[a].data(), pb, d->geom_xmat + 9 * b,
                       enclosing_half_[b].data())
      .gap;
}

double ObjectFreeze::objectGap(const mjData* d, int i, int g) const {
  const mjModel* m = model_.get();
  double gap = std::numeric_limits<double>::infinity();
  for (const int o : object_geoms_[i])
    gap = std::min(gap, gapLowerBound(d, o, g) - std::max(m->geom_margin[o], m->geom_margin[g]) - kContactGuard);
  return gap;
}

int ObjectFreeze::freezeUnreachable(const mjData* d, const Twist2& v, double duration) {
  const int n = world_.numObjects();
  // Live: an object within the push's reach (the tool's travel, plus the turn's sweep at a robot
  // geom's distance from the tool, plus the reach margin), a moving one, and one touching an
  // obstacle or another object (soft contacts push). What a pushed object then pushes is predicted
  // only with freeze_chain; threatened() finds it either way.
  const mjtNum* tcp = d->site_xpos + 3 * world_.tcpSite();
  const double travel = std::hypot(v.vx, v.vy) * duration + reach_margin_m_;
  const double turn = std::abs(v.omega) * duration;
  // left[i]: how much of the push's travel is left when it reaches object i (negative: it does not).
  constexpr double kNever = -std::numeric_limits<double>::infinity();
  std::vector<double> left(n, kNever);
  std::vector<double> gap(static_cast<size_t>(n) * n, std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const mjtNum* qv = d->qvel + world_.objectDof(i);
    if (qv[0] != 0 || qv[1] != 0 || qv[2] != 0 ||
        std::any_of(static_geoms_.begin(), static_geoms_.end(), [&](int g) { return objectGap(d, i, g) < 0; }))
      left[i] = travel;
    for (const int r : robot_geoms_) {
      const mjtNum* p = d->geom_xpos + 3 * r;
      const double lever = std::hypot(p[0] - tcp[0], p[1] - tcp[1]) + model_->geom_rbound[r];
      left[i] = std::max(left[i], travel + turn * lever - objectGap(d, i, r));
    }
    for (int j = i + 1; j < n; ++j) {
      double g = std::numeric_limits<double>::infinity();
      for (const int o : object_geoms_[j]) g = std::min(g, objectGap(d, i, o));
      gap[i * n + j] = gap[j * n + i] = g;
    }
  }
  // With freeze_chain: a pushed object passes that share of what is left on, less the gap to the
  // next (Dijkstra over the gaps, the most travel left first).
  std::vector<char> done(n, 0);
  for (int round = 0; round < n && chain_ > 0; ++round) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (!done[i] && left[i] >= 0 && (best < 0 || left[i] > left[best])) best = i;
    if (best < 0) break;
    done[best] = 1;
    for (int j = 0; j < n; ++j)
      if (!done[j]) left[j] = std::max(left[j], chain_ * left[best] - std::max(0.0, gap[best * n + j]));
  }
  std::vector<char> live(n, 0);
  for (int i = 0; i < n; ++i) {
    live[i] = live[i] || left[i] >= 0;
    for (int j = i + 1; j < n; ++j)
      if (gap[i * n + j] < 0) live[i] = live[j] = 1;  // touching objects push each other
  }
  apply(live);
  // The frozen objects' boxes: they do not move, so they are computed once per rollout.
  for (int i = 0; i < n; ++i)
    if (frozen_[i]) frozen_box_[i] = objectBox(d, i);
  return frozen_count_;
}

int ObjectFreeze::thaw(const std::vector<int>& objects) {
  std::vector<char> live(frozen_.size());
  for (size_t i = 0; i < frozen_.size(); ++i) live[i] = !frozen_[i];
  for (const int i : objects) live[i] = 1;
  apply(live);
  return frozen_count_;
}

void ObjectFreeze::thawAll() { apply(std::vector<char>(frozen_.size(), 1)); }

void ObjectFreeze::apply(const std::vector<char>& live) {
  for (size_t i = 0; i < live.size(); ++i)
    if (static_cast<bool>(frozen_[i]) == static_cast<bool>(live[i])) setFrozen(static_cast<int>(i), !live[i]);
}

void ObjectFreeze::setFrozen(int object, bool frozen) {
  const mjModel* m = world_.model();  // the unfrozen values
  for (const int g : object_geoms_[object]) {
    model_->geom_contype[g] = frozen ? 0 : m->geom_contype[g];
    model_->geom_conaffinity[g] = frozen ? 0 : m->geom_conaffinity[g];
  }
  const int dof = world_.objectDof(object);
  for (int k = 0; k < 3; ++k) model_->dof_frictionloss[dof + k] = frozen ? 0 : m->dof_frictionloss[dof + k];
  // Out of the collision driver's body-pair loop too: every body is paired with the world's geoms.
  const int body = world_.objectBody(object);
  model_->body_geomnum[body] = frozen ? 0 : m->body_geomnum[body];
  frozen_count_ += frozen ? 1 : -1;
  frozen_[object] = frozen;
}

ObjectFreeze::Aabb ObjectFreeze::geomBox(const mjData* d, int g) const {
  // The enclosing box's extent along each world axis: sum_k h_k |R_ik|, plus the contact distance.
  const mjtNum* mat = d->geom_xmat + 9 * g;
  const mjtNum* pos = d->geom_xpos + 3 * g;
  const auto& h = enclosing_half_[g];
  const double pad = model_->geom_margin[g] + kContactGuard;
  Aabb box;
  for (int a = 0; a < 3; ++a) {
    const double e = h[0] * std::abs(mat[3 * a]) + h[1] * std::abs(mat[3 * a + 1]) + h[2] * std::abs(mat[3 * a + 2]) + pad;
    box.lo[a] = pos[a] - e, box.hi[a] = pos[a] + e;
  }
  return box;
}

ObjectFreeze::Aabb ObjectFreeze::objectBox(const mjData* d, int i) const {
  Aabb box{{1e300, 1e300, 1e300}, {-1e300, -1e300, -1e300}};
  for (const int g : object_geoms_[i]) {
    const Aabb b = geomBox(d, g);
    for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], b.lo[a]), box.hi[a] = std::max(box.hi[a], b.hi[a]);
  }
  return box;
}

std::vector<int> ObjectFreeze::threatened(const mjData* d) const {
  std::vector<int> out;
  if (frozen_count_ == 0) return out;
  const int n = world_.numObjects();
  // The live geoms that could touch an object, with their boxes at d's kinematics.
  movers_.clear();
  for (const int r : robot_geoms_) movers_.push_back({r, geomBox(d, r)});
  for (int i = 0; i < n; ++i)
    if (!frozen_[i])
      for (const int g : object_geoms_[i]) movers_.push_back({g, geomBox(d, g)});
  for (int f = 0; f < n; ++f) {
    if (!frozen_[f]) continue;
    const Aabb& fb = frozen_box_[f];
    const bool near = std::any_of(movers_.begin(), movers_.end(), [&](const Mover& mv) {
      for (int a = 0; a < 3; ++a)
        if (mv.box.hi[a] < fb.lo[a] || fb.hi[a] < mv.box.lo[a]) return false;  // boxes apart
      return objectGap(d, f, mv.geom) < 0;
    });
    if (near) out.push_back(f);
  }
  return out;
}

}  // namespace kdrrf
