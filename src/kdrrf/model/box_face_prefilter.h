// A separating-axis test in front of MuJoCo 2.2.2's colliders of a box with a sphere, a capsule
// or another box. Before a collider, MuJoCo tests only the two geoms' bounding spheres, and the
// table's sphere holds the whole arm: every step ran the capsule-box collider for each arm link
// against the table (about a tenth of a rollout at N = 9). Where a face of a box separates the
// pair by more than the contact margin, the collider would find no contact, so the prefilter
// returns none without calling it: the contacts, and so every rollout, stay the same.
#pragma once

#include <mujoco/mujoco.h>

namespace kdrrf {

// Puts the prefilter in front of MuJoCo's box-sphere, box-capsule and box-box entries of
// mjCOLLISIONFUNC, once per process (loadModelFromXml calls it, after installBoxContactGuard, so
// that box-box pairs pass the prefilter, then the guard). Idempotent and thread-safe.
void installBoxFacePrefilter();

// Whether a face of box `box` (of either box for two boxes) holds geom `other` (a sphere, capsule
// or box) farther than `margin` away, by more than a rounding guard, at d's kinematics.
bool separatedByBoxFace(const mjModel* m, const mjData* d, int box, int other, mjtNum margin);

namespace detail {
// Switches the prefilter off and on again (process-wide, not thread-safe): for the test that shows
// the contacts are the same either way.
void setBoxFacePrefilter(bool on);
}  // namespace detail

}  // namespace kdrrf
