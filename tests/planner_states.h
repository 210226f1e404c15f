// States the planner reaches: the forest nodes of its planning cycles, for tests that check a
// mechanism at the states it meets in use.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "kdrrf/planners/forest_planner.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::testing {

// The forest nodes of up to `cycles` planning cycles with `params` on `scene` (400 budget polls
// each), each cycle from the last one's predicted end, until at least `enough` states are in.
inline std::vector<State> forestStates(const Scene& scene, const ParamSet& params, std::uint64_t seed, int cycles,
                                       size_t enough = std::numeric_limits<size_t>::max()) {
  World world(scene);
  const auto task = makeTask(scene);
  ForestPlanner planner(world, *task, params, seed);
  std::vector<State> states;
  State current = world.initialState();
  for (int c = 0; c < cycles && states.size() < enough; ++c) {
    int calls = 0;
    const auto segment = planner.plan(current, [&] { return ++calls > 400; });
    const Forest& forest = planner.forest();
    for (int i = 0; i < forest.size(); ++i) states.push_back(forest.node(i).state);
    if (!segment || segment->predicted.empty()) break;
    current = segment->predicted.back();
  }
  return states;
}

}  // namespace kdrrf::testing
