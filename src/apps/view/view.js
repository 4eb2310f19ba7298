// telewalk view: the robot from its URDF (urdf-loader), animated by the server-sent events of
// /events (one JSON frame per message), with footsteps, CoM / DCM / ZMP, hand targets and the
// support polygon. ?frames=N closes the stream after N frames (tests). The stream reconnects.
import * as THREE from 'three';
import URDFLoader from 'urdf-loader';

const params = new URLSearchParams(location.search);
const frameLimit = parseInt(params.get('frames') || '0', 10);
const $ = (id) => document.getElementById(id);
const state = { links: 0, joints: 0, frames: 0, supportMax: 0, jointsUpdated: new Set(), done: false };

function report() {
  const s = `links=${state.links} joints=${state.jointsUpdated.size} frames=${state.frames} support=${state.supportMax}` +
            (state.done ? ' done' : '');
  $('status').textContent = s;
  document.title = `telewalk view: ${s}`;
}

// Scene, z up.
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x2a3038);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 100);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, -3, 5);
scene.add(sun);
const grid = new THREE.GridHelper(10, 40, 0x666666, 0x444444);
grid.rotation.x = Math.PI / 2;
scene.add(grid);
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});

function marker(color, radius, wire) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 12),
    new THREE.MeshBasicMaterial({ color, wireframe: wire, depthTest: false, transparent: true, opacity: wire ? 0.9 : 1 }));
  m.renderOrder = 2;
  m.visible = false;
  scene.add(m);
  return m;
}
const markers = {
  com: marker(0x3b82f6, 0.02, false), com_des: marker(0x3b82f6, 0.028, true),
  dcm: marker(0xf59e0b, 0.015, false), dcm_des: marker(0xf59e0b, 0.022, true),
  zmp: marker(0x22c55e, 0.015, false), zmp_des: marker(0x22c55e, 0.022, true),
  lhand_target: marker(0xe11d48, 0.025, true), rhand_target: marker(0xe11d48, 0.025, true),
};
const comShadow = marker(0x3b82f6, 0.01, false);

// The support polygon: the hull of both soles has at most 8 corners, so its buffer is sized once for 8
// and each frame draws what the hull has (a geometry sized on the first frame, a single-support one,
// is too small for double support).
const SUPPORT_MAX = 8;
const supportGeometry = new THREE.BufferGeometry();
supportGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(SUPPORT_MAX * 3), 3));
supportGeometry.setDrawRange(0, 0);
const support = new THREE.LineLoop(supportGeometry, new THREE.LineBasicMaterial({ color: 0xffffff }));
support.frustumCulled = false;  // its bounding sphere is not recomputed per frame
support.renderOrder = 3;
scene.add(support);
const footsteps = new THREE.Group();
scene.add(footsteps);
let footstepKey = '';

let info = { joint_names: [], sole_x: [-0.068, 0.131], sole_y: [-0.045, 0.053], mode: '-', solver: '-' };
let robot = null;

function soleCorners(x, y, yaw, side) {
  // Each foot's rectangle in its own sole frame (the robot description's [contact]).
  const [x0, x1] = side === 0 || !info.right_sole_x ? info.sole_x : info.right_sole_x;
  const [y0, y1] = side === 0 ? info.sole_y : (info.right_sole_y || [-info.sole_y[1], -info.sole_y[0]]);
  const c = Math.cos(yaw), s = Math.sin(yaw);
  return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]].map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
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

function setPos(m, v, z) {
  if (!v || v.some((x) => x === null)) { m.visible = false; return; }
  m.position.set(v[0], v[1], z !== undefined ? z : v[2]);
  m.visible = true;
}

function updateFootsteps(list) {
  const key = JSON.stringify(list);
  if (key === footstepKey) return;
  footstepKey = key;
  footsteps.clear();
  for (const [x, y, yaw, side] of list) {
    const shape = new THREE.Shape(soleCorners(0, 0, 0, side).map(([u, v]) => new THREE.Vector2(u, v)));
    const mesh = new THREE.Mesh(new THREE.ShapeGeometry(shape), new THREE.MeshBasicMaterial({
      color: side === 0 ? 0x60a5fa : 0xf87171, transparent: true, opacity: 0.35, side: THREE.DoubleSide }));
    mesh.position.set(x, y, 0.001);
    mesh.rotation.z = yaw;
    footsteps.add(mesh);
  }
}

function applyFrame(f) {
  if (robot) {
    robot.position.set(f.base[0], f.base[1], f.base[2]);
    robot.rotation.set(f.base[3], f.base[4], f.base[5], 'ZYX');
    f.q.forEach((v, i) => {
      const name = info.joint_names[i];
      if (name && robot.joints[name] && v !== null) { robot.setJointValue(name, v); state.jointsUpdated.add(name); }
    });
  }
  setPos(markers.com, f.com); setPos(markers.com_des, f.com_des);
  setPos(comShadow, f.com, 0.002);
  setPos(markers.dcm, f.dcm, 0.004); setPos(markers.dcm_des, f.dcm_des, 0.004);
  setPos(markers.zmp, f.zmp, 0.006); setPos(markers.zmp_des, f.zmp_des, 0.006);
  setPos(markers.lhand_target, f.lhand_target); setPos(markers.rhand_target, f.rhand_target);
  updateFootsteps(f.footsteps || []);
  const pts = [];
  if (f.contact[0]) pts.push(...soleCorners(f.lfoot[0], f.lfoot[1], f.feet_yaw[0], 0));
  if (f.contact[1]) pts.push(...soleCorners(f.rfoot[0], f.rfoot[1], f.feet_yaw[1], 1));
  const hull = convexHull(pts);
  const corners = hull.slice(0, SUPPORT_MAX);
  const position = supportGeometry.attributes.position;
  corners.forEach(([x, y], i) => position.setXYZ(i, x, y, 0.003));
  position.needsUpdate = true;
  supportGeometry.setDrawRange(0, corners.length);
  state.supportMax = Math.max(state.supportMax, corners.length);
  // Camera: behind and to the left of the robot, looking at the CoM.
  const c = f.com && f.com[0] !== null ? f.com : f.base;
  camera.position.set(c[0] - 1.2, c[1] - 1.4, 1.1);
  camera.lookAt(c[0], c[1], 0.4);
  $('time').textContent = `${f.t.toFixed(2)} s`;
  $('qp').textContent = `${(f.qp_solve_time_s * 1e6).toFixed(1)} us` + (f.qp_status !== 0 ? ` (status ${f.qp_status})` : '');
  // The operator's treadmill command: speed [m/s] and heading [rad] (null: no fresh command).
  $('cmd').textContent = f.command[0] === null ? 'none'
                                               : `${f.command[0].toFixed(2)} m/s, heading ${((f.command[1] ?? 0) * 180 / Math.PI).toFixed(0)} deg`;
  $('contact').textContent = `${f.contact[0] ? 'L' : '-'} ${f.contact[1] ? 'R' : '-'}`;
  state.frames += 1;
}

function connect() {
  const es = new EventSource(frameLimit > 0 ? `/events?frames=${frameLimit}` : '/events');
  let received = 0;
  es.onopen = () => { $('conn').textContent = 'connected'; };
  es.onmessage = (ev) => {
    applyFrame(JSON.parse(ev.data));
    renderer.render(scene, camera);
    received += 1;
    if (frameLimit > 0 && received >= frameLimit) {
      es.close();
      state.done = true;
      $('conn').textContent = `closed after ${received} frames`;
    }
    report();
  };
  es.onerror = () => {
    if (state.done) return;
    $('conn').textContent = 'reconnecting';
    if (es.readyState === EventSource.CLOSED) setTimeout(connect, 1000);
  };
}

async function main() {
  info = await (await fetch('/info.json')).json();
  $('mode').textContent = info.mode;
  $('solver').textContent = info.solver;
  const text = await (await fetch('/robot.urdf')).text();
  const loader = new URDFLoader();
  robot = loader.parse(text);
  robot.traverse((o) => { if (o.isMesh) { o.material = new THREE.MeshStandardMaterial({ color: o.material.color || 0x999999, roughness: 0.7 }); } });
  scene.add(robot);
  state.links = Object.keys(robot.links).length;
  camera.position.set(-1.2, -1.4, 1.1);
  camera.lookAt(0, 0, 0.4);
  report();
  connect();
  const loop = () => { renderer.render(scene, camera); requestAnimationFrame(loop); };
  loop();
}

main().catch((e) => { $('status').textContent = `error: ${e}`; document.title = `telewalk view: error ${e}`; });
