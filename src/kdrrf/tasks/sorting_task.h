// Sorting without goal regions (paper Sec. V, defined as in Ren et al. IROS 2022): the objects'
// classes must end up apart, i.e. the convex hulls of the classes' footprints pairwise at least
// eps_d apart. The heuristic pulls each class together and the classes' centroids apart (in the
// spirit of Song et al. IROS 2020). Formulas and choices: docs/tasks.md.
#pragma once

#include <vector>

#include "kdrrf/tasks/planar_hull.h"
#include "kdrrf/tasks/task.h"

namespace kdrrf {

struct SortingParams {
  double eps_d = 0.05;      // m: minimum distance between the convex hulls of two classes
  double w_compact = 1.0;   // heuristic weight of the compactness term (per m^2)
  double w_separate = 1.0;  // heuristic weight of the separation term (per m^2)
};

class SortingTask final : public Task {
 public:
  // Throws std::invalid_argument unless the objects span at least two classes.
  SortingTask(const Scene& scene, const SortingParams& params);

  std::string name() const override { return "sorting"; }
  // Every pair of class hulls at least eps_d apart.
  bool goal(const State& q, const Pose2& tcp) const override;
  // h = w_compact sum_i sum_{j in B_i} (|p_j - c_i| - rho_i)_+^2
  //   + w_separate sum_{i<k} (eps_d + R_i + R_k - |c_i - c_k|)_+^2;   0 implies the goal.
  double heuristic(const State& q, const Pose2& tcp) const override;
  std::vector<Eigen::Vector3d> objectGradients(const State& q, const Pose2& tcp) const override;

  const SortingParams& params() const { return params_; }
  int numClasses() const { return static_cast<int>(classes_.size()); }
  // Class k (0..L-1, ascending class_id): its class_id, member objects, compact radius rho and
  // enclosing radius R (see docs/tasks.md).
  struct ClassInfo {
    int class_id = 0;
    std::vector<int> members;
    double rho = 0;
    double enclosing_radius = 0;
  };
  const std::vector<ClassInfo>& classes() const { return classes_; }
  // The convex hull of each class's footprints in q.
  std::vector<Polygon2> classHulls(const State& q) const;
  // The smallest distance between two class hulls in q.
  double minHullDistance(const State& q) const;

 private:
  std::vector<Point2> centroids(const State& q) const;

  SortingParams params_;
  std::vector<ClassInfo> classes_;
  std::vector<double> size_x_, size_y_;  // per object
};

}  // namespace kdrrf
