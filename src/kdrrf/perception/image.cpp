#include "kdrrf/perception/image.h"

namespace kdrrf {

Image toGrey(const Image& rgb) {
  if (rgb.channels == 1) return rgb;
  Image grey(rgb.width, rgb.height, 1);
  const size_t n = static_cast<size_t>(rgb.width) * rgb.height;
  for (size_t k = 0; k < n; ++k) {
    const std::uint8_t* p = &rgb.pixels[k * rgb.channels];
    grey.pixels[k] = static_cast<std::uint8_t>((299 * p[0] + 587 * p[1] + 114 * p[2] + 500) / 1000);
  }
  return grey;
}

}  // namespace kdrrf
