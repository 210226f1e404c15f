// The executor's world as the camera sees it: a separate MuJoCo model of the executor's scene
// (mjcf_builder with MjcfOptions::tags and ::camera) whose objects carry their AprilTag (id =
// object index) on the top face, plus the perception camera. It is a visual copy: the executor's
// physics model stays as it was, and this one only mirrors its state (same qpos layout) for
// rendering and ray casts. Tag sizes come from the planner's (nominal) scene, as a printed tag's
// size is known exactly even where an object's size is not.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "kdrrf/model/mujoco_support.h"
#include "kdrrf/model/scene.h"
#include "kdrrf/world/state.h"

namespace kdrrf {

class TaggedWorld {
 public:
  // `executor_scene`: what the executor simulates (perturbed sizes); `nominal`: the planner's
  // scene, with the camera (nominal.camera, else defaultCamera(nominal.table)). Same objects.
  TaggedWorld(const Scene& executor_scene, const Scene& nominal);

  const mjModel* model() const { return model_.get(); }
  mjData* data() const { return data_.get(); }
  const CameraSpec& camera() const { return camera_; }
  int cameraId() const { return camera_id_; }
  int numObjects() const { return static_cast<int>(tag_edge_.size()); }

  // Puts the arm and objects where q has them and updates the kinematics and the camera frame.
  void load(const State& q) const;

  // Object i's tag: its black square's edge (m) and the height of its face above the table (m),
  // both as the planner's scene gives them.
  double tagEdge(int i) const { return tag_edge_[i]; }
  double tagHeight(int i) const { return tag_height_[i]; }
  // The camera: its centre in the world and the rotation from its optical frame (x right, y down,
  // z forward) to the world.
  const Eigen::Vector3d& cameraPosition() const { return camera_position_; }
  const Eigen::Matrix3d& opticalToWorld() const { return optical_to_world_; }

  // Whether the straight line from the camera to `target` passes through an arm geom first.
  bool armBlocks(const Eigen::Vector3d& target) const;

 private:
  CameraSpec camera_;
  MjModelPtr model_;
  MjDataPtr data_;
  int camera_id_ = -1;
  std::vector<int> robot_qpos_, object_qpos_;
  std::vector<bool> robot_geom_;
  std::vector<double> tag_edge_, tag_height_;
  Eigen::Vector3d camera_position_;
  Eigen::Matrix3d optical_to_world_;
};

}  // namespace kdrrf
