#include "kdrrf/viz/top_view.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/footprint.h"
#include "kdrrf/tasks/planar_hull.h"
#include "kdrrf/tasks/task_registry.h"
#include "kdrrf/viz/palette.h"

namespace kdrrf::viz {
namespace {

// Sizes at unit 1 (a picture 1000 px wide), in px unless named _m.
constexpr double kMargin = 28;
constexpr double kTitleSize = 22;
constexpr double kCaptionSize = 15.5;
constexpr double kLineSpacing = 1.5;
constexpr double kGap = 18;             // between caption, map and legend
constexpr double kViewMargin_m = 0.03;  // world margin around the table and the robot base
constexpr double kToolOverhang_m = 0.15;  // how far past the table the view follows the tool
constexpr double kGrid_m = 0.1;
constexpr double kRobotBaseRadius_m = 0.055;
constexpr double kMovedThreshold_m = 0.002;  // an object that moved less shows no start outline
constexpr double kMovedThresholdYaw = 0.02;

using Eigen::Vector2d;

Vector2d xy(const Pose2& p) { return {p.x, p.y}; }

std::vector<Vector2d> outline(const Footprint& f) {
  const auto c = corners(f);
  return {c.begin(), c.end()};
}

Footprint objectAt(const ObjectSpec& o, const Pose2& pose) { return {pose, o.size_x, o.size_y}; }

// The frame whose state the cycle planned from: the last one recorded before that cycle's
// motion began (the start frame for cycle 0); the last frame when the cycle executed nothing.
const RunFrame* frameAtCycleStart(const std::vector<RunFrame>& frames, int cycle) {
  if (frames.empty()) return nullptr;
  for (size_t k = 0; k < frames.size(); ++k)
    if (frames[k].phase != RunFrame::Phase::Start && frames[k].cycle >= cycle) return &frames[k == 0 ? 0 : k - 1];
  return &frames.back();
}

// The largest of 1, 2, 5 x 10^k m no longer than `limit_m`: a scale bar of a round length.
double roundLength(double limit_m) {
  double best = 0.01;
  for (double decade = 0.01; decade <= 100; decade *= 10)
    for (double m : {1.0, 2.0, 5.0})
      if (m * decade <= limit_m) best = m * decade;
  return best;
}

std::string lengthLabel(double m) { return m < 1 ? fmt::format("{:g} cm", std::round(m * 100)) : fmt::format("{:g} m", m); }

std::string seconds(double s) { return s < 100 ? fmt::format("{:.2f} s", s) : fmt::format("{:.0f} s", s); }

std::string counted(long n, const char* noun) { return fmt::format("{} {}{}", n, noun, n == 1 ? "" : "s"); }

std::string number(double v) { return std::isfinite(v) ? fmt::format("{:.3g}", v) : "n/a"; }

bool isSorting(const std::string& task) { return task == "sorting" || task == "sorting-goals"; }

}  // namespace

TopView::TopView(const RunFile& run, const PictureSpec& spec, int width_px)
    : run_(run), spec_(spec), unit_(width_px / 1000.0), width_(width_px) {
  const Scene& scene = run.scene;
  if (width_px < 200) throw std::invalid_argument(fmt::format("picture width {} px: must be at least 200", width_px));

  // The states shown: where the objects started, and the poses of this picture.
  if (!run.trajectory.empty()) {
    start_objects_ = run.trajectory.front().objects;
  } else {
    for (const ObjectSpec& o : scene.objects) start_objects_.push_back(o.pose);
  }
  switch (spec.kind) {
    case PictureKind::Start:
      objects_ = start_objects_;
      if (!run.trajectory.empty()) tcp_ = run.trajectory.front().tcp;
      break;
    case PictureKind::Final:
      objects_ = run.final_objects;
      if (!run.trajectory.empty()) tcp_ = run.trajectory.back().tcp;
      break;
    case PictureKind::Cycle: {
      if (spec.cycle >= run.cycles.size())
        throw std::invalid_argument(fmt::format("{}: no cycle at index {} (the run has {})", run.source, spec.cycle,
                                                run.cycles.size()));
      if (!run.cycles[spec.cycle].forest)
        throw std::invalid_argument(
            fmt::format("{}: cycle {} has no forest_snapshot", run.source, run.cycles[spec.cycle].cycle));
      const RunFrame* f = frameAtCycleStart(run.trajectory, run.cycles[spec.cycle].cycle);
      objects_ = f ? f->objects : start_objects_;
      break;
    }
  }

  // The relocating goal, with the task's default radius when the scene leaves it out.
  if (scene.task.type == "relocating") {
    try {
      const std::map<std::string, double> p = resolveTaskParams(scene.task);
      goal_ = RelocatingGoal{{p.at("goal_x"), p.at("goal_y")}, p.at("goal_radius")};
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(fmt::format("{}: field 'scene_yaml': {}", run.source, e.what()));
    }
  }

  // The world box: the table, the robot base, and whatever static part lies off the table.
  Vector2d lo(scene.table.center_x - 0.5 * scene.table.size_x, scene.table.center_y - 0.5 * scene.table.size_y);
  Vector2d hi(scene.table.center_x + 0.5 * scene.table.size_x, scene.table.center_y + 0.5 * scene.table.size_y);
  const auto include = [&lo, &hi](const Vector2d& p, double r) {
    lo = lo.cwiseMin(p - Vector2d::Constant(r));
    hi = hi.cwiseMax(p + Vector2d::Constant(r));
  };
  include(xy(scene.robot.base), kRobotBaseRadius_m);
  for (const ObstacleSpec& o : scene.obstacles)
    for (const Vector2d& c : corners(footprint(o))) include(c, 0);
  for (const GoalRegion& g : scene.goal_regions)
    for (const Vector2d& c : corners(footprint(g))) include(c, 0);
  if (goal_) include(goal_->centre, goal_->radius);
  // The tool may swing past the table's edge in transit: show that too, up to a limit, so that
  // one far-off point cannot shrink the table. Every picture of a run uses the same box, so that
  // its pictures line up side by side.
  const Vector2d lo_limit = lo - Vector2d::Constant(kToolOverhang_m), hi_limit = hi + Vector2d::Constant(kToolOverhang_m);
  const auto includeTool = [&](const Vector2d& p) { include(p.cwiseMax(lo_limit).cwiseMin(hi_limit), 0); };
  for (const RunFrame& f : run.trajectory) includeTool({f.tcp[0], f.tcp[1]});
  for (const RunCycle& c : run.cycles)
    if (c.forest)
      for (const Vector2d& p : c.forest->node_xy) includeTool(p);
  lo -= Vector2d::Constant(kViewMargin_m);
  hi += Vector2d::Constant(kViewMargin_m);

  // Top to bottom: caption, map (full width), legend.
  const double u = unit_;
  caption_ = captionLines();
  const double caption_h = kTitleSize * u * kLineSpacing + (caption_.size() - 1) * kCaptionSize * u * kLineSpacing;
  const double map_w = width_px - 2 * kMargin * u;
  const double map_h = map_w * (hi.y() - lo.y()) / (hi.x() - lo.x());
  map_ = {kMargin * u, kMargin * u + caption_h + kGap * u, map_w, map_h};
  view_ = WorldToPixel(lo, hi, map_);
  legend_.emplace(legendEntries(), map_w, u);
  legend_top_ = map_.y + map_.h + kGap * u;
  height_ = static_cast<int>(std::ceil(legend_top_ + legend_->height() + kMargin * u));
}

bool TopView::movedFromStart(size_t i) const {
  const Pose2& a = start_objects_[i];
  const Pose2& b = objects_[i];
  return std::hypot(a.x - b.x, a.y - b.y) > kMovedThreshold_m || std::abs(wrapAngle(a.yaw - b.yaw)) > kMovedThresholdYaw;
}

std::vector<std::string> TopView::captionLines() const {
  const RunFile& r = run_;
  std::vector<std::string> lines;
  switch (spec_.kind) {
    case PictureKind::Start: lines.push_back("Start state"); break;
    case PictureKind::Final: lines.push_back("Final state"); break;
    case PictureKind::Cycle: lines.push_back(fmt::format("Planning cycle {}", r.cycles[spec_.cycle].cycle)); break;
  }
  lines.back() += " \u2014 " + (r.scene_name.empty() ? r.scene.name : r.scene_name);
  const std::string outcome = r.success ? "success" : fmt::format("failure ({})", r.outcome);
  lines.push_back(fmt::format("Task {} \u00b7 planner {} \u00b7 seed {} \u00b7 {}", r.task.empty() ? r.scene.task.type : r.task,
                              r.planner.empty() ? "unnamed" : r.planner, r.seed, outcome));
  lines.push_back(fmt::format("Planning {} of {} \u00b7 {} \u00b7 {} \u00b7 {}", seconds(r.planning_time_s), seconds(r.budget_s),
                              counted(r.num_actions, "action"), counted(r.num_transit_motions, "transit motion"),
                              counted(static_cast<long>(r.cycles.size()), "cycle")));
  if (spec_.kind == PictureKind::Start) {
    long targets = 0;
    for (const ObjectSpec& o : r.scene.objects) targets += o.target;
    lines.push_back(fmt::format("{}{} · {} · heuristic {}", counted(static_cast<long>(r.scene.objects.size()), "object"),
                                targets > 0 ? fmt::format(" ({} target)", targets) : "",
                                counted(static_cast<long>(r.scene.obstacles.size()), "obstacle"), number(r.heuristic_start)));
  } else if (spec_.kind == PictureKind::Final) {
    lines.push_back(fmt::format("Tool path {:.2f} m in transit, {:.2f} m rearranging \u00b7 heuristic {} \u2192 {}",
                                r.transit_path_m, r.rearrange_path_m, number(r.heuristic_start), number(r.heuristic_final)));
  } else if (spec_.kind == PictureKind::Cycle) {
    const RunCycle& c = r.cycles[spec_.cycle];
    const std::set<int> trees(c.forest->tree.begin(), c.forest->tree.end());
    std::string chosen = c.planned ? fmt::format("chosen: tree {}, {} ({}{})", c.tree, counted(c.num_controls, "control"),
                                                 c.reason, c.transit ? ", with transit" : "")
                                   : "no segment chosen";
    lines.push_back(fmt::format("This cycle: planning {} \u00b7 {} in {} \u00b7 {}", seconds(c.planning_time_s),
                                counted(static_cast<long>(c.forest->node_xy.size()), "node"),
                                counted(static_cast<long>(trees.size()), "tree"), chosen));
  }
  return lines;
}

std::vector<LegendEntry> TopView::legendEntries() const {
  const Scene& scene = run_.scene;
  const double u = unit_;
  using S = LegendEntry::Swatch;
  std::vector<LegendEntry> e;

  const double bar_m = roundLength(0.15 * (map_.w / view_.pixelsPerMetre()));
  e.push_back({S::ScaleBar, std::nullopt, std::nullopt, bar_m * view_.pixelsPerMetre(), lengthLabel(bar_m)});

  // Objects by class (one entry when classes do not matter), then the target.
  std::set<int> classes;
  bool target = false;
  for (const ObjectSpec& o : scene.objects) {
    if (o.target) {
      target = true;
    } else {
      classes.insert(o.class_id);
    }
  }
  const bool by_class = isSorting(scene.task.type) || classes.size() > 1;
  for (int k : classes) {
    const Rgba c = palette::classColor(k);
    e.push_back({S::Box, c, Stroke{c.darker(0.45), 1.3 * u, {}}, 0, by_class ? fmt::format("Class {}", k) : "Object"});
  }
  if (target) e.push_back({S::Box, palette::kTarget, Stroke{palette::kTargetEdge, 2 * u, {}}, 0, "Target"});
  if (spec_.kind == PictureKind::Final) {
    bool any = false;
    for (size_t i = 0; i < objects_.size(); ++i) any = any || movedFromStart(i);
    if (any)
      e.push_back({S::Box, Rgba::hex(0x888888, 0.2), Stroke{Rgba::hex(0x888888, 0.7), 1.2 * u, {}}, 0, "Start position"});
  }
  if (!scene.obstacles.empty())
    e.push_back({S::Box, palette::kObstacle, Stroke{palette::kObstacleEdge, 1.3 * u, {}}, 0, "Obstacle"});

  // Goals: the relocating circle, goal regions and class hulls, tinted by class.
  if (goal_)
    e.push_back({S::Disc, palette::kTarget.withAlpha(palette::kGoalAlpha), Stroke{palette::kTarget.darker(0.45), 1.8 * u, {}},
                 8 * u, "Goal of the target"});
  if (!scene.goal_regions.empty()) {
    const Rgba c = palette::classColor(scene.goal_regions.front().class_id);
    e.push_back({S::Box, c.withAlpha(palette::kGoalAlpha), Stroke{c, 1.5 * u, {}}, 0,
                 scene.goal_regions.size() > 1 ? "Goal region (class colour)" : "Goal region"});
  }
  if (scene.task.type == "sorting" && !classes.empty()) {
    const Rgba c = palette::classColor(*classes.begin());
    e.push_back({S::Box, c.withAlpha(palette::kHullAlpha), Stroke{c.withAlpha(0.7), 1.2 * u, {}}, 0,
                 "Class convex hull"});
  }
  e.push_back({S::Disc, palette::kRobot, Stroke{palette::kRobot.darker(0.4), 1.2 * u, {}}, 8 * u, "Robot base"});

  // The tool: where it is, where it went.
  if (spec_.kind != PictureKind::Cycle && tcp_)
    e.push_back({S::Disc, palette::kBackground, Stroke{palette::kText, 2 * u, {}}, 5 * u, "Tool centre point"});
  if (spec_.kind == PictureKind::Final) {
    bool transit = false, rearrange = false;
    for (size_t k = 1; k < run_.trajectory.size(); ++k) {
      transit = transit || run_.trajectory[k].phase == RunFrame::Phase::Transit;
      rearrange = rearrange || run_.trajectory[k].phase == RunFrame::Phase::Rearrange;
    }
    if (transit)
      e.push_back({S::Line, std::nullopt, Stroke{palette::kTransitPath, 1.8 * u, {7 * u, 5 * u}}, 0, "Tool path, transit"});
    if (rearrange)
      e.push_back({S::Line, std::nullopt, Stroke{palette::kRearrangePath, 2.4 * u, {}}, 0, "Tool path, rearranging"});
  }

  // The forest: one colour per tree, roots, the chosen branch.
  if (spec_.kind == PictureKind::Cycle) {
    const ForestSnapshot& f = *run_.cycles[spec_.cycle].forest;
    for (int t : std::set<int>(f.tree.begin(), f.tree.end()))
      e.push_back({S::Disc, palette::treeColor(t), std::nullopt, 3.5 * u, fmt::format("Tree {}", t)});
    e.push_back({S::Disc, palette::kBackground, Stroke{palette::kText, 2.5 * u, {}}, 6 * u, "Root"});
    if (!f.chosen_branch.empty())
      e.push_back({S::Line, std::nullopt, Stroke{palette::kChosenBranch, 3.5 * u, {}}, 0, "Chosen branch"});
  }
  return e;
}

// The static picture: table with a 10 cm grid, goals, class hulls, obstacles, robot base.
void TopView::drawScene(Canvas& c) const {
  const Scene& scene = run_.scene;
  const double u = unit_;
  const Footprint table = footprint(scene.table);
  c.polygon(outline(table), palette::kTable, std::nullopt);

  // Grid lines at multiples of 10 cm in world coordinates, inside the table.
  const double x0 = scene.table.center_x - 0.5 * scene.table.size_x, x1 = x0 + scene.table.size_x;
  const double y0 = scene.table.center_y - 0.5 * scene.table.size_y, y1 = y0 + scene.table.size_y;
  const Stroke grid{palette::kGrid, 1 * u, {}};
  for (double x = std::ceil(x0 / kGrid_m + 1e-6) * kGrid_m; x < x1 - 1e-6; x += kGrid_m) c.polyline({{x, y0}, {x, y1}}, grid);
  for (double y = std::ceil(y0 / kGrid_m + 1e-6) * kGrid_m; y < y1 - 1e-6; y += kGrid_m) c.polyline({{x0, y}, {x1, y}}, grid);
  c.polygon(outline(table), std::nullopt, Stroke{palette::kTableEdge, 1.5 * u, {}});

  for (const GoalRegion& g : scene.goal_regions) {
    const Rgba col = palette::classColor(g.class_id);
    c.polygon(outline(footprint(g)), col.withAlpha(palette::kGoalAlpha), Stroke{col, 1.5 * u, {}});
  }
  if (goal_) {
    c.circle(goal_->centre, goal_->radius, palette::kTarget.withAlpha(palette::kGoalAlpha),
             Stroke{palette::kTarget.darker(0.45), 1.8 * u, {}});
    const Vector2d p = c.view()(goal_->centre);
    const Stroke cross{palette::kTarget.darker(0.45), 1.5 * u, {}};
    c.polylinePx({p - Vector2d(7 * u, 0), p + Vector2d(7 * u, 0)}, cross);
    c.polylinePx({p - Vector2d(0, 7 * u), p + Vector2d(0, 7 * u)}, cross);
  }

  // Sorting: the convex hull of each class's footprints (the goal compares these hulls).
  if (scene.task.type == "sorting") {
    std::map<int, std::vector<Point2>> points;
    for (size_t i = 0; i < scene.objects.size(); ++i)
      for (const Vector2d& p : corners(objectAt(scene.objects[i], objects_[i]))) points[scene.objects[i].class_id].push_back(p);
    for (auto& [k, pts] : points) {
      const Rgba col = palette::classColor(k);
      c.polygon(convexHull(std::move(pts)), col.withAlpha(palette::kHullAlpha), Stroke{col.withAlpha(0.7), 1.2 * u, {}});
    }
  }

  for (const ObstacleSpec& o : scene.obstacles)
    c.polygon(outline(footprint(o)), palette::kObstacle, Stroke{palette::kObstacleEdge, 1.3 * u, {}});

  // The robot base: a disc with an arrow along its x axis.
  const Pose2& base = scene.robot.base;
  const double r = kRobotBaseRadius_m;
  c.circle(xy(base), r, palette::kRobot, Stroke{palette::kRobot.darker(0.4), 1.2 * u, {}});
  const Vector2d along(std::cos(base.yaw), std::sin(base.yaw)), across(-along.y(), along.x());
  const Vector2d centre = xy(base);
  c.polyline({centre - 0.55 * r * along, centre + 0.3 * r * along}, Stroke{palette::kBackground, 2.5 * u, {}});
  c.polygon({centre + 0.75 * r * along, centre + 0.2 * r * along + 0.28 * r * across,
             centre + 0.2 * r * along - 0.28 * r * across},
            palette::kBackground, std::nullopt);
}

// Final pictures: a faint copy of each object that moved, where it started.
void TopView::drawStartOutlines(Canvas& c) const {
  const double u = unit_;
  for (size_t i = 0; i < objects_.size(); ++i) {
    if (!movedFromStart(i)) continue;
    const ObjectSpec& o = run_.scene.objects[i];
    const Rgba col = o.target ? palette::kTarget.darker(0.3) : palette::classColor(o.class_id);
    c.polygon(outline(objectAt(o, start_objects_[i])), col.withAlpha(0.2), Stroke{col.withAlpha(0.7), 1.2 * u, {}});
  }
}

// The tool centre point's path, one polyline per run of frames in the same phase; a segment
// belongs to the phase of the frame it ends at (as the run's path lengths count it).
void TopView::drawToolPath(Canvas& c) const {
  const double u = unit_;
  const Stroke transit{palette::kTransitPath, 1.8 * u, {7 * u, 5 * u}};
  const Stroke rearrange{palette::kRearrangePath, 2.4 * u, {}};
  const std::vector<RunFrame>& frames = run_.trajectory;
  size_t k = 1;
  while (k < frames.size()) {
    const RunFrame::Phase phase = frames[k].phase;
    std::vector<Vector2d> line = {Vector2d(frames[k - 1].tcp[0], frames[k - 1].tcp[1])};
    for (; k < frames.size() && frames[k].phase == phase; ++k) line.emplace_back(frames[k].tcp[0], frames[k].tcp[1]);
    if (phase == RunFrame::Phase::Start) continue;  // a restart is a jump, not a motion
    c.polyline(line, phase == RunFrame::Phase::Transit ? transit : rearrange);
  }
}

void TopView::drawObjects(Canvas& c) const {
  const double u = unit_;
  for (size_t i = 0; i < objects_.size(); ++i) {
    const ObjectSpec& o = run_.scene.objects[i];
    const Footprint f = objectAt(o, objects_[i]);
    if (o.target) {
      c.polygon(outline(f), palette::kTarget, Stroke{palette::kTargetEdge, 2 * u, {}});
    } else {
      const Rgba col = palette::classColor(o.class_id);
      c.polygon(outline(f), col, Stroke{col.darker(0.45), 1.3 * u, {}});
    }
  }
}

// The forest: edges parent -> child and nodes in their tree's colour, roots as rings, and the
// chosen branch as a thick line over everything, ending in a dot at the chosen node.
void TopView::drawForest(Canvas& c) const {
  const double u = unit_;
  const ForestSnapshot& f = *run_.cycles[spec_.cycle].forest;
  for (size_t i = 0; i < f.node_xy.size(); ++i)
    if (f.parent[i] >= 0)
      c.polyline({f.node_xy[f.parent[i]], f.node_xy[i]}, Stroke{palette::treeColor(f.tree[i]).withAlpha(0.8), 1.1 * u, {}});
  for (size_t i = 0; i < f.node_xy.size(); ++i)
    if (f.parent[i] >= 0) c.dot(f.node_xy[i], 2.3 * u, palette::treeColor(f.tree[i]), std::nullopt);
  if (!f.chosen_branch.empty()) {
    std::vector<Vector2d> branch;
    for (int n : f.chosen_branch) branch.push_back(f.node_xy[n]);
    c.polyline(branch, Stroke{palette::kBackground.withAlpha(0.85), 6.5 * u, {}});
    c.polyline(branch, Stroke{palette::kChosenBranch, 3.5 * u, {}});
    c.dot(branch.back(), 4.5 * u, palette::kChosenBranch, std::nullopt);
  }
  for (size_t i = 0; i < f.node_xy.size(); ++i)
    if (f.parent[i] < 0) c.dot(f.node_xy[i], 6 * u, palette::kBackground, Stroke{palette::treeColor(f.tree[i]), 2.5 * u, {}});
}

// The title on its own line, then the smaller lines under it (the heights the layout reserved).
void TopView::drawCaption(Canvas& c) const {
  const double u = unit_;
  const double top = kMargin * u;
  c.text({kMargin * u, top + kTitleSize * u}, caption_.front(), {kTitleSize * u, true}, palette::kText);
  for (size_t i = 1; i < caption_.size(); ++i) {
    const double block = top + kTitleSize * u * kLineSpacing + (i - 1) * kCaptionSize * u * kLineSpacing;
    c.text({kMargin * u, block + 1.05 * kCaptionSize * u}, caption_[i], {kCaptionSize * u, false},
           i == 1 ? palette::kText : palette::kMutedText);
  }
}

void TopView::draw(Canvas& c) const {
  c.fillAll(palette::kBackground);
  drawCaption(c);
  c.setView(view_);
  c.clip(map_);
  drawScene(c);
  if (spec_.kind == PictureKind::Final) {
    drawStartOutlines(c);
    drawToolPath(c);
  }
  drawObjects(c);
  if (spec_.kind == PictureKind::Cycle) drawForest(c);
  if (tcp_ && spec_.kind != PictureKind::Cycle)
    c.dot({(*tcp_)[0], (*tcp_)[1]}, 5 * unit_, palette::kBackground, Stroke{palette::kText, 2 * unit_, {}});
  c.resetClip();
  legend_->draw(c, {map_.x, legend_top_});
}

}  // namespace kdrrf::viz
