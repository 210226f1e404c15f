// The forest of a planning cycle, drawn flat just above the table: every edge parent -> child in
// its tree's colour, nodes as dots, roots as rings, and the chosen branch as a thick dark line
// ending in a dot. Built the first time its cycle is shown.
import {
  BufferGeometry,
  Color,
  CurvePath,
  Float32BufferAttribute,
  Group,
  LineBasicMaterial,
  LineCurve3,
  LineSegments,
  Mesh,
  MeshBasicMaterial,
  Points,
  PointsMaterial,
  RingGeometry,
  SphereGeometry,
  TubeGeometry,
  Vector3,
} from 'three';

import { palette, treeColor } from './palette.js';

const kZ = 0.003;  // above the table top, its grid and the goal markers (m)

function buildForest(forest) {
  const group = new Group();
  const n = forest.parent.length;
  const xy = forest.xy;
  const edgePositions = [];
  const edgeColors = [];
  const nodePositions = [];
  const nodeColors = [];
  const color = new Color();
  for (let i = 0; i < n; ++i) {
    color.setHex(treeColor(forest.tree[i]));
    const p = forest.parent[i];
    if (p >= 0) {
      edgePositions.push(xy[2 * p], xy[2 * p + 1], kZ, xy[2 * i], xy[2 * i + 1], kZ);
      edgeColors.push(color.r, color.g, color.b, color.r, color.g, color.b);
      nodePositions.push(xy[2 * i], xy[2 * i + 1], kZ);
      nodeColors.push(color.r, color.g, color.b);
    } else {
      const ring = new Mesh(
        new RingGeometry(0.006, 0.0095, 24),
        new MeshBasicMaterial({ color: treeColor(forest.tree[i]) }),
      );
      ring.position.set(xy[2 * i], xy[2 * i + 1], kZ + 0.0005);
      group.add(ring);
    }
  }
  if (edgePositions.length > 0) {
    const edges = new BufferGeometry();
    edges.setAttribute('position', new Float32BufferAttribute(edgePositions, 3));
    edges.setAttribute('color', new Float32BufferAttribute(edgeColors, 3));
    group.add(new LineSegments(edges, new LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.85 })));
    const nodes = new BufferGeometry();
    nodes.setAttribute('position', new Float32BufferAttribute(nodePositions, 3));
    nodes.setAttribute('color', new Float32BufferAttribute(nodeColors, 3));
    group.add(new Points(nodes, new PointsMaterial({ vertexColors: true, size: 3, sizeAttenuation: false })));
  }

  // The chosen branch: a tube through its nodes, from the root on.
  const chosen = forest.chosen;
  if (chosen.length >= 2) {
    const path = new CurvePath();
    for (let k = 1; k < chosen.length; ++k) {
      const a = chosen[k - 1];
      const b = chosen[k];
      path.add(new LineCurve3(new Vector3(xy[2 * a], xy[2 * a + 1], kZ + 0.001), new Vector3(xy[2 * b], xy[2 * b + 1], kZ + 0.001)));
    }
    const tube = new TubeGeometry(path, Math.max(8, 4 * chosen.length), 0.0022, 8, false);
    group.add(new Mesh(tube, new MeshBasicMaterial({ color: palette.chosenBranch })));
  }
  if (chosen.length >= 1) {
    const end = chosen[chosen.length - 1];
    const dot = new Mesh(new SphereGeometry(0.006, 16, 12), new MeshBasicMaterial({ color: palette.chosenBranch }));
    dot.position.set(xy[2 * end], xy[2 * end + 1], kZ + 0.001);
    group.add(dot);
  }
  return group;
}

export class ForestOverlay {
  constructor(run) {
    this.run = run;
    this.group = new Group();
    this.group.name = 'forest';
    this.built = new Map();  // cycle number -> group
    this.enabled = false;
    this.cycle = null;
  }

  // Whether any cycle of the run recorded its forest.
  available() {
    return this.run.cycles.some((c) => c.forest);
  }

  setEnabled(on) {
    this.enabled = on;
    this.update(this.cycle);
  }

  // What the overlay draws now, counted from its scene objects: edges (parent -> child segments),
  // node points, root rings and the chosen branch's tube (for tests).
  drawn() {
    const counts = { edges: 0, nodes: 0, roots: 0, branch: 0 };
    const g = this.cycle === null ? undefined : this.built.get(this.cycle);
    if (!this.enabled || !g || !g.visible) return counts;
    g.traverse((o) => {
      if (o.isLineSegments) counts.edges += o.geometry.getAttribute('position').count / 2;
      else if (o.isPoints) counts.nodes += o.geometry.getAttribute('position').count;
      else if (o.isMesh && o.geometry.type === 'RingGeometry') counts.roots += 1;
      else if (o.isMesh && o.geometry.type === 'TubeGeometry') counts.branch += 1;
    });
    return counts;
  }

  // Shows the forest of `cycle` (a cycle number) when the overlay is on and that cycle has one;
  // returns the number of nodes shown.
  update(cycle) {
    this.cycle = cycle;
    let shown = 0;
    for (const group of this.built.values()) group.visible = false;
    const record = cycle === null ? null : this.run.cycle(cycle);
    if (this.enabled && record && record.forest) {
      if (!this.built.has(cycle)) {
        const g = buildForest(record.forest);
        this.built.set(cycle, g);
        this.group.add(g);
      }
      this.built.get(cycle).visible = true;
      shown = record.forest.parent.length;
    }
    return shown;
  }
}
