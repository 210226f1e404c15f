#include "kdrrf/model/box_contact_guard.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>

#include "kdrrf/model/box_projection.h"

namespace kdrrf {
namespace {

mjfCollision original_box_box = nullptr;
std::atomic<long> dropped{0};
// Rounding room (m): a true contact's depth never exceeds the overlap of the projections.
constexpr double kSlack = 1e-4;

// How far boxes g1 and g2's projections onto n overlap: no pair of their points is deeper than
// this along n, whatever the collider says.
double overlapAlong(const mjModel* m, const mjData* d, int g1, int g2, const mjtNum* n) {
  return boxProjectionOverlap(d->geom_xpos + 3 * g1, d->geom_xmat + 9 * g1, m->geom_size + 3 * g1, d->geom_xpos + 3 * g2,
                              d->geom_xmat + 9 * g2, m->geom_size + 3 * g2, n);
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
