#include "kdrrf/perception/camera_renderer.h"

#include <cstring>

#include <fmt/format.h>

#include "kdrrf/model/mujoco_support.h"

namespace kdrrf {

CameraRenderer::CameraRenderer(const mjModel* model, int camera, int width, int height)
    : model_(model), width_(width), height_(height) {
  if (camera < 0 || camera >= model->ncam) throw PerceptionError(fmt::format("the model has no camera {}", camera));
  if (width > model->vis.global.offwidth || height > model->vis.global.offheight)
    throw PerceptionError(fmt::format("a {} x {} image does not fit the model's {} x {} offscreen buffer", width,
                                      height, model->vis.global.offwidth, model->vis.global.offheight));
  mjv_defaultScene(&scene_);
  mjv_defaultOption(&option_);
  mjv_defaultCamera(&camera_);
  mjr_defaultContext(&context_);
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = camera;
  const HeadlessGl::Current current(gl_);
  // mjr_makeContext reports a GL it cannot use through mju_error: a MujocoError here, not an abort.
  mujocoCall(nullptr, "mjr_makeContext", [&] {
    mjv_makeScene(model_, &scene_, 2000);
    mjr_makeContext(model_, &context_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  });
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    throw PerceptionError("MuJoCo could not make its offscreen framebuffer");
  }
  bottom_up_.resize(static_cast<size_t>(width_) * height_ * 3);
}

CameraRenderer::~CameraRenderer() {
  const HeadlessGl::Current current(gl_);
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

Image CameraRenderer::render(mjData* d) {
  const HeadlessGl::Current current(gl_);
  // The current buffer is per context; set it again in case another renderer's calls changed GL state.
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  const mjrRect viewport{0, 0, width_, height_};
  mjv_updateScene(model_, d, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  mjr_render(viewport, &scene_, &context_);
  mjr_readPixels(bottom_up_.data(), nullptr, viewport, &context_);
  Image image(width_, height_, 3);
  const size_t row = static_cast<size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) std::memcpy(image.row(y), bottom_up_.data() + (height_ - 1 - y) * row, row);
  return image;
}

}  // namespace kdrrf
