// The four tasks: goal criteria on hand-built states (boundaries included), heuristic values and
// monotonicity, analytic gradients against central differences, and the registry's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "kdrrf/model/random.h"
#include "kdrrf/tasks/grasping_task.h"
#include "kdrrf/tasks/relocating_task.h"
#include "kdrrf/tasks/sorting_goals_task.h"
#include "kdrrf/tasks/sorting_task.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf {
namespace {

ObjectSpec cube(const std::string& id, Pose2 pose, int class_id = 0, bool target = false, double size = 0.05) {
  ObjectSpec o;
  o.id = id;
  o.pose = pose;
  o.class_id = class_id;
  o.target = target;
  o.size_x = o.size_y = o.size_z = size;
  return o;
}

Scene sceneOf(const std::string& type, std::vector<ObjectSpec> objects, std::map<std::string, double> params = {}) {
  Scene s;
  s.objects = std::move(objects);
  s.task.type = type;
  s.task.params = std::move(params);
  return s;
}

State stateOf(const Scene& s) {
  State q(static_cast<int>(s.objects.size()));
  for (size_t i = 0; i < s.objects.size(); ++i) q.setObject(static_cast<int>(i), s.objects[i].pose);
  return q;
}

// The message of the std::invalid_argument that f throws ("" if none).
template <class F>
std::string invalidArgument(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Random object poses in a 0.5 m x 0.8 m patch and a random tool pose.
void randomize(State& q, Pose2& tcp, Rng& rng) {
  for (int i = 0; i < q.numObjects(); ++i)
    q.setObject(i, {uniform(rng, 0.3, 0.8), uniform(rng, -0.4, 0.4), uniform(rng, -kPi, kPi)});
  tcp = {uniform(rng, 0.3, 0.8), uniform(rng, -0.4, 0.4), uniform(rng, -kPi, kPi)};
}

void expectGradientsMatch(const Task& task, State q, int trials, std::uint64_t seed) {
  Rng rng(seed);
  Pose2 tcp;
  for (int t = 0; t < trials; ++t) {
    randomize(q, tcp, rng);
    const auto analytic = task.objectGradients(q, tcp);
    const auto numeric = task.numericObjectGradients(q, tcp);
    ASSERT_EQ(analytic.size(), numeric.size());
    for (size_t i = 0; i < analytic.size(); ++i)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(analytic[i][k], numeric[i][k], 1e-6) << "trial " << t << " object " << i;
  }
}

// ---- grasping ------------------------------------------------------------------------------

Scene graspScene(std::map<std::string, double> params = {}, double size_x = 0.05, double size_y = 0.05) {
  ObjectSpec target = cube("t", {0.5, 0.25, 0.0}, 0, true);
  target.size_x = size_x;
  target.size_y = size_y;
  return sceneOf("grasping", {cube("a", {0.7, -0.2, 0.3}), target, cube("b", {0.4, 0.3, 1.0})}, std::move(params));
}

TEST(GraspingTask, GoalInsideAndOutsideTheGraspRegion) {
  const Scene s = graspScene();
  const auto task = makeTask(s);
  EXPECT_EQ(task->name(), "grasping");
  const State q = stateOf(s);
  EXPECT_TRUE(task->goal(q, {0.5, 0.25, 0.0}));
  EXPECT_DOUBLE_EQ(task->heuristic(q, {0.5, 0.25, 0.0}), 0.0);
  // Tool yaw 0: x_h runs along world x, y_h along world y.
  EXPECT_TRUE(task->goal(q, {0.49, 0.26, 0.0}));
  EXPECT_FALSE(task->goal(q, {0.48, 0.25, 0.0}));  // 2 cm along tool x
  EXPECT_FALSE(task->goal(q, {0.5, 0.23, 0.0}));   // 2 cm along the closing axis
  // Tool yaw pi/2: the region turns with the hand.
  EXPECT_TRUE(task->goal(q, {0.49, 0.25, kPi / 2}));   // 1 cm along tool y
  EXPECT_FALSE(task->goal(q, {0.48, 0.25, kPi / 2}));  // 2 cm along tool y
  EXPECT_TRUE(task->goal(q, {0.5, 0.24, kPi / 2}));    // 1 cm along tool x
  EXPECT_FALSE(task->goal(q, {0.5, 0.23, kPi / 2}));   // 2 cm along tool x
}

TEST(GraspingTask, RegionBoundaryIsInside) {
  // Binary fractions, so the boundary is hit exactly.
  const Scene s = graspScene({{"region_half_depth", 0.015625}, {"region_half_width", 0.0078125}});
  const auto task = makeTask(s);
  const State q = stateOf(s);
  EXPECT_TRUE(task->goal(q, {0.5 - 0.015625, 0.25, 0.0}));
  EXPECT_TRUE(task->goal(q, {0.5 + 0.015625, 0.25, 0.0}));
  EXPECT_FALSE(task->goal(q, {0.5 - 0.015625 - 1e-9, 0.25, 0.0}));
  EXPECT_TRUE(task->goal(q, {0.5, 0.25 - 0.0078125, 0.0}));
  EXPECT_FALSE(task->goal(q, {0.5, 0.25 - 0.0078125 - 1e-9, 0.0}));
}

TEST(GraspingTask, YawWithinEpsAlphaOfAFaceNormal) {
  Scene s = graspScene();
  const auto task = makeTask(s);
  State q = stateOf(s);
  const auto at = [&](double tool_yaw) { return task->goal(q, {0.5, 0.25, tool_yaw}); };
  EXPECT_TRUE(at(0.2));  // exactly eps_alpha
  EXPECT_TRUE(at(-0.2));
  EXPECT_FALSE(at(0.2 + 1e-9));
  EXPECT_FALSE(at(-0.2 - 1e-9));
  EXPECT_TRUE(at(kPi / 2 + 0.1));  // the other pair of faces
  EXPECT_TRUE(at(kPi - 0.1));
  EXPECT_TRUE(at(-kPi / 2));
  EXPECT_FALSE(at(kPi / 4));  // between two feasible angles
  // Object yaw beyond (-pi, pi]: the criterion is periodic.
  q.setObject(1, {0.5, 0.25, 7.0});
  EXPECT_TRUE(at(7.0 - 2 * kPi + 0.15));
  EXPECT_TRUE(at(7.0 + 3 * kPi / 2));
  EXPECT_FALSE(at(7.0 + kPi / 4));
}

TEST(GraspingTask, ElongatedTargetOnlyAcrossItsNarrowSide) {
  {
    const Scene s = graspScene({}, 0.1, 0.05);  // only size_y fits: tool yaw = object yaw + k pi
    const auto task = makeTask(s);
    const State q = stateOf(s);
    EXPECT_TRUE(task->goal(q, {0.5, 0.25, 0.0}));
    EXPECT_TRUE(task->goal(q, {0.5, 0.25, kPi}));
    EXPECT_FALSE(task->goal(q, {0.5, 0.25, kPi / 2}));
    EXPECT_NEAR(task->heuristic(q, {0.5, 0.25, kPi / 2}), 0.3 * kPi / 2, 1e-12);
  }
  {
    const Scene s = graspScene({}, 0.05, 0.1);  // only size_x fits: tool yaw = object yaw + pi/2 + k pi
    const auto task = makeTask(s);
    const State q = stateOf(s);
    EXPECT_FALSE(task->goal(q, {0.5, 0.25, 0.0}));
    EXPECT_TRUE(task->goal(q, {0.5, 0.25, kPi / 2}));
    EXPECT_TRUE(task->goal(q, {0.5, 0.25, -kPi / 2 + 0.1}));
  }
  EXPECT_NE(invalidArgument([] { makeTask(graspScene({}, 0.1, 0.09)); }).find("does not fit"), std::string::npos);
}

TEST(GraspingTask, HeuristicValueAndMonotonicity) {
  Scene s = graspScene();
  const auto task = makeTask(s);
  State q = stateOf(s);
  const Pose2 tcp{0.4, 0.25, 0.1};
  EXPECT_NEAR(task->heuristic(q, tcp), 0.7 * 0.1 + 0.3 * 0.1, 1e-12);
  // The target moving towards the tool, and turning onto a grasp angle, lowers h.
  double last = task->heuristic(q, tcp);
  for (int k = 1; k <= 5; ++k) {
    q.setObject(1, {0.5 - 0.015 * k, 0.25, 0.02 * k});
    const double h = task->heuristic(q, tcp);
    EXPECT_LT(h, last);
    last = h;
  }
  // Only the target matters.
  q.setObject(0, {0.3, 0.3, 2.0});
  EXPECT_DOUBLE_EQ(task->heuristic(q, tcp), last);
}

TEST(GraspingTask, AnalyticGradientMatchesFiniteDifferences) {
  const Scene s = graspScene();
  const auto task = makeTask(s);
  expectGradientsMatch(*task, stateOf(s), 20, 1);
  const Scene narrow = graspScene({}, 0.1, 0.05);
  expectGradientsMatch(*makeTask(narrow), stateOf(narrow), 20, 2);
}

// ---- relocating ----------------------------------------------------------------------------

Scene relocScene(double gx = 0.5, double gy = 0.25, double radius = 0.125) {
  return sceneOf("relocating", {cube("a", {0.3, 0.0, 0.0}), cube("t", {0.6, -0.2, 0.5}, 0, true)},
                 {{"goal_x", gx}, {"goal_y", gy}, {"goal_radius", radius}});
}

TEST(RelocatingTask, GoalWithinTheRadiusBoundaryIncluded) {
  const Scene s = relocScene();
  const auto task = makeTask(s);
  EXPECT_EQ(task->name(), "relocating");
  State q = stateOf(s);
  const Pose2 tcp{0.3, 0.0, 0.0};
  EXPECT_FALSE(task->goal(q, tcp));
  q.setObject(1, {0.5 + 0.125, 0.25, 0.0});  // exactly on the circle
  EXPECT_TRUE(task->goal(q, tcp));
  q.setObject(1, {0.5 + 0.125 + 1e-9, 0.25, 0.0});
  EXPECT_FALSE(task->goal(q, tcp));
  q.setObject(1, {0.5 + 0.08, 0.25 - 0.08, 1.0});
  EXPECT_TRUE(task->goal(q, tcp));
  q.setObject(0, {0.5, 0.25, 0.0});  // a non-target object in the goal changes nothing
  EXPECT_TRUE(task->goal(q, tcp));
}

TEST(RelocatingTask, HeuristicValueAndMonotonicity) {
  const Scene s = relocScene(0.5, 0.4, 0.1);
  const auto task = makeTask(s);
  State q = stateOf(s);
  q.setObject(1, {0.5, 0.0, 0.0});
  const Pose2 tcp{0.5, -0.1, 0.0};
  EXPECT_NEAR(task->heuristic(q, tcp), 0.1 + 0.4, 1e-12);
  // The target and the tool advancing together towards the goal lower h.
  double last = task->heuristic(q, tcp);
  for (int k = 1; k <= 5; ++k) {
    q.setObject(1, {0.5, 0.05 * k, 0.0});
    const double h = task->heuristic(q, {0.5, 0.05 * k - 0.1, 0.0});
    EXPECT_LT(h, last);
    last = h;
  }
}

TEST(RelocatingTask, AnalyticGradientMatchesFiniteDifferences) {
  const Scene s = relocScene();
  expectGradientsMatch(*makeTask(s), stateOf(s), 20, 3);
}

TEST(RelocatingTask, LeastObjectTravelIsTheTargetsDistanceToTheDisc) {
  const Scene s = relocScene(0.5, 0.4, 0.1);
  const auto task = makeTask(s);
  State q = stateOf(s);
  q.setObject(1, {0.5, 0.0, 0.0});
  EXPECT_NEAR(task->leastObjectTravel(q), 0.3, 1e-12);
  q.setObject(0, {2.0, 2.0, 0.0});  // other objects do not count
  EXPECT_NEAR(task->leastObjectTravel(q), 0.3, 1e-12);
  q.setObject(1, {0.55, 0.4, 0.0});
  EXPECT_EQ(task->leastObjectTravel(q), 0.0);
}

TEST(RelocatingTask, GoalParametersAreValidated) {
  Scene s = relocScene();
  s.task.params.erase("goal_x");
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("task.goal_x"), std::string::npos);
  EXPECT_NE(invalidArgument([] { makeTask(relocScene(1.5, 0.0)); }).find("task.goal_x"), std::string::npos);
  EXPECT_NE(invalidArgument([] { makeTask(relocScene(0.5, -0.6)); }).find("task.goal_y"), std::string::npos);
  EXPECT_NE(invalidArgument([] { makeTask(relocScene(0.5, 0.0, 0.0)); }).find("task.goal_radius"), std::string::npos);
}

// ---- sorting without goal regions ----------------------------------------------------------

TEST(SortingTask, HullsAtExactlyEpsDAreSorted) {
  // Binary fractions: 1/16 m cubes whose facing edges are exactly 1/16 m apart.
  const double e = 0.0625;
  const Scene s =
      sceneOf("sorting", {cube("a", {0.5, 0.25, 0.0}, 0, false, e), cube("b", {0.625, 0.25, 0.0}, 1, false, e)},
              {{"eps_d", e}});
  const auto task = makeTask(s);
  EXPECT_EQ(task->name(), "sorting");
  State q = stateOf(s);
  EXPECT_TRUE(task->goal(q, {}));
  q.setObject(1, {0.625 - 1e-9, 0.25, 0.0});
  EXPECT_FALSE(task->goal(q, {}));
  q.setObject(1, {0.625, 0.25, 0.1});  // turning brings a corner closer
  EXPECT_FALSE(task->goal(q, {}));
}

Scene threeClasses() {
  std::vector<ObjectSpec> o;
  for (int i = 0; i < 9; ++i)
    o.push_back(cube(fmt::format("o{}", i), {0.5 + 0.06 * (i % 3), 0.06 * (i / 3), 0.1 * i}, i % 3));
  return sceneOf("sorting", o);
}

TEST(SortingTask, MixedIsNotSortedSeparatedIs) {
  const Scene s = threeClasses();
  const auto task = makeTask(s);
  State q = stateOf(s);
  EXPECT_FALSE(task->goal(q, {}));
  EXPECT_GT(task->heuristic(q, {}), 0.0);
  // Each class a touching triangle (members within rho of the centroid), triangles 0.3 m apart.
  const double tri[3][2] = {{0.0, 0.0}, {0.055, 0.0}, {0.0275, 0.048}};
  for (int i = 0; i < 9; ++i) q.setObject(i, {0.4 + 0.3 * (i % 3) + tri[i / 3][0], tri[i / 3][1], 0.0});
  EXPECT_TRUE(task->goal(q, {}));
  EXPECT_DOUBLE_EQ(task->heuristic(q, {}), 0.0);
  // Triangles 0.17 m apart: sorted (hull gap 0.065 m), but the conservative heuristic asks for more.
  for (int i = 0; i < 9; ++i) q.setObject(i, {0.4 + 0.17 * (i % 3) + tri[i / 3][0], tri[i / 3][1], 0.0});
  EXPECT_TRUE(task->goal(q, {}));
  EXPECT_GT(task->heuristic(q, {}), 0.0);
  // A row of three is not compact by this measure: its ends lie 0.055 m > rho from the centroid.
  for (int i = 0; i < 9; ++i) q.setObject(i, {0.4 + 0.3 * (i % 3), 0.055 * (i / 3), 0.0});
  EXPECT_TRUE(task->goal(q, {}));
  EXPECT_GT(task->heuristic(q, {}), 0.0);
}

// h = 0 is sufficient for the goal (docs/tasks.md): check on many random states.
TEST(SortingTask, ZeroHeuristicImpliesGoal) {
  const Scene s = threeClasses();
  const auto task = makeTask(s);
  State q = stateOf(s);
  Rng rng(5);
  int zeros = 0;
  for (int t = 0; t < 20000; ++t) {
    // Three clusters at random centres, members scattered around each.
    Point2 centre[3];
    for (auto& c : centre) c = {uniform(rng, 0.0, 1.0), uniform(rng, -0.5, 0.5)};
    for (int i = 0; i < 9; ++i)
      q.setObject(i, {centre[i % 3].x() + uniform(rng, -0.05, 0.05), centre[i % 3].y() + uniform(rng, -0.05, 0.05),
                      uniform(rng, -kPi, kPi)});
    if (task->heuristic(q, {}) > 0) continue;
    ++zeros;
    EXPECT_TRUE(task->goal(q, {}));
  }
  EXPECT_GT(zeros, 100);
}

TEST(SortingTask, HeuristicFallsAsClassesGatherAndPart) {
  const Scene s = threeClasses();
  const auto task = makeTask(s);
  State q = stateOf(s);
  // An outlier of class 0 returns to its class.
  q.setObject(0, {0.9, 0.4, 0.0});
  double last = task->heuristic(q, {});
  for (int k = 1; k <= 8; ++k) {
    q.setObject(0, {0.9 - 0.05 * k, 0.4 - 0.05 * k, 0.0});
    const double h = task->heuristic(q, {});
    EXPECT_LT(h, last) << k;
    last = h;
  }
  // Class 2 moving away from the others.
  q = stateOf(s);
  last = task->heuristic(q, {});
  for (int k = 1; k <= 5; ++k) {
    for (int i = 2; i < 9; i += 3) q.setObject(i, {0.62 + 0.02 * k, 0.06 * (i / 3), 0.0});
    const double h = task->heuristic(q, {});
    EXPECT_LT(h, last) << k;
    last = h;
  }
}

TEST(SortingTask, AnalyticGradientMatchesFiniteDifferences) {
  const Scene s = threeClasses();
  expectGradientsMatch(*makeTask(s), stateOf(s), 30, 4);
  // Unequal classes (sizes 1, 2, 3) and a heavier separation weight.
  Scene u = threeClasses();
  u.objects.resize(6);
  u.objects[3].class_id = 2;
  u.objects[4].class_id = 2;
  u.objects[5].class_id = 1;
  u.task.params = {{"w_separate", 3.0}, {"eps_d", 0.1}};
  expectGradientsMatch(*makeTask(u), stateOf(u), 30, 5);
}

TEST(SortingTask, NeedsTwoClasses) {
  const Scene s = sceneOf("sorting", {cube("a", {0.5, 0, 0}), cube("b", {0.6, 0, 0})});
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("two classes"), std::string::npos);
}

// ---- sorting with goal regions -------------------------------------------------------------

Scene goalsScene() {
  Scene s = sceneOf("sorting-goals",
                    {cube("a", {0.4, 0.0, 0.0}, 0), cube("b", {0.5, 0.0, 0.0}, 1), cube("c", {0.6, 0.0, 0.0}, 0)});
  s.goal_regions = {{0, 0.5, 0.25, 0.125, 0.125}, {1, 0.5, -0.25, 0.125, 0.25}};
  return s;
}

TEST(SortingGoalsTask, GoalIsEveryCentreInItsRectangleEdgesIncluded) {
  const Scene s = goalsScene();
  const auto task = makeTask(s);
  EXPECT_EQ(task->name(), "sorting-goals");
  State q = stateOf(s);
  EXPECT_FALSE(task->goal(q, {}));
  q.setObject(0, {0.5, 0.25, 0.3});
  q.setObject(1, {0.5, -0.25, 0.0});
  q.setObject(2, {0.5 + 0.0625, 0.25 + 0.0625, 0.0});  // exactly on a corner of G_0
  EXPECT_TRUE(task->goal(q, {}));
  q.setObject(1, {0.5 + 0.0625, -0.25 - 0.125, 0.0});  // corner of the 0.125 x 0.25 G_1
  EXPECT_TRUE(task->goal(q, {}));
  q.setObject(2, {0.5 + 0.0625 + 1e-9, 0.25, 0.0});
  EXPECT_FALSE(task->goal(q, {}));
  q.setObject(2, {0.5, 0.25 - 0.0625 - 1e-9, 0.0});
  EXPECT_FALSE(task->goal(q, {}));
  q.setObject(2, {0.5, -0.25, 0.0});  // in the other class's region
  EXPECT_FALSE(task->goal(q, {}));
}

TEST(SortingGoalsTask, HeuristicIsEquationThree) {
  const Scene s = goalsScene();
  const auto task = makeTask(s);
  State q = stateOf(s);
  const double expected = (0.1 * 0.1 + 0.25 * 0.25) + (0.25 * 0.25) + (0.1 * 0.1 + 0.25 * 0.25);
  EXPECT_NEAR(task->heuristic(q, {}), expected, 1e-12);
  double last = task->heuristic(q, {});
  for (int k = 1; k <= 5; ++k) {
    q.setObject(1, {0.5, -0.05 * k, 0.0});
    const double h = task->heuristic(q, {});
    EXPECT_LT(h, last);
    last = h;
  }
  const auto g = task->objectGradients(q, {});
  EXPECT_NEAR(g[0].x(), 2 * (0.4 - 0.5), 1e-12);
  EXPECT_NEAR(g[0].y(), 2 * (0.0 - 0.25), 1e-12);
  EXPECT_EQ(g[0].z(), 0.0);
  expectGradientsMatch(*task, q, 20, 6);
}

TEST(SortingGoalsTask, LeastObjectTravelSumsEachObjectsDistanceToItsRectangle) {
  const Scene s = goalsScene();
  const auto task = makeTask(s);
  State q = stateOf(s);
  // a (0.4, 0) and c (0.6, 0) to G_0's nearest corner region; b (0.5, 0) straight to G_1's edge.
  const double corner = std::hypot(0.1 - 0.0625, 0.25 - 0.0625);
  EXPECT_NEAR(task->leastObjectTravel(q), corner + (0.25 - 0.125) + corner, 1e-12);
  q.setObject(0, {0.5, 0.25, 0.0});
  q.setObject(1, {0.5, -0.25, 0.0});
  q.setObject(2, {0.45, 0.2, 0.0});
  ASSERT_TRUE(task->goal(q, {}));
  EXPECT_EQ(task->leastObjectTravel(q), 0.0);
}

TEST(Task, LeastObjectTravelIsUnknownWhereTheTaskHasNoBound) {
  EXPECT_TRUE(std::isnan(makeTask(graspScene())->leastObjectTravel(stateOf(graspScene()))));
}

TEST(SortingGoalsTask, EveryClassNeedsExactlyOneRegion) {
  Scene s = goalsScene();
  s.goal_regions.pop_back();
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("class 1"), std::string::npos);
  s = goalsScene();
  s.goal_regions.push_back({0, 0.3, 0.3, 0.1, 0.1});
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("more than one"), std::string::npos);
  s = goalsScene();
  s.goal_regions.push_back({7, 0.3, 0.3, 0.1, 0.1});  // a region without objects is harmless
  EXPECT_NO_THROW(makeTask(s));
}

// ---- registry ------------------------------------------------------------------------------

TEST(TaskRegistry, TypesAndDefaults) {
  EXPECT_EQ(taskTypes(), (std::vector<std::string>{"grasping", "relocating", "sorting", "sorting-goals"}));
  const auto g = resolveTaskParams({"grasping", {}});
  EXPECT_EQ(g.at("eps_alpha"), 0.2);
  EXPECT_EQ(g.at("w_d"), 0.7);
  EXPECT_EQ(g.at("w_a"), 0.3);
  EXPECT_EQ(g.at("region_half_depth"), 0.015);
  EXPECT_EQ(g.at("region_half_width"), 0.015);
  EXPECT_EQ(resolveTaskParams({"sorting", {{"eps_d", 0.1}}}).at("eps_d"), 0.1);
  EXPECT_EQ(resolveTaskParams({"sorting", {}}).at("w_compact"), 1.0);
  EXPECT_EQ(resolveTaskParams({"relocating", {{"goal_x", 0.5}, {"goal_y", 0.0}}}).at("goal_radius"), 0.1);
  EXPECT_TRUE(resolveTaskParams({"sorting-goals", {}}).empty());
  for (const std::string& type : taskTypes())
    for (const TaskParamInfo& p : taskParams(type)) {
      EXPECT_FALSE(p.description.empty());
      if (p.required) continue;
      EXPECT_TRUE(p.min_open ? p.default_value > p.min : p.default_value >= p.min) << p.name;
      EXPECT_LE(p.default_value, p.max) << p.name;
    }
}

TEST(TaskRegistry, BadParametersNameTheParameter) {
  const auto err = [](const std::string& type, std::map<std::string, double> params) {
    return invalidArgument([&] { resolveTaskParams({type, std::move(params)}); });
  };
  EXPECT_NE(err("juggling", {}).find("task.type"), std::string::npos);
  EXPECT_NE(err("grasping", {{"eps", 0.1}}).find("task.eps: unknown parameter"), std::string::npos);
  EXPECT_NE(err("grasping", {{"eps_alpha", 0.0}}).find("task.eps_alpha: 0 is out of range (0"), std::string::npos);
  EXPECT_NE(err("grasping", {{"eps_alpha", 1.0}}).find("task.eps_alpha"), std::string::npos);
  EXPECT_NE(err("grasping", {{"eps_alpha", std::numeric_limits<double>::quiet_NaN()}}).find("task.eps_alpha"),
            std::string::npos);
  EXPECT_NE(err("grasping", {{"w_d", -0.1}}).find("task.w_d"), std::string::npos);
  EXPECT_NE(err("grasping", {{"region_half_width", 0.05}}).find("task.region_half_width"), std::string::npos);
  EXPECT_NE(err("sorting", {{"eps_d", std::numeric_limits<double>::infinity()}}).find("task.eps_d"), std::string::npos);
  EXPECT_NE(err("sorting-goals", {{"eps_d", 0.1}}).find("task.eps_d: unknown parameter"), std::string::npos);
  EXPECT_NE(err("relocating", {{"goal_x", 0.5}}).find("task.goal_y: required"), std::string::npos);
  // Boundaries of closed ranges are accepted.
  EXPECT_EQ(err("grasping", {{"eps_alpha", kPi / 4}, {"w_a", 0.0}, {"region_half_width", 0.04}}), "");
  // Both weights zero: a constant heuristic.
  EXPECT_NE(invalidArgument([] {
              makeTask(graspScene({{"w_d", 0.0}, {"w_a", 0.0}}));
            }).find("task.w_d"),
            std::string::npos);
}

TEST(TaskRegistry, SceneProblemsAreReported) {
  Scene s = graspScene();
  s.objects[1].target = false;
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("exactly one object with target = true, it has 0"),
            std::string::npos);
  s.objects[0].target = s.objects[1].target = true;
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("it has 2"), std::string::npos);
  s.task.type = "relocating";
  s.task.params = {{"goal_x", 0.5}, {"goal_y", 0.0}};
  EXPECT_NE(invalidArgument([&] { makeTask(s); }).find("relocating"), std::string::npos);
}

}  // namespace
}  // namespace kdrrf
