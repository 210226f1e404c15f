// An 8-bit image in memory, rows from the top (as PNG files and AprilTag's detector have them;
// OpenGL's readback is bottom-up and is flipped once, in camera_renderer.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace kdrrf {

struct Image {
  int width = 0, height = 0;
  int channels = 3;  // 3: RGB, 1: grey
  std::vector<std::uint8_t> pixels;  // width * height * channels bytes

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(static_cast<size_t>(w) * h * c, 0) {}
  std::uint8_t* row(int y) { return pixels.data() + static_cast<size_t>(y) * width * channels; }
  const std::uint8_t* row(int y) const { return pixels.data() + static_cast<size_t>(y) * width * channels; }
};

// Luma (ITU-R BT.601 weights, integer arithmetic so that it is exact and deterministic).
Image toGrey(const Image& rgb);

}  // namespace kdrrf
