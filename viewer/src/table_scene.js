// The static world and the objects: floor, table (top face z = 0) with a 10 cm grid, the arm's
// pedestal, obstacles, goal regions, the relocating goal circle, and one box per object.
import {
  AmbientLight,
  BoxGeometry,
  BufferGeometry,
  CircleGeometry,
  CylinderGeometry,
  DirectionalLight,
  DoubleSide,
  EdgesGeometry,
  Float32BufferAttribute,
  Group,
  HemisphereLight,
  LineBasicMaterial,
  LineSegments,
  Mesh,
  MeshStandardMaterial,
  PlaneGeometry,
  RingGeometry,
  SphereGeometry,
} from 'three';

import { classColor, palette } from './palette.js';

const kFloorZ = -0.75;  // the table stands on a floor this far below its top (m)
const kTableThickness = 0.05;

function box(sx, sy, sz, color, options = {}) {
  const mesh = new Mesh(new BoxGeometry(sx, sy, sz), new MeshStandardMaterial({ color, roughness: 0.8, ...options }));
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  return mesh;
}

// Dark outlines along a box's edges, so that boxes of one colour stay apart.
function outlined(mesh, color, opacity = 0.6) {
  const edges = new LineSegments(
    new EdgesGeometry(mesh.geometry),
    new LineBasicMaterial({ color, transparent: opacity < 1, opacity }),
  );
  mesh.add(edges);
  return mesh;
}

function darker(hex, f) {
  const r = ((hex >> 16) & 255) * (1 - f);
  const g = ((hex >> 8) & 255) * (1 - f);
  const b = (hex & 255) * (1 - f);
  return (Math.round(r) << 16) | (Math.round(g) << 8) | Math.round(b);
}

function tableGrid(table) {
  const [cx, cy] = table.center;
  const [sx, sy] = table.size;
  const x0 = cx - sx / 2;
  const x1 = cx + sx / 2;
  const y0 = cy - sy / 2;
  const y1 = cy + sy / 2;
  const v = [];
  const z = 0.0004;
  for (let x = Math.ceil(x0 / 0.1 + 1e-6) * 0.1; x < x1 - 1e-6; x += 0.1) v.push(x, y0, z, x, y1, z);
  for (let y = Math.ceil(y0 / 0.1 + 1e-6) * 0.1; y < y1 - 1e-6; y += 0.1) v.push(x0, y, z, x1, y, z);
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new Float32BufferAttribute(v, 3));
  return new LineSegments(geometry, new LineBasicMaterial({ color: palette.tableGrid }));
}

export function buildLights(scene, data) {
  scene.add(new HemisphereLight(0xffffff, 0xb9b1a4, 1.6));
  scene.add(new AmbientLight(0xffffff, 0.25));
  const sun = new DirectionalLight(0xffffff, 2.0);
  const [cx, cy] = data.table.center;
  sun.position.set(cx - 0.6, cy - 0.9, 2.2);
  sun.target.position.set(cx, cy, 0);
  sun.castShadow = true;
  sun.shadow.mapSize.set(2048, 2048);
  const s = Math.max(...data.table.size) * 0.9 + 0.3;
  Object.assign(sun.shadow.camera, { left: -s, right: s, top: s, bottom: -s, near: 0.5, far: 5 });
  sun.shadow.bias = -0.0005;
  scene.add(sun, sun.target);
}

// Everything that does not move.
export function buildStatic(data) {
  const group = new Group();
  group.name = 'static';
  const [cx, cy] = data.table.center;
  const [sx, sy] = data.table.size;

  const floor = new Mesh(new PlaneGeometry(20, 20), new MeshStandardMaterial({ color: palette.floor, roughness: 1 }));
  floor.position.set(cx, cy, kFloorZ);
  floor.receiveShadow = true;
  group.add(floor);

  const top = outlined(box(sx, sy, kTableThickness, palette.table), palette.tableEdge, 1);
  top.position.set(cx, cy, -kTableThickness / 2);
  group.add(top);
  const legHeight = -kFloorZ - kTableThickness;
  for (const [dx, dy] of [[-1, -1], [-1, 1], [1, -1], [1, 1]]) {
    const leg = box(0.04, 0.04, legHeight, palette.tableEdge);
    leg.position.set(cx + dx * (sx / 2 - 0.04), cy + dy * (sy / 2 - 0.04), kFloorZ + legHeight / 2);
    group.add(leg);
  }
  group.add(tableGrid(data.table));

  // The arm's pedestal: its base plate is at z = 0, like the table top.
  const [bx, by] = data.robot_base;
  const pedestal = new Mesh(
    new CylinderGeometry(0.1, 0.12, -kFloorZ, 32).rotateX(Math.PI / 2),
    new MeshStandardMaterial({ color: palette.pedestal, roughness: 0.7 }),
  );
  pedestal.position.set(bx, by, kFloorZ / 2);
  pedestal.castShadow = true;
  pedestal.receiveShadow = true;
  group.add(pedestal);

  for (const o of data.obstacles) {
    const [ox, oy, oz] = o.size;
    const mesh = outlined(box(ox, oy, oz, palette.obstacle), darker(palette.obstacle, 0.5));
    mesh.position.set(o.pose[0], o.pose[1], oz / 2);
    mesh.rotation.z = o.pose[2];
    mesh.name = `obstacle:${o.id}`;
    group.add(mesh);
  }

  // Goals lie flat on the table, translucent, drawn after the table so they never flicker.
  for (const g of data.goal_regions) {
    const color = classColor(g.class);
    const mesh = new Mesh(
      new PlaneGeometry(g.size[0], g.size[1]),
      new MeshStandardMaterial({ color, transparent: true, opacity: 0.35, depthWrite: false }),
    );
    mesh.position.set(g.center[0], g.center[1], 0.001);
    mesh.add(
      new LineSegments(new EdgesGeometry(mesh.geometry), new LineBasicMaterial({ color: darker(color, 0.2) })),
    );
    mesh.renderOrder = 1;
    group.add(mesh);
  }
  if (data.goal_circle) {
    const { center, radius } = data.goal_circle;
    const disc = new Mesh(
      new CircleGeometry(radius, 64),
      new MeshStandardMaterial({ color: palette.target, transparent: true, opacity: 0.3, depthWrite: false }),
    );
    disc.position.set(center[0], center[1], 0.001);
    disc.renderOrder = 1;
    const ring = new Mesh(
      new RingGeometry(radius - 0.003, radius, 64),
      new MeshStandardMaterial({ color: darker(palette.target, 0.45), side: DoubleSide }),
    );
    ring.position.set(center[0], center[1], 0.0012);
    const cross = new BufferGeometry();
    const a = 0.015;
    cross.setAttribute('position', new Float32BufferAttribute([-a, 0, 0, a, 0, 0, 0, -a, 0, 0, a, 0], 3));
    const mark = new LineSegments(cross, new LineBasicMaterial({ color: darker(palette.target, 0.45) }));
    mark.position.set(center[0], center[1], 0.0014);
    group.add(disc, ring, mark);
  }
  return group;
}

// One box per object (the target yellow, others in their class colour), moved by setPoses.
export class Objects {
  constructor(data) {
    this.group = new Group();
    this.group.name = 'objects';
    this.meshes = data.objects.map((o) => {
      const color = o.target ? palette.target : classColor(o.class);
      const mesh = outlined(box(o.size[0], o.size[1], o.size[2], color, { roughness: 0.6 }), darker(color, 0.5), 0.8);
      mesh.position.z = o.size[2] / 2;
      mesh.name = `object:${o.id}`;
      this.group.add(mesh);
      return mesh;
    });
  }

  // poses: x, y, yaw per object, one after the other.
  setPoses(poses) {
    this.meshes.forEach((mesh, i) => {
      mesh.position.x = poses[i * 3];
      mesh.position.y = poses[i * 3 + 1];
      mesh.rotation.z = poses[i * 3 + 2];
    });
  }
}

// A small sphere at the tool centre point as MuJoCo recorded it.
export function tcpMarker() {
  const mesh = new Mesh(new SphereGeometry(0.006, 16, 12), new MeshStandardMaterial({ color: palette.tcp }));
  mesh.name = 'tcp';
  return mesh;
}
