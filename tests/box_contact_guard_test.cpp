#include <algorithm>
#include <array>
#include <vector>

#include <gtest/gtest.h>

#include "fixtures.h"
#include "kdrrf/model/box_contact_guard.h"
#include "kdrrf/model/mujoco_support.h"

namespace kdrrf {
namespace {

using testing::cube;
using testing::kReadyJoints;

ObjectSpec box(const std::string& id, double x, double y, double sx, double sy, double sz) {
  ObjectSpec o = cube(id, x, y);
  o.size_x = sx, o.size_y = sy, o.size_z = sz;
  return o;
}

// The deepest contact between the scene's two objects (and how many there are) in d's contacts.
double deepestObjectContact(const mjModel* m, const mjData* d, int* count) {
  const int g1 = mj_name2id(m, mjOBJ_GEOM, "obj0_geom"), g2 = mj_name2id(m, mjOBJ_GEOM, "obj1_geom");
  EXPECT_GE(g1, 0);
  EXPECT_GE(g2, 0);
  *count = 0;
  double deepest = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    if ((con.geom1 == g1 && con.geom2 == g2) || (con.geom1 == g2 && con.geom2 == g1)) {
      ++*count;
      deepest = std::max(deepest, -con.dist);
    }
  }
  return deepest;
}

struct PhantomCase {
  const char* name;  // the test's name suffix (without it gtest names a case by its bytes, a pointer among them)
  std::array<double, 3> size_a, size_b;
  Pose2 pose_a, pose_b;
  double raw_depth;  // what MuJoCo's own collider reports (m)
};

// Pairs of boxes of the sim suite resting against each other, about 0.01 mm deep, where MuJoCo's
// box-box collider returned phantom contacts that kicked them apart at 0.15-0.35 m/s in the next
// step (executor states of build 0adbd87676, whose transits then "moved" them 2-3 mm). Guarded, no
// contact of the pair is deeper than their true overlap.
class PhantomContact : public ::testing::TestWithParam<PhantomCase> {};

TEST_P(PhantomContact, IsDropped) {
  const PhantomCase& c = GetParam();
  SCOPED_TRACE(c.name);
  Scene s;
  s.name = "phantom-contact";
  s.task.type = "sorting";
  s.physics.timestep = 0.008;
  s.objects = {box("a", 0.40, 0.0, c.size_a[0], c.size_a[1], c.size_a[2]),
               box("b", 0.60, 0.0, c.size_b[0], c.size_b[1], c.size_b[2])};
  World world(s);
  MjDataPtr d = world.makeData();
  State q(2);
  q.setRobot(kReadyJoints);
  q.setObject(0, c.pose_a);
  q.setObject(1, c.pose_b);
  world.loadState(q, d.get());
  const mjModel* m = world.model();
  const long dropped_before = phantomBoxContactsDropped();
  mujocoCall(d.get(), "mj_forward", [&] { mj_forward(m, d.get()); });
  int touching = 0;
  EXPECT_LT(deepestObjectContact(m, d.get(), &touching), 1e-4) << "a contact deeper than the true overlap survived";
  EXPECT_GT(phantomBoxContactsDropped(), dropped_before);

  // The same pair through MuJoCo's own collider: the phantom is there (if a later MuJoCo fixes
  // it, this expectation says so and the guard can go).
  std::array<mjContact, mjMAXCONPAIR> raw{};
  const int n = detail::unguardedBoxBox()(m, d.get(), raw.data(), mj_name2id(m, mjOBJ_GEOM, "obj0_geom"),
                                          mj_name2id(m, mjOBJ_GEOM, "obj1_geom"), 0);
  double raw_deepest = 0;
  for (int i = 0; i < n; ++i) raw_deepest = std::max(raw_deepest, -raw[i].dist);
  EXPECT_NEAR(raw_deepest, c.raw_depth, 1e-3) << "MuJoCo's box-box collider no longer returns the phantom";
  EXPECT_GT(n, touching);
}

INSTANTIATE_TEST_SUITE_P(
    SimSuite, PhantomContact,
    ::testing::Values(
        // sim/sorting-goals/kdrrf seed 9 at 15.072 s, obj1 and obj7: face to face
        PhantomCase{"FaceToFace", {0.05246357772989435, 0.05088450291913371, 0.04661844715906934},
                    {0.05124875858115574, 0.05363275486316554, 0.05269239706636964},
                    {0.54365489557749791, -0.06428187411803557, -2.1534686349373628},
                    {0.47577273336374015, -0.08657233154989552, -0.33832022156896563}, 0.0545},
        // sim/sorting-goals/kdrrf seed 1 at 51.312 s, obj0 and obj4: 12.5 degrees apart
        PhantomCase{"AtAnAngle", {0.04952336242352048, 0.04720327031260876, 0.04738423629253597},
                    {0.05342153738003764, 0.04857109033913867, 0.048877794780598935},
                    {0.46990826550004966, -0.050440457085699691, -1.9809973708279978},
                    {0.41668899025364531, -0.0481654515147944, -1.7627596368733836}, 0.0164}),
    [](const ::testing::TestParamInfo<PhantomCase>& info) { return std::string(info.param.name); });

// Boxes pressed 2 mm into each other (deeper than the planner's soft contacts get in the suites)
// keep their contacts: the guard drops only the impossible. MuJoCo 2.2.2 reports this face-face
// overlap as 1 mm deep (its box-box depth is halved here; measured), which the guard leaves alone.
TEST(BoxContactGuard, KeepsARealDeepContact) {
  Scene s;
  s.name = "deep-contact";
  s.task.type = "sorting";
  s.objects = {cube("a", 0.40, 0.0), cube("b", 0.60, 0.0)};
  World world(s);
  MjDataPtr d = world.makeData();
  State q(2);
  q.setRobot(kReadyJoints);
  q.setObject(0, {0.50, 0.0, 0.0});
  q.setObject(1, {0.548, 0.01, 0.0});  // 5 cm cubes 4.8 cm apart: 2 mm of overlap
  world.loadState(q, d.get());
  mujocoCall(d.get(), "mj_forward", [&] { mj_forward(world.model(), d.get()); });
  int touching = 0;
  EXPECT_NEAR(deepestObjectContact(world.model(), d.get(), &touching), 0.001, 1e-4);
  EXPECT_GT(touching, 0);
}

}  // namespace
}  // namespace kdrrf
