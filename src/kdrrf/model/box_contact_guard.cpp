#include "kdrrf/model/box_contact_guard.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

namespace kdrrf {
namespace {

mjfCollision original_box_box = nullptr;
std::atomic<long> dropped{0};
// Rounding room (m): a true contact's depth never exceeds the overlap of the projections.
constexpr double kSlack = 1e-4;

// Half the extent of box geom g along the unit direction n: sum_k h_k |n . axis_k|.
double halfExtentAlong(const mjModel* m, const mjData* d, int g, const mjtNum* n) {
  const mjtNum* r = d->geom_xmat + 9 * g;  // row-major: column k is the box's axis k
  const mjtNum* h = m->geom_size + 3 * g;
  double e = 0;
  for (int k = 0; k < 3; ++k) e += h[k] * std::abs(n[0] * r[k] + n[1] * r[3 + k] + n[2] * r[6 + k]);
  return e;
}

// How far the two boxes' projections onto n overlap: no pair of their points is deeper than this
// along n, whatever the collider says.
double overlapAlong(const mjModel* m, const mjData* d, int g1, int g2, const mjtNum* n) {
  const mjtNum* a = d->geom_xpos + 3 * g1;
  const mjtNum* b = d->geom_xpos + 3 * g2;
  const double centres = std::abs(n[0] * (b[0] - a[0]) + n[1] * (b[1] - a[1]) + n[2] * (b[2] - a[2]));
  return halfExtentAlong(m, d, g1, n) + halfExtentAlong(m, d, g2, n) - centres;
}

int guardedBoxBox(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const int n = original_box_box(m, d, con, g1, g2, margin);
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (-con[i].dist > overlapAlong(m, d, g1, g2, con[i].frame) + kSlack) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (kept != i) con[kept] = con[i];
    ++kept;
  }
  return kept;
}

std::once_flag installed;

}  // namespace

void installBoxContactGuard() {
  std::call_once(installed, [] {
    original_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = guardedBoxBox;
  });
}

long phantomBoxContactsDropped() { return dropped.load(std::memory_order_relaxed); }

namespace detail {
mjfCollision unguardedBoxBox() {
  installBoxContactGuard();
  return original_box_box;
}
}  // namespace detail

}  // namespace kdrrf
