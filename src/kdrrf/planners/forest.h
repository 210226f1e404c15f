// The forest F of kdRRF: kinodynamic trees whose nodes are system states and whose edges are
// controls (Sec. IV). Nodes live in one pool, indexed by int; each node stores its state compactly
// (no mjData), so a node costs about sizeof(ForestNode) + (7 + 6N) doubles: 1.9 KiB at N = 36.
// Nearest-neighbour queries over all trees go through OMPL's GNAT (exact), or a linear scan kept
// as the ground truth for tests.
#pragma once

#include <memory>
#include <vector>

#include <ompl/datastructures/NearestNeighbors.h>

#include "kdrrf/planners/state_metric.h"
#include "kdrrf/planners/transit_planner.h"

namespace kdrrf {

struct ForestNode {
  State state;
  Pose2 tcp;          // tool centre point, for the metric and the pictures
  Twist2 control;     // the edge from the parent (unused at a root)
  double heuristic = 0;
  int parent = -1;    // -1 at a root
  int tree = 0;
  int depth = 0;      // number of controls from the root
  int children = 0;
};

class Forest {
 public:
  enum class Index { Gnat, Linear };
  explicit Forest(StateMetric metric, Index index = Index::Gnat);
  ~Forest();

  void clear();
  // Adds a tree whose root is `state`, reached from the current configuration by `transit`.
  int addRoot(State state, const Pose2& tcp, double heuristic, JointPath transit);
  int addNode(int parent, State state, const Pose2& tcp, const Twist2& control, double heuristic);

  int size() const { return static_cast<int>(nodes_.size()); }
  int numTrees() const { return static_cast<int>(roots_.size()); }
  const ForestNode& node(int i) const { return nodes_[i]; }
  int root(int tree) const { return roots_[tree]; }
  const JointPath& transit(int tree) const { return transits_[tree]; }
  int latest() const { return size() - 1; }
  int treeSize(int tree) const { return tree_sizes_[tree]; }
  const StateMetric& metric() const { return metric_; }

  // The node nearest (state, tcp) under the metric, over every tree.
  int nearest(const State& state, const Pose2& tcp) const;
  // The non-root leaf with the lowest heuristic (Alg. 4, line 8), or -1 if every node is a root.
  int bestLeaf() const;
  // The non-root node with the lowest heuristic, leaf or not, or -1 (forest_limit_node = best).
  int bestNode() const;
  // Node indices from the root to `node`, root first.
  std::vector<int> branch(int node) const;
  // Heap and object bytes of the stored nodes (states included), for the memory budget.
  size_t memoryBytes() const;

 private:
  double distance(int a, int b) const;
  // The non-root node (a leaf, when leaves_only) with the lowest heuristic, the first on ties; -1 if none.
  int bestNonRoot(bool leaves_only) const;

  StateMetric metric_;
  std::vector<ForestNode> nodes_;
  std::vector<int> roots_, tree_sizes_;
  std::vector<JointPath> transits_;
  std::unique_ptr<ompl::NearestNeighbors<int>> index_;
  // The query of nearest(), reached through the index's distance function as node id -1.
  mutable const State* query_state_ = nullptr;
  mutable Pose2 query_tcp_;
};

}  // namespace kdrrf
