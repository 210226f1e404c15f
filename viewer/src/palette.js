// The colours of the replay page: the same as the 2-D pictures (src/kdrrf/viz/palette.h), so that a
// run looks alike in both. Classes use the Okabe-Ito hues without their green (obstacles) and
// yellow (the target); trees use Paul Tol's "bright" scheme.

export const palette = {
  background: 0xf4f2ee,
  floor: 0xdcd8d0,
  table: 0xefebe4,
  tableEdge: 0x9c9284,
  tableGrid: 0xd6cfc3,
  pedestal: 0x6b6b6b,
  obstacle: 0x5e9c5a,
  target: 0xffd21f,
  chosenBranch: 0x111111,
  tcp: 0xff4d1a,
  classes: [0x0072b2, 0xd55e00, 0xcc79a7, 0x56b4e9, 0x7b3f9e, 0x8c5a3c, 0xe69f00, 0x7f7f7f],
  trees: [0xee6677, 0x4477aa, 0x228833, 0xaa3377, 0x66ccee, 0xccbb44],
};

// The colour of sorting class k and of tree k, cycling past the palette's end.
export function classColor(k) {
  const n = palette.classes.length;
  return palette.classes[((k % n) + n) % n];
}

export function treeColor(k) {
  const n = palette.trees.length;
  return palette.trees[((k % n) + n) % n];
}

export function cssColor(hex) {
  return `#${hex.toString(16).padStart(6, '0')}`;
}
