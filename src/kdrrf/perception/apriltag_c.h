// libapriltag's C headers, included once with C linkage (they declare none themselves), and the
// two deallocations Debian's build of it does not export. Debian 12's libapriltag 3.3 exports only
// the detector API (apriltag_*, estimate_tag_pose, the family constructors): image_u8_destroy
// and matd_destroy are not in its symbol table. Both free what a single calloc made (apriltag
// 3.3's image_u8_create_stride allocates the struct and its buffer, matd_create one block with
// the data as a flexible array member), so free() is what they do.
#pragma once

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
}

#include <cstdlib>

namespace kdrrf::apriltag_c {

inline void destroyImage(image_u8_t* im) {
  if (!im) return;
  std::free(im->buf);
  std::free(im);
}

inline void destroyMatrix(matd_t* m) { std::free(m); }

}  // namespace kdrrf::apriltag_c
