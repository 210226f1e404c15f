#include "kdrrf/perception/tag_image.h"

#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "kdrrf/perception/apriltag_c.h"

namespace kdrrf {

Image tagImage(int id, int pixels_per_cell) {
  if (id < 0 || id >= kTagFamilyCodes)
    throw std::invalid_argument(fmt::format("tag36h11 has codes 0 to {}, not {}", kTagFamilyCodes - 1, id));
  if (pixels_per_cell < 1) throw std::invalid_argument("tagImage: pixels_per_cell must be at least 1");
  const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family(tag36h11_create(), tag36h11_destroy);
  const std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> code(apriltag_to_image(family.get(), id),
                                                                 apriltag_c::destroyImage);
  if (!code || code->width != kTagTotalCells || code->height != kTagTotalCells)
    throw std::runtime_error("libapriltag: unexpected tag36h11 image");
  const int n = kTagTotalCells * pixels_per_cell;
  Image out(n, n, 3);
  for (int y = 0; y < n; ++y) {
    std::uint8_t* row = out.row(y);
    for (int x = 0; x < n; ++x) {
      const std::uint8_t v = code->buf[(y / pixels_per_cell) * code->stride + x / pixels_per_cell];
      row[3 * x] = row[3 * x + 1] = row[3 * x + 2] = v;
    }
  }
  return out;
}

}  // namespace kdrrf
