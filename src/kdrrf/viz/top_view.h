// What a picture of a run shows, seen from above (x right, y up, metres to pixels):
//   start   the table, obstacles, goal, robot base, the objects where they started and the tool;
//   final   the same with the objects where they ended, faint outlines where they started and the
//           tool centre point's path, dashed in transit and solid while rearranging;
//   cycle   one planning cycle's forest (nodes per tree, edges, roots, the chosen branch thick)
//           over the objects as they were when that cycle began.
// Class hulls are drawn for the sorting task. Every picture has a caption (task, planner, seed,
// outcome, planning time, actions, transit motions), a legend and a scale bar. All pictures of a
// run share one scale and map position, so that they can be set side by side.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "kdrrf/viz/canvas.h"
#include "kdrrf/viz/legend.h"
#include "kdrrf/viz/run_file.h"

namespace kdrrf::viz {

enum class PictureKind { Start, Final, Cycle };

struct PictureSpec {
  PictureKind kind = PictureKind::Start;
  size_t cycle = 0;  // Cycle pictures: index into RunFile::cycles, a cycle with a forest snapshot
};

// The layout of one picture, computed on construction; draw() may then be called on any canvas
// (the SVG's and the PNG's). Keeps a reference to `run`, which must outlive it.
class TopView {
 public:
  // Throws std::invalid_argument for a cycle index out of range or a cycle without a snapshot.
  TopView(const RunFile& run, const PictureSpec& spec, int width_px);

  int width() const { return width_; }
  int height() const { return height_; }
  // Where a world point (m) lands in the picture (px): for tests and callers adding marks.
  const WorldToPixel& view() const { return view_; }
  // The object poses the picture shows.
  const std::vector<Pose2>& objects() const { return objects_; }

  void draw(Canvas& canvas) const;

 private:
  struct RelocatingGoal {
    Eigen::Vector2d centre;
    double radius = 0;
  };

  std::vector<std::string> captionLines() const;
  std::vector<LegendEntry> legendEntries() const;
  void drawScene(Canvas& canvas) const;
  void drawStartOutlines(Canvas& canvas) const;
  void drawToolPath(Canvas& canvas) const;
  void drawObjects(Canvas& canvas) const;
  void drawForest(Canvas& canvas) const;
  void drawCaption(Canvas& canvas) const;
  bool movedFromStart(size_t object) const;

  const RunFile& run_;
  PictureSpec spec_;
  double unit_;  // 1 for a picture 1000 px wide: every size scales with it
  int width_ = 0, height_ = 0;
  std::vector<Pose2> start_objects_, objects_;
  std::optional<std::array<double, 4>> tcp_;  // the tool where the picture's state has it
  std::optional<RelocatingGoal> goal_;
  std::vector<std::string> caption_;
  PixelRect map_;
  WorldToPixel view_;
  std::optional<Legend> legend_;
  double legend_top_ = 0;
};

}  // namespace kdrrf::viz
