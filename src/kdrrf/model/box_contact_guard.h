// A guard around MuJoCo 2.2.2's box-box collider, which sometimes returns phantom contacts for two
// boxes that touch at almost no penetration: points far deeper than the boxes overlap (measured in
// the sim suite: 54 mm between two 5 cm boxes resting face to face 0.01 mm deep, and 16 mm between
// two at 12 degrees; the solver then kicks them apart at 0.15-0.35 m/s in one 8 ms step, so that a
// transit which touched nothing "moved" them 2-3 mm). MuJoCo still had the face-to-face case in 3.11
// (its issue 3476). The guard drops every box-box contact deeper than the overlap of the two
// boxes' projections onto the contact's normal (plus 0.1 mm): no two points of the boxes are
// deeper than that along the normal, so no true contact is lost.
#pragma once

#include <mujoco/mujoco.h>

namespace kdrrf {

// Replaces MuJoCo's box-box entry of mjCOLLISIONFUNC with the guarded one, once per process (every
// model loaded by loadModelFromXml calls it). Idempotent and thread-safe; the table is MuJoCo's,
// so another model in the same process is guarded too.
void installBoxContactGuard();

// Phantom contacts dropped since the process started, over every thread (for tests and diagnosis).
long phantomBoxContactsDropped();

namespace detail {
// The unguarded collider, for the test that shows the phantom exists.
mjfCollision unguardedBoxBox();
}  // namespace detail

}  // namespace kdrrf
