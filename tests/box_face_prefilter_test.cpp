// The box-face prefilter (model/box_face_prefilter.h) changes no contact: in the planner's world
// and the full executor's, at states the planner reaches and at random arm configurations (the
// arm into the table, into itself, into the objects), every pair it skips is one MuJoCo's collider
// finds no contact for, and mj_collision's contacts are the same, bit for bit, with it and without.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <tuple>
#include <vector>

#include "fixtures.h"
#include "planner_states.h"
#include "kdrrf/model/box_face_prefilter.h"
#include "kdrrf/model/random.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/scene_generator.h"
#include "kdrrf/world/full_world.h"

namespace kdrrf {
namespace {

// The forest nodes of planning cycles of kdrrf on `scene`, and as many states with the arm at
// random joints (uniform within its limits) and the objects where those nodes have them.
std::vector<State> statesOf(const Scene& scene, std::uint64_t seed) {
  std::vector<State> states = testing::forestStates(scene, plannerParams("kdrrf", scene.task.type), seed, 12, 60);
  Rng rng(seed);
  const size_t planned = states.size();
  for (size_t k = 0; k < planned; ++k) {
    State q = states[k];
    q.setRobot(testing::randomJoints(rng));
    states.push_back(q);
  }
  return states;
}

struct Count {
  long box_pairs = 0, skipped = 0, contacts = 0;
};

// Every field of every contact, bit for bit (not the struct's trailing padding, which holds
// whatever the allocator left there).
bool sameContacts(const mjData* a, const mjData* b) {
  if (a->ncon != b->ncon) return false;
  constexpr size_t kFields = offsetof(mjContact, efc_address) + sizeof(int);
  for (int i = 0; i < a->ncon; ++i)
    if (std::memcmp(&a->contact[i], &b->contact[i], kFields) != 0) return false;
  return true;
}

// Collides d at its current kinematics with the prefilter on and off (into `off`), and checks each
// box pair the prefilter would skip with MuJoCo's own collider.
void checkState(const mjModel* m, mjData* on, mjData* off, Count& count) {
  detail::setBoxFacePrefilter(false);
  // The prefilter's entries are off: these are MuJoCo's colliders (the box-box one guarded).
  std::vector<mjContact> con(mjMAXCONPAIR);
  for (int b = 0; b < m->ngeom; ++b) {
    if (m->geom_type[b] != mjGEOM_BOX) continue;
    for (int g = 0; g < m->ngeom; ++g) {
      const int t = m->geom_type[g];
      if (g == b || !(t == mjGEOM_SPHERE || t == mjGEOM_CAPSULE || (t == mjGEOM_BOX && g > b))) continue;
      if (m->geom_bodyid[g] == m->geom_bodyid[b]) continue;
      const mjtNum margin = std::max(m->geom_margin[g], m->geom_margin[b]);
      ++count.box_pairs;
      if (!separatedByBoxFace(m, on, b, g, margin)) continue;
      ++count.skipped;
      const int g1 = t == mjGEOM_BOX ? b : g, g2 = t == mjGEOM_BOX ? g : b;
      EXPECT_EQ(mjCOLLISIONFUNC[m->geom_type[g1]][m->geom_type[g2]](m, on, con.data(), g1, g2, margin), 0)
          << "geoms " << g1 << " and " << g2 << " are separated by a face, yet the collider finds a contact";
    }
  }
  mj_collision(m, off);
  detail::setBoxFacePrefilter(true);
  mj_collision(m, on);
  count.contacts += on->ncon;
  EXPECT_TRUE(sameContacts(on, off)) << on->ncon << " contacts with the prefilter, " << off->ncon << " without";
}

TEST(BoxFacePrefilter, ChangesNoContactInEitherWorld) {
  for (const auto& [task, seed, n] : {std::tuple{"relocating", 1, 36}, std::tuple{"sorting", 2, 9},
                                      std::tuple{"grasping", 3, 20}}) {
    GeneratorOptions options;
    options.num_objects = n;
    const Scene scene = generateScene(task, seed, options);
    const std::vector<State> states = statesOf(scene, seed);
    ASSERT_GT(states.size(), 40u) << task;
    World world(scene);
    FullWorld full(scene);
    MjDataPtr on = world.makeData(), off = world.makeData();
    MjDataPtr full_on = full.makeData(), full_off = full.makeData();
    Count planner_count, full_count;
    for (const State& q : states) {
      world.loadState(q, on.get());
      world.loadState(q, off.get());
      checkState(world.model(), on.get(), off.get(), planner_count);
      full.loadState(q, full_on.get());
      full.loadState(q, full_off.get());
      checkState(full.model(), full_on.get(), full_off.get(), full_count);
    }
    // The test sees contacts, and the prefilter skips most box pairs, so both checks have work.
    for (const Count* c : {&planner_count, &full_count}) {
      EXPECT_GT(c->contacts, static_cast<long>(states.size()) / 4) << task;
      EXPECT_GT(c->skipped, c->box_pairs / 2) << task;
    }
    std::printf("%s N = %d, %zu states: planner world %ld of %ld box pairs skipped, %ld contacts; full world %ld "
                "of %ld, %ld contacts\n",
                task, n, states.size(), planner_count.skipped, planner_count.box_pairs, planner_count.contacts,
                full_count.skipped, full_count.box_pairs, full_count.contacts);
  }
}

}  // namespace
}  // namespace kdrrf
