#include "kdrrf/perception/tagged_world.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/model/mjcf_builder.h"
#include "kdrrf/perception/headless_gl.h"
#include "kdrrf/perception/png_codec.h"
#include "kdrrf/perception/tag_image.h"

namespace kdrrf {
namespace {

// 8 px per cell: an 80 px texture, finer than the camera ever sees a 4 cm tag.
constexpr int kTexturePixelsPerCell = 8;

int require(int id, const std::string& what) {
  if (id < 0) throw PerceptionError("the tagged model has no " + what);
  return id;
}

}  // namespace

TaggedWorld::TaggedWorld(const Scene& executor_scene, const Scene& nominal)
    : camera_(nominal.camera ? *nominal.camera : defaultCamera(nominal.table)) {
  const int n = static_cast<int>(nominal.objects.size());
  if (static_cast<int>(executor_scene.objects.size()) != n)
    throw std::invalid_argument("TaggedWorld: the executor's and the planner's scenes have different objects");
  if (n > kTagFamilyCodes) throw std::invalid_argument("TaggedWorld: more objects than tag36h11 codes");
  MjcfOptions options;
  options.camera = camera_;
  std::vector<std::pair<std::string, std::string>> textures;
  for (int i = 0; i < n; ++i) {
    const ObjectSpec& o = nominal.objects[i];
    // The tag with its white quiet zone fills the top face's largest centred square.
    const double square = std::min(o.size_x, o.size_y);
    const std::string file = fmt::format("tag36h11_{}.png", i);
    textures.emplace_back(file, encodePng(tagImage(i, kTexturePixelsPerCell)));
    options.tags.push_back(file);
    options.tag_squares.push_back(square);
    tag_edge_.push_back(tagCodeEdge(square));
    tag_height_.push_back(tagFaceHeight(o.size_z));
  }
  model_ = loadModelFromXml(buildSceneMjcf(executor_scene, options), "tagged scene '" + executor_scene.name + "'",
                            textures);
  data_ = MjDataPtr(mj_makeData(model_.get()));
  if (!data_) throw PerceptionError("mj_makeData failed for the tagged model");
  const mjModel* m = model_.get();
  camera_id_ = require(mj_name2id(m, mjOBJ_CAMERA, kPerceptionCamera), "perception camera");
  for (int j = 0; j < panda::kDof; ++j) {
    const std::string joint = fmt::format("joint{}", j + 1);
    robot_qpos_.push_back(m->jnt_qposadr[require(mj_name2id(m, mjOBJ_JOINT, joint.c_str()), joint)]);
  }
  for (int i = 0; i < n; ++i) {
    const std::string joint = fmt::format("obj{}_x", i);
    object_qpos_.push_back(m->jnt_qposadr[require(mj_name2id(m, mjOBJ_JOINT, joint.c_str()), joint)]);
  }
  // The arm: every geom under the robot's base body.
  const int base = require(mj_name2id(m, mjOBJ_BODY, "robot_base"), "robot_base body");
  for (int g = 0; g < m->ngeom; ++g) robot_geom_.push_back(m->body_rootid[m->geom_bodyid[g]] == base);

  // The camera is fixed in the world: its pose once, from MuJoCo's own kinematics.
  // Camera frames come from mj_camlight, after mj_kinematics.
  mujocoCall(data_.get(), "mj_kinematics", [&] {
    mj_kinematics(m, data_.get());
    mj_camlight(m, data_.get());
  });
  const mjtNum* p = data_->cam_xpos + 3 * camera_id_;
  const mjtNum* r = data_->cam_xmat + 9 * camera_id_;  // row-major; columns: camera x, y (up), z (back)
  camera_position_ = {p[0], p[1], p[2]};
  Eigen::Matrix3d camera_to_world;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) camera_to_world(a, b) = r[3 * a + b];
  // MuJoCo's camera looks along -z with y up; the optical frame looks along +z with y down.
  optical_to_world_ = camera_to_world * Eigen::Vector3d(1, -1, -1).asDiagonal();
}

void TaggedWorld::load(const State& q) const {
  const panda::Joints arm = q.robot();
  for (int j = 0; j < panda::kDof; ++j) data_->qpos[robot_qpos_[j]] = arm[j];
  for (int i = 0; i < numObjects(); ++i) {
    const Pose2 o = q.object(i);
    data_->qpos[object_qpos_[i]] = o.x, data_->qpos[object_qpos_[i] + 1] = o.y, data_->qpos[object_qpos_[i] + 2] = o.yaw;
  }
  mujocoCall(data_.get(), "mj_kinematics", [&] {
    mj_kinematics(model_.get(), data_.get());
    mj_camlight(model_.get(), data_.get());
  });
}

bool TaggedWorld::armBlocks(const Eigen::Vector3d& target) const {
  const Eigen::Vector3d ray = target - camera_position_;
  const mjtNum from[3] = {camera_position_.x(), camera_position_.y(), camera_position_.z()};
  const mjtNum direction[3] = {ray.x(), ray.y(), ray.z()};
  int geom = -1;
  const mjtNum distance = mj_ray(model_.get(), data_.get(), from, direction, nullptr, 1, -1, &geom);
  // distance is in units of the ray's length: < 1 is in front of the target.
  return geom >= 0 && distance >= 0 && distance < 1 - 1e-6 && robot_geom_[geom];
}

}  // namespace kdrrf
