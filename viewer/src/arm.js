// The arm: the kinematic tree of the compiled MuJoCo model (bodies under "robot_base" with their
// fixed offsets, hinge joints and geoms) as a three.js scene graph. Each body is a group placed at
// its pos/quat in its parent's joint frame; under it, a joint group turns by the joint angle about
// the joint's axis through its anchor. Three's matrix updates then compose exactly the transforms
// mj_kinematics does, so forward kinematics is the scene graph.
import {
  BoxGeometry,
  CapsuleGeometry,
  CylinderGeometry,
  Group,
  Mesh,
  MeshStandardMaterial,
  Quaternion,
  SphereGeometry,
  Vector3,
} from 'three';

// MuJoCo stores quaternions as (w, x, y, z); three as (x, y, z, w).
export function mjQuat([w, x, y, z]) {
  return new Quaternion(x, y, z, w);
}

// A mesh for one MuJoCo geom (size as MuJoCo gives it: radii and half lengths). Capsules and
// cylinders lie along the geom's z axis in MuJoCo, along y in three.
function geomMesh(geom, material) {
  const [a, b, c] = geom.size;
  let geometry;
  switch (geom.type) {
    case 'capsule':
      geometry = new CapsuleGeometry(a, 2 * b, 8, 24).rotateX(Math.PI / 2);
      break;
    case 'cylinder':
      geometry = new CylinderGeometry(a, a, 2 * b, 24).rotateX(Math.PI / 2);
      break;
    case 'box':
      geometry = new BoxGeometry(2 * a, 2 * b, 2 * c);
      break;
    case 'sphere':
      geometry = new SphereGeometry(a, 24, 16);
      break;
    case 'ellipsoid':
      geometry = new SphereGeometry(1, 24, 16).scale(a, b, c);
      break;
    default:
      return null;  // planes, meshes, height fields: not used by the arm
  }
  const mesh = new Mesh(geometry, material);
  mesh.position.fromArray(geom.pos);
  mesh.quaternion.copy(mjQuat(geom.quat));
  mesh.castShadow = true;
  mesh.receiveShadow = true;
  return mesh;
}

export class Arm {
  constructor(robot) {
    this.root = new Group();
    this.root.name = 'arm';
    this.bodies = [];  // per body: { outer, joint, jointIndex, axis, anchor, ref }
    const materials = new Map();
    const material = (rgba) => {
      const key = rgba.join(',');
      if (!materials.has(key)) {
        materials.set(
          key,
          new MeshStandardMaterial({
            color: (Math.round(rgba[0] * 255) << 16) | (Math.round(rgba[1] * 255) << 8) | Math.round(rgba[2] * 255),
            roughness: 0.55,
            metalness: 0.05,
            transparent: rgba[3] < 1,
            opacity: rgba[3],
          }),
        );
      }
      return materials.get(key);
    };

    // Bodies come parents first (MuJoCo's order), so a parent's joint group always exists.
    for (const body of robot.bodies) {
      const outer = new Group();
      outer.name = body.name;
      outer.position.fromArray(body.pos);
      outer.quaternion.copy(mjQuat(body.quat));
      const joint = new Group();
      outer.add(joint);
      const parent = body.parent < 0 ? this.root : this.bodies[body.parent].joint;
      parent.add(outer);
      this.bodies.push({
        outer,
        joint,
        jointIndex: body.joint,
        axis: new Vector3().fromArray(body.axis ?? [0, 0, 1]).normalize(),
        anchor: new Vector3().fromArray(body.anchor ?? [0, 0, 0]),
        ref: body.ref ?? 0,
      });
    }
    for (const geom of robot.geoms) {
      const mesh = geomMesh(geom, material(geom.rgba));
      if (mesh) this.bodies[geom.body].joint.add(mesh);
    }
    this.tcpBody = robot.tcp ? robot.tcp.body : -1;
    this.tcpLocal = robot.tcp ? new Vector3().fromArray(robot.tcp.pos) : new Vector3();
  }

  // Sets every hinge to its angle: a rotation by q - ref about the joint axis through the anchor;
  // position = anchor - R anchor keeps the anchor in place.
  setJoints(q) {
    const turned = new Vector3();
    for (const b of this.bodies) {
      if (b.jointIndex < 0) continue;
      b.joint.quaternion.setFromAxisAngle(b.axis, q[b.jointIndex] - b.ref);
      turned.copy(b.anchor).applyQuaternion(b.joint.quaternion);
      b.joint.position.copy(b.anchor).sub(turned);
    }
  }

  // The tool centre point in world coordinates, by forward kinematics of the current joints.
  tcpWorld() {
    if (this.tcpBody < 0) return null;
    this.root.updateMatrixWorld(true);
    return this.tcpLocal.clone().applyMatrix4(this.bodies[this.tcpBody].joint.matrixWorld);
  }
}
