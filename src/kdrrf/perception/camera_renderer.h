// Renders a model's fixed camera offscreen with MuJoCo's mjr_* API into an RGB image: its own
// headless GL context (perception/headless_gl.h), scene and render context, made once and freed
// on destruction. The model must outlive the renderer; the mjData passed in must have current
// kinematics (mj_kinematics) for the model.
#pragma once

#include <memory>

#include <mujoco/mujoco.h>

#include "kdrrf/perception/headless_gl.h"
#include "kdrrf/perception/image.h"

namespace kdrrf {

class CameraRenderer {
 public:
  // `camera`: the id of the model's camera; the image is width x height px (at most the model's
  // offscreen buffer, <visual><global offwidth offheight>). Throws PerceptionError.
  CameraRenderer(const mjModel* model, int camera, int width, int height);
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  Image render(mjData* d);
  const HeadlessGl& gl() const { return gl_; }

 private:
  const mjModel* model_;
  int width_, height_;
  HeadlessGl gl_;
  mjvScene scene_;
  mjvOption option_;
  mjvCamera camera_;
  mjrContext context_;
  std::vector<std::uint8_t> bottom_up_;  // mjr_readPixels' rows, bottom first
};

}  // namespace kdrrf
