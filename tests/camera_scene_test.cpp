// The scene file's `camera:` block (docs/scene-format.md): read and written back (its errors are in
// scene_io_test.cpp, SceneIoErrors.CameraBlock); and the tagged MJCF the camera looks at.
#include <gtest/gtest.h>

#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene_io.h"
#include "kdrrf/perception/png_codec.h"

namespace kdrrf {
namespace {

// Lines 11 to 16 are the camera's fields.
const std::string kScene = R"(name: t
table: {center: [0.55, 0.0], size: [0.8, 1.0]}
robot:
  base: [0, 0, 0]
objects:
  - {id: a, pose: [0.4, 0.0, 0.0], target: true}
task:
  type: relocating
  goal_x: 0.8
camera:
  position: [1.3, 0.0, 1.0]
  look_at: [0.55, 0.0, 0.0]
  fovy: 43.1
  width: 640
  height: 480
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = kScene;
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(CameraScene, ReadsAndWritesTheBlock) {
  const Scene s = parseScene(kScene, "t.yaml");
  ASSERT_TRUE(s.camera);
  EXPECT_EQ(s.camera->position, (std::array<double, 3>{1.3, 0.0, 1.0}));
  EXPECT_EQ(s.camera->width, 640);
  EXPECT_EQ(parseScene(sceneToYaml(s), "again.yaml"), s);
  // fy (px) is the other way to give the focal length.
  const Scene f = parseScene(replaced("fovy: 43.1", "fy: 600"), "t.yaml");
  EXPECT_NEAR(f.camera->focalPx(), 600, 1e-9);
}

TEST(CameraScene, NoBlockKeepsTheSceneTextAndUsesTheDefault) {
  const std::string text = kScene.substr(0, kScene.find("camera:"));
  const Scene s = parseScene(text, "t.yaml");
  EXPECT_FALSE(s.camera);
  EXPECT_EQ(sceneToYaml(s).find("camera"), std::string::npos);
  const CameraSpec c = defaultCamera(s.table);
  EXPECT_EQ(c.position[2], 1.0);
  EXPECT_GT(c.position[0], s.table.center_x + s.table.size_x / 2);
}

// The tagged model compiles with its PNG textures from memory, tags massless and without contacts.
TEST(CameraScene, TaggedMjcfKeepsThePhysics) {
  const Scene s = parseScene(kScene, "t.yaml");
  MjcfOptions options;
  options.camera = s.camera;
  options.tags = {"tag.png"};
  options.tag_squares = {0.05};
  const MjModelPtr tagged =
      loadModelFromXml(buildSceneMjcf(s, options), "tagged", {{"tag.png", encodePng(Image(8, 8, 3))}});
  const MjModelPtr plain = loadModelFromXml(buildSceneMjcf(s), "plain");
  EXPECT_EQ(tagged->nq, plain->nq);
  EXPECT_EQ(tagged->ncam, 1);
  EXPECT_EQ(tagged->ntex, plain->ntex + 1);
  for (int b = 0; b < plain->nbody; ++b) EXPECT_EQ(tagged->body_mass[b], plain->body_mass[b]);
  const int tag = mj_name2id(tagged.get(), mjOBJ_GEOM, "obj0_tag");
  ASSERT_GE(tag, 0);
  EXPECT_EQ(tagged->geom_contype[tag], 0);
  EXPECT_EQ(tagged->geom_conaffinity[tag], 0);
}

}  // namespace
}  // namespace kdrrf
