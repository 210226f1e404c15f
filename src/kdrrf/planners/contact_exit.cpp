#include "kdrrf/planners/contact_exit.h"

#include <algorithm>
#include <cmath>

#include "kdrrf/model/box_projection.h"
#include "kdrrf/planners/tool_line.h"
#include "kdrrf/world/kinematics.h"

namespace kdrrf {
namespace {

constexpr double kMaxWaypointJump = 0.3;
// transit_upright_recovery (uprightNearby): the longest joint-space line it takes (rad), and how far inside
// every limit its end keeps the arm (rad): farther than the full executor's servo, which holds its
// reference 0.02 rad inside them (FullExecutor), so that the servo can follow the line to its end.
constexpr double kRecoveryJump = 0.5;
constexpr double kRecoveryLimitMargin = 0.05;
// The separation's widest directions: how much farther than its length a near object is heeded
// (m), and how many directions are tried before it gives up.
constexpr double kSeparationMargin = 0.001;
constexpr size_t kSeparationTries = 8;
// The least opening (cos of the angle to a contact normal) a separation may have where none opens
// every contact as fast as it slips: a tenth of its speed.
constexpr double kMinOpening = 0.1;

}  // namespace

std::pair<Eigen::Vector3d, double> widestOpening(const std::vector<Eigen::Vector3d>& normals) {
  std::pair<Eigen::Vector3d, double> best{Eigen::Vector3d::Zero(), -1.0};
  const auto consider = [&](Eigen::Vector3d d) {
    if (d.norm() < 1e-9) return;
    d.normalize();
    double least = 1.0;
    for (const Eigen::Vector3d& n : normals) least = std::min(least, d.dot(n));
    if (least > best.second + 1e-12) best = {d, least};
  };
  const size_t n = normals.size();
  for (size_t i = 0; i < n; ++i) {
    consider(normals[i]);
    for (size_t j = i + 1; j < n; ++j) {
      consider(normals[i] + normals[j]);
      // Equally near three: on the line normal to the plane through their tips, on their side.
      for (size_t k = j + 1; k < n; ++k) {
        const Eigen::Vector3d axis = (normals[j] - normals[i]).cross(normals[k] - normals[i]);
        consider(axis.dot(normals[i]) >= 0 ? axis : Eigen::Vector3d(-axis));
      }
    }
  }
  return best;
}

ContactExit::ContactExit(const World& world, const TransitParams& params, Rng& rng, mjData* data, FreeSpaceCheck& free)
    : world_(world), params_(params), rng_(rng), data_(data), free_(free) {}

bool ContactExit::appendToolLine(JointPath& path, const Pose2& target, double height, int steps) {
  return kdrrf::appendToolLine(world_, data_, rng_, params_.transit_line_refinement, path, target, height, steps);
}

JointPath ContactExit::startFrom(const panda::Joints& from) {
  if (isFree(from)) {
    // A free start near an object backs off too (transit_clearance); it stays where it is when no
    // back-off clears it.
    std::optional<JointPath> backed;
    // Within transit_contact_margin of an object, the executor's hand may be touching it: open it first.
    if (params_.transit_contact_margin > 0) {
      setArm(world_, data_, from);
      if (!world_.robotObjectsWithin(data_, params_.transit_contact_margin).empty()) backed = separateThenBackOff(from);
    }
    if (!backed && params_.transit_clearance > 0 && !isClear(from)) backed = backOff(from);
    return backed ? *backed : JointPath{from};
  }
  std::optional<JointPath> lifted = retreat(from);
  return lifted ? *lifted : JointPath{};
}

// After a push the fingers usually still touch an object, so `from` is rarely in Q^R_free. Lifting
// straight away drags the touched objects along (soft contacts penetrate a little, and any
// sideways drift of the hand pushes them), so the tool first backs off horizontally, away from
// the objects it touches, until it touches nothing, without touching any other object on the way.
// Where no back-off frees it (wedged between objects), it retreats straight up along a dense
// Cartesian line instead: a motion that may slide along the objects it touches but must not meet
// the table, an obstacle or itself.
std::optional<JointPath> ContactExit::retreat(const panda::Joints& from) {
  if (auto opened = separateThenBackOff(from)) return opened;
  if (auto backed = backOff(from)) return backed;
  if (auto lifted = liftStraightUp(from)) return lifted;
  if (params_.transit_upright_recovery) return uprightNearby(from);
  return std::nullopt;
}

std::optional<JointPath> ContactExit::toolLineUp(const panda::Joints& from, double height) {
  setArm(world_, data_, from);
  const TcpPose tcp = tcpPose(world_, data_);
  JointPath path{from};
  const int steps = std::max(1, static_cast<int>(std::ceil(height / params_.backoff_step)));
  if (!appendToolLine(path, {tcp.position.x(), tcp.position.y(), tcp.yaw()}, tcp.position.z() + height, steps))
    return std::nullopt;
  return path;
}

std::optional<panda::Joints> ContactExit::raisedFree(const panda::Joints& at, double height) {
  const std::optional<JointPath> line = toolLineUp(at, height);
  if (!line || !isFree(line->back())) return std::nullopt;
  return line->back();
}

std::optional<JointPath> ContactExit::liftStraightUp(const panda::Joints& from) {
  std::optional<JointPath> lifted = toolLineUp(from, params_.retreat_height);
  if (!lifted || !isFree(lifted->back())) return std::nullopt;
  JointPath& path = *lifted;
  // Touching objects is allowed on the way up; the table, obstacles and the arm itself are not.
  for (size_t k = 1; k < path.size(); ++k) {
    const bool valid = holdsAlong(path[k - 1], path[k], params_.final_check_resolution,
                                  [this](const panda::Joints& q) { return free_.isValidTouchingObjects(q); });
    if (!valid) return std::nullopt;
  }
  return path;
}

bool ContactExit::touchesOnly(const panda::Joints& q, const std::vector<int>& touched) {
  if (free_.isFree(q)) return true;
  if (!free_.isValidTouchingObjects(q)) return false;
  const std::vector<int> now = touchedObjects(q);
  return std::includes(touched.begin(), touched.end(), now.begin(), now.end());
}

// Measured (the full executor, sim sorting with goals, seed 18, build 6b10f67): a push stopped with
// joint 6 at 3.745 rad (its limit 3.7525, the executor's servo holding it 0.02 short) and the other
// joints gone on, so the tool stood 6.3 mm up, tilted 0.068 rad, its palm in a box. Above that
// point the upright tool needs joint 6 past its limit: the seeded IK failed at every height and at
// yaws up to 0.4 rad off, and its random restarts found only the other branches, 3.6-6.9 rad away.
// Drawn 3-6 cm in towards the base (a shorter reach bends the wrist less), it was 0.18-0.30 rad
// away, free, and the line to it touched only the box the palm was in.
std::optional<JointPath> ContactExit::uprightNearby(const panda::Joints& from) {
  const std::vector<int> touched = touchedObjects(from);
  setArm(world_, data_, from);
  const TcpPose tcp = tcpPose(world_, data_);
  const Pose2& base = world_.scene().robot.base;
  Eigen::Vector2d in(base.x - tcp.position.x(), base.y - tcp.position.y());
  if (in.norm() < 1e-6) return std::nullopt;
  in.normalize();
  PlanarIkOptions ik;
  ik.random_restarts = 0;  // a nearby configuration, on the start's branch
  ik.limit_margin = kRecoveryLimitMargin;
  const auto allowed = [&](const panda::Joints& q) { return touchesOnly(q, touched); };
  // The least horizontal motion first (it is what drags a touched box), then the least lift.
  for (const double draw : {0.0, 0.01, 0.02, 0.03, 0.04, 0.06}) {
    for (const double lift : {0.01, 0.02, 0.04, 0.08}) {
      const Pose2 target{tcp.position.x() + draw * in.x(), tcp.position.y() + draw * in.y(), tcp.yaw()};
      const std::optional<panda::Joints> q = solvePlanarIk(world_, data_, target, tcp.position.z() + lift, from, rng_, ik);
      if (!q || jointDistance(*q, from) > kRecoveryJump || !isFree(*q)) continue;
      if (holdsAlong(from, *q, params_.final_check_resolution, allowed)) return JointPath{from, *q};
    }
  }
  return std::nullopt;
}

std::optional<JointPath> ContactExit::separateThenBackOff(const panda::Joints& from) {
  std::optional<JointPath> opened = separate(from);
  if (!opened) return std::nullopt;
  // From out of the contacts, the back-off as usual (it keeps to the near objects' clearance).
  if (std::optional<JointPath> backed = backOff(opened->back())) return joined(*opened, std::move(*backed));
  if (isFree(opened->back())) return opened;
  return std::nullopt;
}
// A motion within 45 degrees of a contact's normal slips along it at most as fast as it opens it,
// and a contact opened as fast as it slips lets go without dragging (test
// Transition.ASlippingFingerDragsABoxUnderEitherConeUnlessItOpensAsFast; measured: the fingers'
// first step at 0.3-0.6 m/s, slipping along a box's face, pushed it with 1.6-8 N and sent it off
// at 0.1-0.28 m/s; docs/experiments/2026-12-18-transit-separation.md).
std::optional<JointPath> ContactExit::separate(const panda::Joints& from) {
  if (params_.transit_separation <= 0) return std::nullopt;
  // An object near under the palm counts as a contact on it: the executor's box may be that much
  // taller than the model's, and a level move would then slip the palm along its top.
  const bool under = params_.transit_clearance > 0 && nearObjects(from).under;
  setArm(world_, data_, from);
  const std::vector<int> touched = world_.collideRobot(data_).touched_objects;
  std::vector<Eigen::Vector3d> normals;  // from the object towards the arm
  if (under) normals.push_back(Eigen::Vector3d::UnitZ());
  // Each direction once: a face pair makes up to four contacts with one normal, and their sum
  // would outweigh a contact in another direction.
  const auto add = [&normals](const Eigen::Vector3d& n) {
    const bool seen = std::any_of(normals.begin(), normals.end(), [&n](const Eigen::Vector3d& m) { return m.dot(n) > 0.999; });
    if (!seen) normals.push_back(n);
  };
  for (const Eigen::Vector3d& n : contactNormalsTowardsArm(&World::isObjectGeom)) add(n);
  bool contact = normals.size() > (under ? 1u : 0u);
  if (params_.transit_contact_margin > 0) {
    // What the model sees this near may be touching in the executor, the palm's clearance too.
    for (const World::NearPoint& p : world_.robotObjectsWithin(data_, params_.transit_contact_margin)) {
      add(Eigen::Vector3d(p.away[0], p.away[1], p.away[2]));
      contact = true;
    }
  }
  if (!contact) return std::nullopt;  // no contact to open
  std::vector<Separation> moves;  // best first
  if ((params_.transit_separation_axis == SeparationAxis::Widest)) {
    moves = openingMoves(normals);
  } else {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& n : normals) sum += n;
    if (sum.norm() < 1e-6) return std::nullopt;
    const Eigen::Vector3d out = sum.normalized();
    for (const Eigen::Vector3d& n : normals)
      if (out.dot(n) < M_SQRT1_2 - 1e-3) return std::nullopt;  // it would slip along this one
    moves = {{out, params_.transit_separation}};
  }
  const TcpPose tcp = tcpPose(world_, data_);  // openingMoves left data_ at `from`
  for (const auto& [out, length] : moves) {
    const Eigen::Vector3d target = tcp.position + length * out;
    JointPath line{from};
    if (!appendToolLine(line, {target.x(), target.y(), tcp.yaw()}, target.z(), 1) || line.size() < 2) continue;
    const bool valid = holdsAlong(line[0], line.back(), params_.final_check_resolution,
                                  [&](const panda::Joints& q) { return touchesOnly(q, touched); });
    if (valid) return JointPath{from, line.back()};
  }
  return std::nullopt;
}

// The fingers usually rest in a gap between objects after a push (in the sim suite's stops, a
// neighbour lay 0.01-1.4 mm behind the finger, so straight out of the touched face ran into it):
// the separation must open the contacts and not close on what is that near; a shorter one may
// fit where the full length does not (it only has to open contacts a fraction of a millimetre
// deep; the back-off then starts free).
std::vector<ContactExit::Separation> ContactExit::openingMoves(const std::vector<Eigen::Vector3d>& contacts) {
  // data_ holds the arm at the start, with its contacts (separate()). The near objects it does
  // not touch: a move of length L along d closes on one by L * -(d . away).
  std::vector<int> touching_geoms;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    if (world_.isObjectGeom(con.geom1)) touching_geoms.push_back(con.geom1);
    if (world_.isObjectGeom(con.geom2)) touching_geoms.push_back(con.geom2);
  }
  std::vector<World::NearPoint> near;
  for (const World::NearPoint& p : world_.robotObjectsWithin(data_, params_.transit_separation + kSeparationMargin))
    if (std::find(touching_geoms.begin(), touching_geoms.end(), p.object_geom) == touching_geoms.end()) near.push_back(p);
  // Candidates: the contacts' widest axis, then the upper hemisphere every 3 degrees; each with
  // its least opening (the least dot product with a contact normal).
  std::vector<Eigen::Vector3d> candidates = {widestOpening(contacts).first};
  constexpr int kSteps = 120;  // 3 degrees
  for (int e = 0; e <= kSteps / 4; ++e) {
    const double elevation = 2 * kPi * e / kSteps;
    const int around = e == kSteps / 4 ? 1 : kSteps;
    for (int a = 0; a < around; ++a) {
      const double azimuth = 2 * kPi * a / kSteps;
      candidates.emplace_back(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                              std::sin(elevation));
    }
  }
  // Kept where every contact opens and no near object comes within half its gap, the fastest
  // least opening first (ties in the order listed), per length, longest first. Those that open
  // each contact at least as fast as they slip along it come first, at any length (a shorter
  // separation still opens contacts a fraction of a millimetre deep); where the fingers are
  // wedged (contacts on opposite sides) none does, and a slower opening still lets go sooner than
  // the back-off, whose direction comes from the near points and may press into a contact.
  std::vector<double> opening;
  for (const Eigen::Vector3d& d : candidates) {
    double least = 1.0;
    for (const Eigen::Vector3d& n : contacts) least = std::min(least, d.dot(n));
    opening.push_back(d.isZero() ? -1.0 : least);  // a zero axis (no contacts) opens nothing
  }
  std::vector<Separation> moves;
  for (const auto& [lowest, below] : {std::pair{M_SQRT1_2 - 1e-3, 2.0}, std::pair{kMinOpening, M_SQRT1_2 - 1e-3}}) {
    for (const double length : {params_.transit_separation, params_.transit_separation / 2, params_.transit_separation / 4}) {
      std::vector<std::pair<double, Eigen::Vector3d>> kept;
      for (size_t c = 0; c < candidates.size(); ++c) {
        const Eigen::Vector3d& d = candidates[c];
        const double least = opening[c];
        if (least < lowest || least >= below) continue;
        const bool closes = std::any_of(near.begin(), near.end(), [&](const World::NearPoint& p) {
          return -length * d.dot(Eigen::Vector3d(p.away[0], p.away[1], p.away[2])) > p.gap / 2;
        });
        if (!closes) kept.emplace_back(least, d);
      }
      std::stable_sort(kept.begin(), kept.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
      for (size_t k = 0; k < kept.size() && k < kSeparationTries; ++k) moves.push_back({kept[k].second, length});
    }
  }
  return moves;
}

std::vector<int> ContactExit::touchedObjects(const panda::Joints& q) {
  setArm(world_, data_, q);
  return world_.collideRobot(data_).touched_objects;
}

std::vector<Eigen::Vector3d> ContactExit::contactNormalsTowardsArm(bool (World::*kind)(int) const) const {
  std::vector<Eigen::Vector3d> normals;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    // The contact normal points from geom1 to geom2.
    const Eigen::Vector3d normal(con.frame[0], con.frame[1], con.frame[2]);
    if ((world_.*kind)(con.geom1) && world_.isRobotGeom(con.geom2)) normals.push_back(normal);
    if (world_.isRobotGeom(con.geom1) && (world_.*kind)(con.geom2)) normals.push_back(-normal);
  }
  return normals;
}

Eigen::Vector3d ContactExit::normalsTowardsArm(bool (World::*kind)(int) const) const {
  // In contact order, as before: the sum's rounding fixes the back-off's direction, and so runs.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& n : contactNormalsTowardsArm(kind)) sum += n;
  return sum;
}

Eigen::Vector2d ContactExit::awayFromContacts() {
  world_.collideRobot(data_);
  const Eigen::Vector3d sum = normalsTowardsArm(&World::isObjectGeom);
  const Eigen::Vector2d away(sum.x(), sum.y());
  return away.norm() > 1e-6 ? Eigen::Vector2d(away.normalized()) : Eigen::Vector2d::Zero();
}

ContactExit::NearObjects ContactExit::nearObjects(const panda::Joints& q) {
  setArm(world_, data_, q);
  NearObjects near;
  for (const World::NearPoint& p : world_.robotObjectsWithin(data_, params_.transit_clearance)) {
    // Within 45 degrees of horizontal: beside the arm; within 45 degrees of straight up: under it
    // (the palm over a pushed box's top).
    if (std::abs(p.away[2]) <= M_SQRT1_2) near.beside.push_back(p);
    if (p.away[2] > M_SQRT1_2 || mayBeUnder(p)) near.under = true;
  }
  return near;
}

bool ContactExit::mayBeUnder(const World::NearPoint& p) const {
  if (params_.transit_contact_margin <= 0 || p.gap >= params_.transit_contact_margin) return false;
  const mjModel* m = world_.model();
  if (m->geom_type[p.robot_geom] != mjGEOM_BOX || m->geom_type[p.object_geom] != mjGEOM_BOX) return false;
  const mjtNum up[3] = {0, 0, 1};
  const auto reach = [&](int g) { return boxHalfExtentAlong(data_->geom_xmat + 9 * g, m->geom_size + 3 * g, up); };
  const double lowest = data_->geom_xpos[3 * p.robot_geom + 2] - reach(p.robot_geom);
  const double top = data_->geom_xpos[3 * p.object_geom + 2] + reach(p.object_geom);
  return lowest >= top;
}

Eigen::Vector2d ContactExit::awayFrom(const std::vector<World::NearPoint>& beside) const {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const World::NearPoint& p : beside)
    sum += (params_.transit_clearance - p.gap) * Eigen::Vector2d(p.away[0], p.away[1]);
  return sum.norm() > 1e-9 ? Eigen::Vector2d(sum.normalized()) : Eigen::Vector2d::Zero();
}

bool ContactExit::isClear(const panda::Joints& q) {
  if (!isFree(q)) return false;
  return params_.transit_clearance <= 0 || nearObjects(q).beside.empty();
}

// Directions within 60 degrees of the way away from the objects, nearest first; the first that
// clears the arm (isClear) within backoff_max, touching no object it did not touch at the
// start and, once free, none at all, wins. Where none clears it, the first that frees it, up to
// where it is first free.
std::optional<JointPath> ContactExit::backOff(const panda::Joints& from) {
  const bool clearance = params_.transit_clearance > 0;
  const NearObjects near = clearance ? nearObjects(from) : NearObjects{};
  // With the palm over an object's top too, the back-off rises at 45 degrees: a level one drags
  // that object by friction, a straight lift kicks one beside the fingers (a finger slipping up a
  // face it still touches drags the box); at 45 degrees, with friction up to 1, neither contact
  // needs a force to open.
  const bool rise = near.under;
  setArm(world_, data_, from);
  const TcpPose tcp = tcpPose(world_, data_);
  const Eigen::Vector2d dir0 = clearance ? awayFrom(near.beside) : awayFromContacts();
  if (dir0.isZero()) return std::nullopt;
  const std::vector<int> touched = touchedObjects(from);
  const int steps = std::max(1, static_cast<int>(std::lround(params_.backoff_max / params_.backoff_step)));
  std::optional<JointPath> freed;
  for (const double turn : {0.0, kPi / 6, -kPi / 6, kPi / 3, -kPi / 3}) {
    const double c = std::cos(turn), s = std::sin(turn);
    const Eigen::Vector2d dir(c * dir0.x() - s * dir0.y(), s * dir0.x() + c * dir0.y());
    const double across = rise ? params_.backoff_max * M_SQRT1_2 : params_.backoff_max;
    const Pose2 target{tcp.position.x() + across * dir.x(), tcp.position.y() + across * dir.y(), tcp.yaw()};
    JointPath line{from};
    appendToolLine(line, target, tcp.position.z() + (rise ? across : 0.0), steps);  // as far as IK follows the line
    size_t first_free = 0;
    for (size_t k = 1; k < line.size(); ++k) {
      // Once free, the line stays free.
      const bool valid = holdsAlong(line[k - 1], line[k], params_.final_check_resolution, [&](const panda::Joints& q) {
        return first_free > 0 ? free_.isFree(q) : touchesOnly(q, touched);
      });
      if (!valid) break;
      if (!isFree(line[k])) continue;
      if (first_free == 0) first_free = k;
      const NearObjects now = clearance ? nearObjects(line[k]) : NearObjects{};
      if (now.beside.empty() && !(rise && now.under)) {
        line.resize(k + 1);
        return line;
      }
    }
    if (first_free > 0 && !freed) freed = JointPath(line.begin(), line.begin() + static_cast<long>(first_free) + 1);
  }
  return freed;
}

std::optional<std::vector<int>> ContactExit::touchedStaticGeoms(const panda::Joints& q) {
  setArm(world_, data_, q);
  world_.collideRobot(data_);
  std::vector<int> geoms;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const bool robot1 = world_.isRobotGeom(con.geom1), robot2 = world_.isRobotGeom(con.geom2);
    if (robot1 && robot2) return std::nullopt;
    if (robot1 && world_.isStaticGeom(con.geom2)) geoms.push_back(con.geom2);
    if (robot2 && world_.isStaticGeom(con.geom1)) geoms.push_back(con.geom1);
  }
  std::sort(geoms.begin(), geoms.end());
  geoms.erase(std::unique(geoms.begin(), geoms.end()), geoms.end());
  return geoms;
}

std::optional<JointPath> ContactExit::leaveStaticContact(const panda::Joints& from, bool keep_height) {
  const std::optional<std::vector<int>> start = touchedStaticGeoms(from);
  if (!start) return std::nullopt;
  if (start->empty()) return JointPath{from};
  // Away from the static geoms: their contact normals (touchedStaticGeoms left the contacts).
  const Eigen::Vector3d away = normalsTowardsArm(&World::isStaticGeom);
  std::vector<Eigen::Vector3d> directions;
  const Eigen::Vector2d flat(away.x(), away.y());
  if (flat.norm() > 1e-6) {
    const Eigen::Vector2d h = flat.normalized();
    for (const double turn : {0.0, kPi / 6, -kPi / 6}) {
      const double c = std::cos(turn), s = std::sin(turn);
      directions.emplace_back(c * h.x() - s * h.y(), s * h.x() + c * h.y(), 0.0);
    }
    if (!keep_height) directions.push_back(Eigen::Vector3d(h.x(), h.y(), 1.0).normalized());
  }
  if (!keep_height) directions.emplace_back(0.0, 0.0, 1.0);
  setArm(world_, data_, from);
  const TcpPose tcp = tcpPose(world_, data_);
  const int steps = std::max(1, static_cast<int>(std::lround(params_.leave_distance / params_.backoff_step)));
  const auto clear = [this](const panda::Joints& q) {
    const std::optional<std::vector<int>> g = touchedStaticGeoms(q);
    return g && g->empty();
  };
  // On the way the arm may keep touching what it touched at the start, and objects; not itself,
  // and no other static geom.
  const auto allowed = [&](const panda::Joints& q) {
    if (!panda::withinLimits(q)) return false;
    const std::optional<std::vector<int>> now = touchedStaticGeoms(q);
    return now && std::includes(start->begin(), start->end(), now->begin(), now->end());
  };
  for (const Eigen::Vector3d& dir : directions) {
    const Eigen::Vector3d end = tcp.position + params_.leave_distance * dir;
    JointPath line{from};
    appendToolLine(line, {end.x(), end.y(), tcp.yaw()}, end.z(), steps);  // as far as IK follows the line
    for (size_t k = 1; k < line.size(); ++k) {
      if (!holdsAlong(line[k - 1], line[k], params_.final_check_resolution, allowed)) break;
      if (clear(line[k])) {
        // One step more where that is free too: a servo that lags or overshoots the line's end
        // would otherwise touch again.
        const bool further =
            k + 1 < line.size() && holdsAlong(line[k], line[k + 1], params_.final_check_resolution, clear);
        line.resize(further ? k + 2 : k + 1);
        return line;
      }
    }
  }
  return std::nullopt;
}

}  // namespace kdrrf
