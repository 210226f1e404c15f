// kdrrf demo: the main job on the embedded default scene.
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/cli/commands.h"
#include "kdrrf/world/kinematics.h"
#include "kdrrf/world/transition.h"

namespace kdrrf::cli {
namespace {



// One object in front of the arm, pushed by a scripted twist: shows Gamma end to end.
void runDemo() {
  Scene scene;
  scene.name = "demo";
  ObjectSpec box;
  box.id = "box";
  box.pose = {0.55, 0.0, 0.0};
  scene.objects.push_back(box);
  World world(scene);
  MjDataPtr d = world.makeData();
  Rng rng(1);
  const auto start = solvePlanarIk(world, d.get(), {0.42, 0.0, kPi / 2}, scene.robot.push_height,
                                   {0, 0, 0, -2.2, 0, 2.2, 0.8}, rng);
  if (!start) throw std::runtime_error("demo: no IK solution for the start pose");
  State q(1);
  q.setRobot(*start);
  q.setObject(0, box.pose);
  TransitionFunction gamma(world);
  fmt::print("kdrrf demo: push one box with the twist (0.1, 0, 0) for 2 s (10 controls of 0.2 s)\n");
  for (int k = 0; k <= 10; ++k) {
    setArm(world, d.get(), q.robot());
    const TcpPose tcp = tcpPose(world, d.get());
    const Pose2 b = q.object(0);
    fmt::print("t={:4.2f} s  tcp=({:.3f}, {:.3f}, {:.3f}) yaw={:+.3f}  box=({:.3f}, {:.3f}, {:+.3f})\n", 0.2 * k,
               tcp.position.x(), tcp.position.y(), tcp.position.z(), tcp.yaw(), b.x, b.y, b.yaw);
    if (k == 10) break;
    const TransitionResult r = gamma(d.get(), q, {0.1, 0.0, 0.0}, 0.2);
    if (!r.ok()) throw std::runtime_error(std::string("demo: push failed: ") + r.reason);
    q = r.state;
  }
}

}  // namespace


void registerDemoCommand(CLI::App& app) {
  CLI::App* demo = app.add_subcommand("demo", "Push one object with a scripted twist and print the state");
  demo->callback([] { runDemo(); });
}

}  // namespace kdrrf::cli
