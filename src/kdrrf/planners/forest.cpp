#include "kdrrf/planners/forest.h"

#include <limits>

#include <iostream>  // NearestNeighborsGNATNoThreadSafety.h uses std::cout without including it

#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>

namespace kdrrf {

Forest::Forest(StateMetric metric, Index index) : metric_(metric) {
  if (index == Index::Gnat)
    index_ = std::make_unique<ompl::NearestNeighborsGNATNoThreadSafety<int>>();
  else
    index_ = std::make_unique<ompl::NearestNeighborsLinear<int>>();
  index_->setDistanceFunction([this](const int& a, const int& b) { return distance(a, b); });
}

Forest::~Forest() = default;

double Forest::distance(int a, int b) const {
  const State& sa = a < 0 ? *query_state_ : nodes_[a].state;
  const Pose2& ta = a < 0 ? query_tcp_ : nodes_[a].tcp;
  const State& sb = b < 0 ? *query_state_ : nodes_[b].state;
  const Pose2& tb = b < 0 ? query_tcp_ : nodes_[b].tcp;
  return metric_.distance(ta, sa, tb, sb);
}

void Forest::clear() {
  index_->clear();
  nodes_.clear();
  roots_.clear();
  tree_sizes_.clear();
  transits_.clear();
}

int Forest::addRoot(State state, const Pose2& tcp, double heuristic, JointPath transit) {
  ForestNode n;
  n.state = std::move(state);
  n.tcp = tcp;
  n.heuristic = heuristic;
  n.tree = numTrees();
  nodes_.push_back(std::move(n));
  roots_.push_back(latest());
  tree_sizes_.push_back(1);
  transits_.push_back(std::move(transit));
  index_->add(latest());
  return latest();
}

int Forest::addNode(int parent, State state, const Pose2& tcp, const Twist2& control, double heuristic) {
  ForestNode n;
  n.state = std::move(state);
  n.tcp = tcp;
  n.control = control;
  n.heuristic = heuristic;
  n.parent = parent;
  n.tree = nodes_[parent].tree;
  n.depth = nodes_[parent].depth + 1;
  nodes_[parent].children++;
  tree_sizes_[n.tree]++;
  nodes_.push_back(std::move(n));
  index_->add(latest());
  return latest();
}

int Forest::nearest(const State& state, const Pose2& tcp) const {
  query_state_ = &state;
  query_tcp_ = tcp;
  const int found = index_->nearest(-1);
  query_state_ = nullptr;
  return found;
}

int Forest::bestNonRoot(bool leaves_only) const {
  int best = -1;
  double best_h = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size(); ++i) {
    const ForestNode& n = nodes_[i];
    if (n.parent < 0 || (leaves_only && n.children > 0)) continue;
    if (n.heuristic < best_h) best = i, best_h = n.heuristic;
  }
  return best;
}

int Forest::bestLeaf() const { return bestNonRoot(true); }

int Forest::bestNode() const { return bestNonRoot(false); }

std::vector<int> Forest::branch(int node) const {
  std::vector<int> path;
  for (int i = node; i >= 0; i = nodes_[i].parent) path.push_back(i);
  return {path.rbegin(), path.rend()};
}

size_t Forest::memoryBytes() const {
  size_t bytes = 0;
  for (const ForestNode& n : nodes_) bytes += sizeof(ForestNode) - sizeof(State) + n.state.memoryBytes();
  return bytes;
}

}  // namespace kdrrf
