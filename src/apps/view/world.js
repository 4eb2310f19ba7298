// The robot's world as both pages draw it: the URDF robot (urdf-loader) posed by one frame of the
// view server (see io/view_server.hpp for the fields), CoM / DCM / ZMP, measured and desired hands,
// planned and executed footsteps, the support polygon. World frame W, z up.
import * as THREE from 'three';
import URDFLoader from 'urdf-loader';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

export const COLORS = { com: 0x3b82f6, dcm: 0xf59e0b, zmp: 0x22c55e, hand: 0xe11d48, left: 0x60a5fa, right: 0xf87171,
                        executed: 0xfacc15 };

export async function loadWorld() {
  const info = await (await fetch('/info.json')).json();
  const text = await (await fetch('/robot.urdf')).text();
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x2a3038);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(2, -3, 5);
  scene.add(sun);
  const grid = new THREE.GridHelper(10, 40, 0x666666, 0x444444);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);
  const robot = new URDFLoader().parse(text);
  robot.traverse((o) => { if (o.isMesh) o.material = new THREE.MeshLambertMaterial({ color: o.material.color || 0x999999 }); });
  // Frames the robot TOML declares as offsets from a link (a sole or eye frame the URDF lacks): attached
  // to their link, and found by name like the URDF's own frames.
  robot.frames = robot.frames || {};
  for (const f of info.added_frames || []) {
    const link = robot.links[f.link];
    if (!link) continue;
    const o = new THREE.Object3D();
    o.name = f.name;
    o.position.set(f.xyz[0], f.xyz[1], f.xyz[2]);
    o.quaternion.set(f.quat_xyzw[0], f.quat_xyzw[1], f.quat_xyzw[2], f.quat_xyzw[3]);
    link.add(o);
    robot.frames[f.name] = o;
  }
  scene.add(robot);
  return new World(info, scene, robot);
}

function marker(scene, color, radius, wire) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12),
    new THREE.MeshBasicMaterial({ color, wireframe: wire, depthTest: false, transparent: true, opacity: wire ? 0.9 : 1 }));
  m.renderOrder = 2;
  m.visible = false;
  scene.add(m);
  return m;
}

function setPos(m, v, z) {
  if (!v || v.length < 2 || v.some((x) => x === null)) { m.visible = false; return; }
  m.position.set(v[0], v[1], z !== undefined ? z : v[2]);
  m.visible = true;
}

function convexHull(points) {
  const p = points.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lower = [], upper = [];
  for (const q of p) { while (lower.length >= 2 && cross(lower[lower.length - 2], lower[lower.length - 1], q) <= 0) lower.pop(); lower.push(q); }
  for (const q of p.reverse()) { while (upper.length >= 2 && cross(upper[upper.length - 2], upper[upper.length - 1], q) <= 0) upper.pop(); upper.push(q); }
  return lower.slice(0, -1).concat(upper.slice(0, -1));
}

// The hull of both soles has at most 8 corners: its buffer is sized once for 8 and each frame draws
// what the hull has (a geometry sized on a single-support first frame would be too small later).
const SUPPORT_MAX = 8;

export class World {
  constructor(info, scene, robot) {
    this.info = info;
    this.scene = scene;
    this.robot = robot;
    this.jointsUpdated = new Set();
    this.supportMax = 0;
    this.links = Object.keys(robot.links).length;
    const s = scene;
    this.markers = {
      com: marker(s, COLORS.com, 0.02, false), com_des: marker(s, COLORS.com, 0.028, true),
      comShadow: marker(s, COLORS.com, 0.01, false),
      dcm: marker(s, COLORS.dcm, 0.015, false), dcm_des: marker(s, COLORS.dcm, 0.022, true),
      zmp: marker(s, COLORS.zmp, 0.015, false), zmp_des: marker(s, COLORS.zmp, 0.022, true),
      lhand: marker(s, COLORS.hand, 0.018, false), rhand: marker(s, COLORS.hand, 0.018, false),
      lhand_target: marker(s, COLORS.hand, 0.028, true), rhand_target: marker(s, COLORS.hand, 0.028, true),
    };
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(SUPPORT_MAX * 3), 3));
    g.setDrawRange(0, 0);
    this.supportGeometry = g;
    const support = new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: 0xffffff }));
    support.frustumCulled = false;  // its bounding sphere is not recomputed per frame
    support.renderOrder = 3;
    s.add(support);
    this.planned = new THREE.Group();
    this.executed = new THREE.Group();
    s.add(this.planned, this.executed);
    this.plannedKey = '';
    this.executedKey = '';
  }

  soleCorners(x, y, yaw, side) {
    // Each foot's rectangle in its own sole frame (the robot description's [contact]).
    const info = this.info;
    const [x0, x1] = side === 0 || !info.right_sole_x ? info.sole_x : info.right_sole_x;
    const [y0, y1] = side === 0 ? info.sole_y : (info.right_sole_y || [-info.sole_y[1], -info.sole_y[0]]);
    const c = Math.cos(yaw), s = Math.sin(yaw);
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]].map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
  }

  // Planned footsteps: filled soles (blue left, red right); executed: yellow outlines where the soles landed.
  setFootsteps(planned, executed) {
    if (planned) {
      const key = JSON.stringify(planned);
      if (key !== this.plannedKey) {
        this.plannedKey = key;
        this.planned.clear();
        for (const [x, y, yaw, side] of planned) {
          const shape = new THREE.Shape(this.soleCorners(0, 0, 0, side).map(([u, v]) => new THREE.Vector2(u, v)));
          const mesh = new THREE.Mesh(new THREE.ShapeGeometry(shape), new THREE.MeshBasicMaterial({
            color: side === 0 ? COLORS.left : COLORS.right, transparent: true, opacity: 0.35, side: THREE.DoubleSide }));
          mesh.position.set(x, y, 0.001);
          mesh.rotation.z = yaw;
          this.planned.add(mesh);
        }
      }
    }
    if (executed) {
      const key = JSON.stringify(executed);
      if (key !== this.executedKey) {
        this.executedKey = key;
        this.executed.clear();
        for (const [x, y, yaw, side] of executed) {
          const pts = this.soleCorners(x, y, yaw, side).map(([u, v]) => new THREE.Vector3(u, v, 0.004));
          const line = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(pts),
            new THREE.LineBasicMaterial({ color: COLORS.executed }));
          line.renderOrder = 3;
          this.executed.add(line);
        }
      }
    }
  }

  apply(f) {
    const robot = this.robot;
    robot.position.set(f.base[0], f.base[1], f.base[2]);
    robot.rotation.set(f.base[3], f.base[4], f.base[5], 'ZYX');
    f.q.forEach((v, i) => {
      const name = this.info.joint_names[i];
      if (name && robot.joints[name] && v !== null) { robot.setJointValue(name, v); this.jointsUpdated.add(name); }
    });
    const m = this.markers;
    setPos(m.com, f.com); setPos(m.com_des, f.com_des);
    setPos(m.comShadow, f.com, 0.002);
    setPos(m.dcm, f.dcm, 0.004); setPos(m.dcm_des, f.dcm_des, 0.004);
    setPos(m.zmp, f.zmp, 0.006); setPos(m.zmp_des, f.zmp_des, 0.006);
    setPos(m.lhand, f.lhand); setPos(m.rhand, f.rhand);
    setPos(m.lhand_target, f.lhand_target); setPos(m.rhand_target, f.rhand_target);
    if (f.footsteps || f.executed) this.setFootsteps(f.footsteps, f.executed);
    const pts = [];
    if (f.contact[0]) pts.push(...this.soleCorners(f.lfoot[0], f.lfoot[1], f.feet_yaw[0], 0));
    if (f.contact[1]) pts.push(...this.soleCorners(f.rfoot[0], f.rfoot[1], f.feet_yaw[1], 1));
    const corners = convexHull(pts).slice(0, SUPPORT_MAX);
    const position = this.supportGeometry.attributes.position;
    corners.forEach(([x, y], i) => position.setXYZ(i, x, y, 0.003));
    position.needsUpdate = true;
    this.supportGeometry.setDrawRange(0, corners.length);
    this.supportMax = Math.max(this.supportMax, corners.length);
  }
}

export const SAFETY = ['ok', 'link timeout: stopped', 'EMERGENCY STOP', 'fallen'];
