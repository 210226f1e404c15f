// PNG files of images, with libpng: tag textures for MuJoCo (kept in memory) and camera pictures.
#pragma once

#include <string>

#include "kdrrf/perception/image.h"

namespace kdrrf {

// The PNG file's bytes. Throws std::runtime_error if libpng fails.
std::string encodePng(const Image& image);

}  // namespace kdrrf
