#include "kdrrf/execution/time_parametrization.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "kdrrf/execution/transit_timing.h"

namespace kdrrf {

const char* toString(SmoothSegment::Kind k) { return k == SmoothSegment::Kind::Transit ? "transit" : "pushes"; }

namespace {

using Cells = std::vector<JointVector>;  // a joint velocity held for one sample each
constexpr int kMaxAttempts = 12;
constexpr int kMaxFilterSamples = 100000;

// The moving average of n samples, the signal at rest (zero) before and after: n - 1 samples longer.
Cells movingAverage(const Cells& in, int n) {
  Cells out(in.size() + n - 1, JointVector::Zero());
  for (size_t k = 0; k < out.size(); ++k) {
    const size_t first = k + 1 >= static_cast<size_t>(n) ? k + 1 - n : 0, last = std::min(k, in.size() - 1);
    JointVector sum = JointVector::Zero();
    for (size_t i = first; i <= last; ++i) sum += in[i];
    out[k] = sum / n;
  }
  return out;
}

// Backward differences times the rate, the signal at rest before the first sample.
Cells rateOfChange(const Cells& x, double rate) {
  Cells out(x.size());
  JointVector prev = JointVector::Zero();
  for (size_t k = 0; k < x.size(); ++k) out[k] = (x[k] - prev) * rate, prev = x[k];
  return out;
}

// The shortest n >= at_least whose moving average keeps the rate of change of x within `bound`:
// |x_k - x_{k-n}| * rate / n <= bound_j for every sample and joint (x at rest around it).
int averageLength(const Cells& x, const JointVector& bound, double rate, int at_least) {
  const auto holds = [&](int n) {
    const long size = static_cast<long>(x.size());
    for (long k = 0; k < size + n; ++k) {
      const JointVector cur = k < size ? x[k] : JointVector::Zero();
      const JointVector before = k >= n ? x[k - n] : JointVector::Zero();
      if ((((cur - before).cwiseAbs() * rate / n).array() > bound.array()).any()) return false;
    }
    return true;
  };
  // No shorter average can take the first or the last sample from rest or back to it.
  int shortest = std::max(1, at_least);
  if (!x.empty())
    for (int j = 0; j < panda::kDof; ++j)
      shortest = std::max(shortest, static_cast<int>(std::min<double>(
                                        kMaxFilterSamples, std::floor(std::max(std::abs(x.front()[j]), std::abs(x.back()[j])) *
                                                                      rate / bound[j]))));
  for (int n = shortest; n <= kMaxFilterSamples; ++n)
    if (holds(n)) return n;
  throw TrajectoryError(fmt::format("no moving average of up to {} samples keeps the motion within the limits",
                                    kMaxFilterSamples));
}

// The three lengths for cells, each at least the one in `at_least`.
std::array<int, 3> averageLengths(const Cells& cells, const TrajectoryLimits& limits, double rate,
                                  const std::array<int, 3>& at_least) {
  std::array<int, 3> n{};
  n[0] = averageLength(cells, limits.acceleration, rate, at_least[0]);
  n[1] = averageLength(rateOfChange(movingAverage(cells, n[0]), rate), limits.jerk, rate, at_least[1]);
  n[2] = std::max(n[1], at_least[2]);
  return n;
}

// Positions from `start` through the cells after the three averages; the last sample is the end of
// the unfiltered motion exactly (the averages keep the sum).
JointTrajectory integrate(const JointVector& start, const Cells& cells, const std::array<int, 3>& n, double rate) {
  Cells w = cells;
  for (int len : n) w = movingAverage(w, len);
  JointTrajectory t;
  t.rate = rate;
  t.q.reserve(w.size() + 1);
  t.q.push_back(start);
  JointVector q = start, total = JointVector::Zero();
  for (const JointVector& v : cells) total += v;
  for (const JointVector& v : w) q += v / rate, t.q.push_back(q);
  t.q.back() = start + total / rate;
  return t;
}

// Where on the segment a-b (0 at a, 1 at b) the point nearest to p lies, in any dimension.
template <class Vector>
double nearestOnSegment(const Vector& p, const Vector& a, const Vector& b) {
  const Vector ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

double segmentDistance(const JointVector& p, const JointVector& a, const JointVector& b) {
  return (p - (a + nearestOnSegment(p, a, b) * (b - a))).norm();
}

double percentile99(std::vector<double> x) {
  if (x.empty()) return 0;
  const size_t k = std::min(x.size() - 1, static_cast<size_t>(std::ceil(0.99 * x.size())) - 1);
  std::nth_element(x.begin(), x.begin() + k, x.end());
  return x[k];
}

// What the tool's forward kinematics gives at each sample.
struct ToolSamples {
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Matrix3d> rotation;
};

ToolSamples toolSamples(const ArmModel& arm, const std::vector<JointVector>& q) {
  MjDataPtr d = makeDataFor(arm.model);
  ToolSamples s;
  for (const JointVector& x : q) {
    for (int j = 0; j < panda::kDof; ++j) d->qpos[arm.qpos[j]] = x[j];
    mujocoCall(d.get(), "mj_kinematics", [&] { mj_kinematics(arm.model, d.get()); });
    const TcpPose p = tcpPoseAt(d.get(), arm.tcp_site);
    s.position.push_back(p.position), s.rotation.push_back(p.rotation);
  }
  return s;
}

// Each smoothed sample's distance to the nearest piece of the planned tool path (position in mm,
// orientation in degrees), searched around the sample the averages delay it to.
struct DeviationSamples {
  std::vector<double> mm, deg;
  size_t worst = 0;  // the sample farthest from the path relative to the tolerances
};

DeviationSamples toolDeviation(const ToolSamples& planned, const ToolSamples& smooth, int delay, int window,
                               double tol_mm, double tol_deg) {
  DeviationSamples out;
  const int n = static_cast<int>(planned.position.size());
  double worst = -1;
  for (size_t k = 0; k < smooth.position.size(); ++k) {
    const int centre = std::clamp(static_cast<int>(k) - delay, 0, n - 1);
    double best = std::numeric_limits<double>::infinity();
    int nearest = centre;
    for (int i = std::max(0, centre - window); i <= std::min(n - 1, centre + window); ++i) {
      const Eigen::Vector3d& a = planned.position[i];
      const Eigen::Vector3d b = i + 1 < n ? planned.position[i + 1] : a;
      const Eigen::Vector3d& p = smooth.position[k];
      const double s = nearestOnSegment(p, a, b);
      const double dist = (p - (a + s * (b - a))).norm();
      if (dist < best) best = dist, nearest = s > 0.5 && i + 1 < n ? i + 1 : i;
    }
    out.mm.push_back(1e3 * best);
    out.deg.push_back(Eigen::AngleAxisd(planned.rotation[nearest].transpose() * smooth.rotation[k]).angle() * 180 / kPi);
    const double f = std::max(out.mm.back() / tol_mm, out.deg.back() / tol_deg);
    if (f > worst) worst = f, out.worst = k;
  }
  return out;
}

ToolDeviation summarize(const std::vector<double>& mm, const std::vector<double>& deg) {
  ToolDeviation out;
  for (double x : mm) out.max_mm = std::max(out.max_mm, x);
  for (double x : deg) out.max_deg = std::max(out.max_deg, x);
  out.p99_mm = percentile99(mm), out.p99_deg = percentile99(deg);
  return out;
}

// Where the smoothed trajectory exceeds a limit, the next attempt lengthens the average that
// bounds it, or (`slower` > 1) the motion must be slowed down by that factor.
struct Adjustment {
  bool done = true;
  bool fixable = true;  // false: no speed or average mends it (a joint beyond its position limits)
  double slower = 1;
  std::array<int, 3> at_least{};
};

Adjustment adjust(const std::vector<LimitPeak>& peaks, const std::array<int, 3>& n) {
  Adjustment a;
  a.at_least = n;
  for (const LimitPeak& p : peaks) {
    if (!p.exceeded()) continue;
    a.done = false;
    const double over = p.fraction() * 1.02;
    switch (p.kind) {
      case LimitKind::JointPosition:
        a.fixable = false;
        break;
      case LimitKind::JointVelocity: case LimitKind::ToolSpeed: case LimitKind::ToolAngularSpeed:
        a.slower = std::max(a.slower, over);
        break;
      case LimitKind::JointAcceleration: case LimitKind::ToolAcceleration: case LimitKind::ToolAngularAcceleration:
        a.at_least[0] = std::max(a.at_least[0] + 1, static_cast<int>(std::ceil(n[0] * over)));
        break;
      default:
        a.at_least[1] = std::max(a.at_least[1] + 1, static_cast<int>(std::ceil(n[1] * over)));
        a.at_least[2] = std::max(a.at_least[2], a.at_least[1]);
    }
  }
  return a;
}

std::string refusal(const char* what, const std::vector<LimitPeak>& peaks) {
  const std::optional<LimitPeak> worst = worstViolation(peaks);
  return fmt::format("{} cannot be made within the limits: {}", what,
                     worst ? worst->describe() : std::string("its speed cannot be brought within them"));
}

// One rest-to-rest piece of motion, smoothed.
struct Piece {
  JointTrajectory t;
  std::array<int, 3> n{};
  std::vector<LimitPeak> peaks;
  double slower = 1;  // > 1: the cells are too fast for the limits by this factor
  bool within() const { return slower <= 1 && !worstViolation(peaks); }
  size_t samples() const { return t.q.size(); }
};

// The cells from `start` through the three averages, each lengthened until the joints' and the
// tool's acceleration and jerk are within the limits; a speed over them is left to the caller.
Piece smoothPiece(const JointVector& start, const Cells& cells, const TrajectoryLimits& lim, const ArmModel& arm,
                  double rate) {
  Piece p;
  std::array<int, 3> at_least{1, 1, 1};
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    p.n = averageLengths(cells, lim, rate, at_least);
    p.t = integrate(start, cells, p.n, rate);
    p.peaks = measurePeaks(p.t, lim, arm);
    const Adjustment a = adjust(p.peaks, p.n);
    p.slower = a.slower;
    if (!a.fixable) throw TrajectoryError(refusal("the motion", p.peaks));
    if (a.done || a.slower > 1) return p;
    at_least = a.at_least;
  }
  return p;
}

// Appends a piece that starts where `t` ends. The arm holds there for three samples first, the
// rest each piece was measured in (its velocity, acceleration and jerk all back to zero).
void append(JointTrajectory& t, const JointTrajectory& piece) {
  if (t.q.size() > 1) t.q.insert(t.q.end(), 3, t.q.back());
  t.q.insert(t.q.end(), piece.q.begin() + 1, piece.q.end());
}


// A transit's stroke: its lines first to last, each at `scale` of the velocity bounds in whole
// samples; line_of gets each cell's line.
Cells strokeCells(const std::vector<JointVector>& points, int first, int last, const TrajectoryLimits& lim,
                  double scale, double rate, std::vector<int>& line_of, double& seconds) {
  Cells cells;
  line_of.clear();
  seconds = 0;
  for (int i = first; i <= last; ++i) {
    const JointVector step = points[i + 1] - points[i];
    const double s = (step.cwiseAbs().array() / (scale * lim.velocity.array())).maxCoeff();
    const int samples = std::max(1, static_cast<int>(std::ceil(s * rate - 1e-9)));
    seconds += s;
    cells.insert(cells.end(), samples, step * rate / samples), line_of.insert(line_of.end(), samples, i);
  }
  return cells;
}

// The farthest sample of a stroke's piece from the lines its averaging window covers, and that
// sample's window as lines [lo, hi].
struct LineDeviation {
  double rad = 0;
  int lo = 0, hi = -1;
};

LineDeviation lineDeviation(const Piece& p, const std::vector<int>& line_of, const std::vector<JointVector>& points) {
  LineDeviation out;
  const long span = p.n[0] + p.n[1] + p.n[2] - 3;
  for (size_t k = 0; k < p.t.q.size(); ++k) {
    int lo = std::numeric_limits<int>::max(), hi = -1;
    for (long c = static_cast<long>(k) - 1 - span; c <= static_cast<long>(k) - 1; ++c)
      if (c >= 0 && c < static_cast<long>(line_of.size())) lo = std::min(lo, line_of[c]), hi = std::max(hi, line_of[c]);
    if (hi < 0) continue;
    double dist = std::numeric_limits<double>::infinity();
    for (int i = lo; i <= hi; ++i) dist = std::min(dist, segmentDistance(p.t.q[k], points[i], points[i + 1]));
    if (dist > out.rad) out.rad = dist, out.lo = lo, out.hi = hi;
  }
  return out;
}

double turnAt(const std::vector<JointVector>& points, int i) {
  const JointVector a = (points[i] - points[i - 1]).normalized(), b = (points[i + 1] - points[i]).normalized();
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

}  // namespace

TrajectoryGenerator::TrajectoryGenerator(ArmModel arm, double push_height, TransitionParams projection,
                                         SmoothingOptions options)
    : arm_(arm), push_height_(push_height), projection_(projection), options_(options) {
  if (!(options_.rate > 0)) throw std::invalid_argument(fmt::format("trajectory rate {} is not positive", options_.rate));
  if (!(options_.margin >= 0 && options_.margin < 1))
    throw std::invalid_argument(fmt::format("trajectory margin {} is not in [0, 1)", options_.margin));
}

SmoothSegment TrajectoryGenerator::transit(const JointPath& path) const {
  if (path.empty()) throw std::invalid_argument("a transit path without waypoints");
  const TrajectoryLimits lim = limits();
  const double rate = options_.rate;
  // The lines that move, and the inner waypoints it stops at: where the path turns.
  std::vector<JointVector> points{toVector(path.front())};
  for (const panda::Joints& w : path)
    if ((toVector(w) - points.back()).norm() > 0) points.push_back(toVector(w));
  const int lines = static_cast<int>(points.size()) - 1;
  std::vector<bool> rest(points.size(), false);
  for (int i = 1; i < lines; ++i) rest[i] = turnAt(points, i) > kStrokeTurn;

  SmoothSegment out;
  out.kind = SmoothSegment::Kind::Transit;
  out.trajectory.rate = rate;
  out.trajectory.q = {points.front()};
  for (int first = 0; first < lines;) {
    int last = first;
    while (last + 1 < lines && !rest[last + 1]) ++last;
    // The stroke at the speed that makes it shortest: ramps as long as the speed asks, so a short
    // stroke is fastest below the velocity bounds.
    std::optional<Piece> best;
    std::vector<int> best_lines, line_of;
    double best_scale = 1, seconds = 0;
    double at_bounds = 0;  // the stroke's lines at the velocity bounds, without ramps
    for (double scale = 1; scale > 0.01; scale *= 0.85) {
      const Piece p = smoothPiece(points[first], strokeCells(points, first, last, lim, scale, rate, line_of, seconds),
                                  lim, arm_, rate);
      if (scale == 1) at_bounds = seconds;
      if (!p.within()) continue;
      if (best && p.samples() > best->samples()) break;
      best = p, best_lines = line_of, best_scale = scale;
    }
    if (!best) {
      const Cells slowest = strokeCells(points, first, last, lim, 0.01, rate, line_of, seconds);
      throw TrajectoryError(refusal("the transit", smoothPiece(points[first], slowest, lim, arm_, rate).peaks));
    }
    const LineDeviation dev = lineDeviation(*best, best_lines, points);
    if (dev.rad > options_.transit_tolerance) {
      // Stop at the sharpest turn the farthest sample's window passes at speed, and redo the stroke.
      int corner = -1;
      for (int i = std::max(dev.lo + 1, first + 1); i <= std::min(dev.hi, last); ++i)
        if (corner < 0 || turnAt(points, i) > turnAt(points, corner)) corner = i;
      if (corner > 0) {
        rest[corner] = true;
        continue;
      }
      throw TrajectoryError(fmt::format("the transit leaves its path by {:.2g} rad (at most {:.2g})", dev.rad,
                                        options_.transit_tolerance));
    }
    append(out.trajectory, best->t);
    out.path_deviation_rad = std::max(out.path_deviation_rad, dev.rad);
    out.planned_s += at_bounds;
    out.speed_scale = std::min(out.speed_scale, best_scale);
    for (int k = 0; k < 3; ++k) out.filter_samples[k] = std::max(out.filter_samples[k], best->n[k]);
    first = last + 1;
  }
  out.rests = static_cast<int>(std::count(rest.begin() + 1, rest.end() - 1, true));
  out.peaks = measurePeaks(out.trajectory, lim, arm_);
  if (worstViolation(out.peaks)) throw TrajectoryError(refusal("the transit", out.peaks));
  return out;
}

JointTrajectory TrajectoryGenerator::pushReference(const panda::Joints& start, const std::vector<Twist2>& controls,
                                                   double duration, double speed_scale) const {
  const double rate = options_.rate;
  const double stretched = duration / speed_scale;
  const long per_control = std::lround(duration * rate);
  if (per_control < 1 || std::abs(per_control - duration * rate) > 1e-6)
    throw TrajectoryError(fmt::format("a control duration of {} s is not a whole number of samples at {} Hz",
                                      duration, rate));
  const long samples = std::max(1L, std::lround(stretched * rate));
  MjDataPtr d = makeDataFor(arm_.model);
  JointTrajectory t;
  t.rate = rate;
  JointVector q = toVector(start);
  t.q.push_back(q);
  // Each twist over the stretched duration covers the planned one's distance.
  const double factor = static_cast<double>(per_control) / samples;
  for (size_t c = 0; c < controls.size(); ++c) {
    const Twist2 v{controls[c].vx * factor, controls[c].vy * factor, controls[c].omega * factor};
    for (long s = 0; s < samples; ++s) {
      for (int j = 0; j < panda::kDof; ++j) d->qpos[arm_.qpos[j]] = q[j];
      mujocoCall(d.get(), "the arm's kinematics", [&] {
        mj_kinematics(arm_.model, d.get());
        mj_comPos(arm_.model, d.get());
      });
      const Jacobian jac = tcpJacobianAt(arm_.model, d.get(), arm_.tcp_site, arm_.dofs);
      double w = 0;
      std::string failure;
      const std::optional<JointVector> u =
          projectTwist(jac, tcpPoseAt(d.get(), arm_.tcp_site), q, v, push_height_, projection_, w, failure);
      if (!u)
        throw TrajectoryError(fmt::format("push {} of {} at t = {:.3f} s: {}", c + 1, controls.size(),
                                          (c * samples + s) / rate, failure));
      q += *u / rate;
      t.q.push_back(q);
    }
  }
  return t;
}

SmoothSegment TrajectoryGenerator::pushes(const panda::Joints& start, const std::vector<Twist2>& controls,
                                          double duration) const {
  const TrajectoryLimits lim = limits();
  const double rate = options_.rate;
  SmoothSegment out;
  out.kind = SmoothSegment::Kind::Pushes;
  out.planned_s = duration * static_cast<double>(controls.size());
  out.trajectory.rate = rate;
  out.trajectory.q = {toVector(start)};
  if (controls.empty()) {
    out.peaks = measurePeaks(out.trajectory, lim, arm_);
    return out;
  }
  double scale = 1;
  for (int attempt = 0;; ++attempt) {
    if (attempt >= kMaxAttempts) throw TrajectoryError(refusal("the pushes", out.peaks));
    // A twist the projection refuses at this speed (a joint over its velocity limit, where the
    // planner's coarser steps were just within it) is tried slower.
    JointTrajectory planned;
    try {
      planned = pushReference(start, controls, duration, scale);
    } catch (const TrajectoryError&) {
      if (attempt + 1 >= kMaxAttempts) throw;
      scale *= 0.8;
      continue;
    }
    const size_t per_control = (planned.q.size() - 1) / controls.size();
    const ToolSamples planned_tool = toolSamples(arm_, planned.q);
    // Runs of controls from rest to rest: all at first, split at the control boundary nearest to
    // where the smoothed tool leaves the planned path by more than the tolerance.
    std::vector<bool> rest(controls.size() + 1, false);
    rest.front() = rest.back() = true;
    out.trajectory.q = {planned.q.front()};
    out.control_ends.clear();
    std::vector<double> mm, deg;
    bool slowed = false;
    for (size_t first = 0; first < controls.size() && !slowed;) {
      size_t last = first;
      while (!rest[last + 1]) ++last;
      const size_t from = first * per_control, to = (last + 1) * per_control;  // samples of planned.q
      Cells cells;
      for (size_t k = from + 1; k <= to; ++k) cells.push_back((planned.q[k] - planned.q[k - 1]) * rate);
      const Piece p = smoothPiece(planned.q[from], cells, lim, arm_, rate);
      if (!p.within()) {
        out.peaks = p.peaks;
        scale /= std::max(p.slower, 1.05);
        slowed = true;
        break;
      }
      ToolSamples part;
      part.position.assign(planned_tool.position.begin() + from, planned_tool.position.begin() + to + 1);
      part.rotation.assign(planned_tool.rotation.begin() + from, planned_tool.rotation.begin() + to + 1);
      const int span = p.n[0] + p.n[1] + p.n[2] - 3;
      const DeviationSamples dev = toolDeviation(part, toolSamples(arm_, p.t.q), span / 2, span + 10,
                                                 1e3 * options_.push_tolerance_m, options_.push_tolerance_deg);
      const bool off = dev.mm[dev.worst] > 1e3 * options_.push_tolerance_m ||
                       dev.deg[dev.worst] > options_.push_tolerance_deg;
      if (off && last > first) {
        // The boundary nearest to the planned instant the farthest sample stands for.
        const double at = (static_cast<double>(dev.worst) - span / 2.0) / per_control + first;
        const size_t boundary = std::clamp<size_t>(static_cast<size_t>(std::lround(at)), first + 1, last);
        rest[boundary] = true;
        continue;
      }
      const size_t offset = out.trajectory.q.size() - 1 + (out.trajectory.q.size() > 1 ? 3 : 0);
      append(out.trajectory, p.t);
      for (size_t c = first; c <= last; ++c)
        out.control_ends.push_back(static_cast<int>(
            c == last ? out.trajectory.q.size() - 1
                      : std::min(offset + (c + 1 - first) * per_control + span / 2, out.trajectory.q.size() - 1)));
      mm.insert(mm.end(), dev.mm.begin(), dev.mm.end()), deg.insert(deg.end(), dev.deg.begin(), dev.deg.end());
      for (int k = 0; k < 3; ++k) out.filter_samples[k] = std::max(out.filter_samples[k], p.n[k]);
      first = last + 1;
    }
    if (slowed) continue;
    out.speed_scale = scale;
    out.rests = static_cast<int>(std::count(rest.begin() + 1, rest.end() - 1, true));
    out.deviation = summarize(mm, deg);
    break;
  }
  out.peaks = measurePeaks(out.trajectory, lim, arm_);
  if (worstViolation(out.peaks)) throw TrajectoryError(refusal("the pushes", out.peaks));
  return out;
}

}  // namespace kdrrf
