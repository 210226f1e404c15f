#include "kdrrf/model/box_face_prefilter.h"

#include <cmath>
#include <mutex>

#include "kdrrf/model/box_projection.h"

namespace kdrrf {
namespace {

// m: how much farther than the margin a face must hold the other geom, so that the collider's
// rounding (it measures the same distance another way) cannot make a contact the test missed.
constexpr double kRoundingGuard = 1e-6;

// Half the extent of geom g along the unit direction n (a sphere, a capsule or a box).
double halfExtentAlong(const mjModel* m, const mjData* d, int g, const mjtNum* n) {
  const mjtNum* size = m->geom_size + 3 * g;
  const mjtNum* mat = d->geom_xmat + 9 * g;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: return size[0];
    case mjGEOM_CAPSULE: return size[0] + size[1] * std::abs(n[0] * mat[2] + n[1] * mat[5] + n[2] * mat[8]);
    case mjGEOM_BOX: return boxHalfExtentAlong(mat, size, n);
    default: return m->geom_rbound[g];
  }
}

// Whether one of box b's face normals separates it from geom g by more than margin.
bool faceOfBoxSeparates(const mjModel* m, const mjData* d, int b, int g, mjtNum margin) {
  const mjtNum* mat = d->geom_xmat + 9 * b;
  const mjtNum* half = m->geom_size + 3 * b;
  const mjtNum* pb = d->geom_xpos + 3 * b;
  const mjtNum* pg = d->geom_xpos + 3 * g;
  for (int k = 0; k < 3; ++k) {
    const mjtNum n[3] = {mat[k], mat[3 + k], mat[6 + k]};
    const double centres = std::abs(n[0] * (pg[0] - pb[0]) + n[1] * (pg[1] - pb[1]) + n[2] * (pg[2] - pb[2]));
    if (centres - half[k] - halfExtentAlong(m, d, g, n) > margin + kRoundingGuard) return true;
  }
  return false;
}

mjfCollision original_sphere_box = nullptr, original_capsule_box = nullptr, original_box_box = nullptr;

// MuJoCo orders a pair by geom type, so the box is the second geom of the sphere and capsule
// entries.
int prefilteredSphereBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  return faceOfBoxSeparates(m, d, g2, g1, margin) ? 0 : original_sphere_box(m, d, con, g1, g2, margin);
}
int prefilteredCapsuleBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  return faceOfBoxSeparates(m, d, g2, g1, margin) ? 0 : original_capsule_box(m, d, con, g1, g2, margin);
}
int prefilteredBoxBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  return separatedByBoxFace(m, d, g1, g2, margin) ? 0 : original_box_box(m, d, con, g1, g2, margin);
}

void apply(bool on) {
  mjCOLLISIONFUNC[mjGEOM_SPHERE][mjGEOM_BOX] = on ? prefilteredSphereBox : original_sphere_box;
  mjCOLLISIONFUNC[mjGEOM_CAPSULE][mjGEOM_BOX] = on ? prefilteredCapsuleBox : original_capsule_box;
  mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = on ? prefilteredBoxBox : original_box_box;
}

std::once_flag installed;

}  // namespace

bool separatedByBoxFace(const mjModel* m, const mjData* d, int box, int other, mjtNum margin) {
  return faceOfBoxSeparates(m, d, box, other, margin) ||
         (m->geom_type[other] == mjGEOM_BOX && faceOfBoxSeparates(m, d, other, box, margin));
}

void installBoxFacePrefilter() {
  std::call_once(installed, [] {
    original_sphere_box = mjCOLLISIONFUNC[mjGEOM_SPHERE][mjGEOM_BOX];
    original_capsule_box = mjCOLLISIONFUNC[mjGEOM_CAPSULE][mjGEOM_BOX];
    original_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    apply(true);
  });
}

namespace detail {
void setBoxFacePrefilter(bool on) {
  installBoxFacePrefilter();
  apply(on);
}
}  // namespace detail

}  // namespace kdrrf
