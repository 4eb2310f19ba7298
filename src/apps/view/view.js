// telewalk view: the robot from its URDF, with footsteps (planned: filled, executed: yellow outlines),
// CoM / DCM / ZMP, measured and desired hands and the support polygon (world.js); an orbit camera
// that can follow the robot; strip charts of CoM / DCM / ZMP x, y and the QP solve time beside it.
// Live: frames from the server-sent events of /events. Replay: the page fetches the whole log from
// /replay and plays it on its own timeline (play, pause, scrub), so that every browser starts at the
// beginning whenever it joins. ?frames=N stops after N frames (tests).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { loadWorld, SAFETY } from '/world.js';
import { StripCharts, sampleOf, centroidalPanels } from '/plots.js';

const params = new URLSearchParams(location.search);
const frameLimit = parseInt(params.get('frames') || '0', 10);
const $ = (id) => document.getElementById(id);
const state = { frames: 0, done: false, replay: null };
window.telewalk = state;  // for tests and the console
let world = null;

function report() {
  const w = world;
  const s = `links=${w ? w.links : 0} joints=${w ? w.jointsUpdated.size : 0} frames=${state.frames} support=${w ? w.supportMax : 0}` +
            (state.replay ? ` loops=${state.replay.loops}` : '') + (state.done ? ' done' : '');
  $('status').textContent = s;
  document.title = `telewalk view: ${s}`;
}

const PLOT_W = 380;
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
$('scene').appendChild(renderer.domElement);
const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
camera.up.set(0, 0, 1);
camera.position.set(-1.2, -1.4, 1.1);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0, 0.4);
controls.update();
const plotCanvas = $('plots');
const charts = new StripCharts(plotCanvas, centroidalPanels(), 10);

function resize() {
  const w = Math.max(200, window.innerWidth - PLOT_W), h = window.innerHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  plotCanvas.width = PLOT_W;
  plotCanvas.height = h;
  charts.draw();
}
window.addEventListener('resize', resize);
resize();

// Follow: the orbit target moves with the robot's CoM and the camera keeps its offset to it, so the
// user's orbit and zoom survive while the robot walks away.
function follow(f) {
  if (!$('follow').checked) return;
  const c = f.com && f.com[0] !== null ? f.com : f.base;
  const target = new THREE.Vector3(c[0], c[1], 0.4);
  const delta = target.clone().sub(controls.target);
  controls.target.copy(target);
  camera.position.add(delta);
}

function applyFrame(f) {
  world.apply(f);
  follow(f);
  charts.push(sampleOf(f));
  $('time').textContent = `${f.t.toFixed(2)} s`;
  $('qp').textContent = `${(f.qp_solve_time_s * 1e6).toFixed(1)} us` + (f.qp_status !== 0 ? ` (status ${f.qp_status})` : '');
  // The operator's treadmill command: speed [m/s] and heading [rad] (null: no fresh command).
  $('cmd').textContent = !f.command || f.command[0] === null ? 'none'
    : `${f.command[0].toFixed(2)} m/s, heading ${((f.command[1] ?? 0) * 180 / Math.PI).toFixed(0)} deg`;
  $('contact').textContent = `${f.contact[0] ? 'L' : '-'} ${f.contact[1] ? 'R' : '-'}`;
  $('safety').textContent = f.safety === undefined || f.safety < 0 ? '-' : SAFETY[f.safety] || `${f.safety}`;
  state.frames += 1;
  state.t = f.t;
  if (frameLimit > 0 && state.frames >= frameLimit) state.done = true;
}

function connect() {
  const es = new EventSource(frameLimit > 0 ? `/events?frames=${frameLimit}` : '/events');
  let received = 0;
  es.onopen = () => { $('conn').textContent = 'connected'; };
  es.onmessage = (ev) => {
    applyFrame(JSON.parse(ev.data));
    received += 1;
    if (frameLimit > 0 && received >= frameLimit) {
      es.close();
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

// Replay: all frames first (bounded pages of /replay), then a local clock.
async function loadReplay() {
  const frames = [];
  let total = 1, first = null;
  while (frames.length < total) {
    const r = await fetch(`/replay?from=${frames.length}&count=500`);
    if (!r.ok) throw new Error(`/replay: ${r.status} ${await r.text()}`);
    const page = await r.json();
    total = page.total;
    if (!first) first = page;
    frames.push(...page.frames);
    $('conn').textContent = `loading ${frames.length} / ${total} frames`;
  }
  world.setFootsteps(first.footsteps, first.executed);
  return frames;
}

function startReplay(frames) {
  const rp = { frames, k: 0, playing: true, speed: 1, t: 0, t0: frames[0].t, span: frames[frames.length - 1].t - frames[0].t, last: null };
  rp.loop = !new URLSearchParams(window.location.search).has('once');
  rp.loops = 0;
  state.replay = rp;
  $('timeline').style.display = 'flex';
  const slider = $('scrub');
  slider.max = String(frames.length - 1);
  $('conn').textContent = `replay: ${frames.length} frames loaded`;
  const play = $('play');
  const setPlaying = (p) => { rp.playing = p; play.textContent = p ? 'pause' : 'play'; rp.last = null; };
  play.onclick = () => {
    if (!rp.playing && rp.k >= frames.length - 1) { rp.k = 0; rp.t = 0; charts.clear(); }
    setPlaying(!rp.playing);
  };
  $('speed').onchange = (e) => { rp.speed = parseFloat(e.target.value) || 1; };
  slider.oninput = () => {
    rp.k = parseInt(slider.value, 10);
    rp.t = frames[rp.k].t - rp.t0;
    // The charts show the 10 s before the scrubbed instant.
    charts.clear();
    for (let j = 0; j <= rp.k; ++j) if (frames[rp.k].t - frames[j].t <= 10) charts.push(sampleOf(frames[j]));
    applyFrame(frames[rp.k]);
    report();
  };
  rp.step = (now) => {
    if (!rp.playing || state.done) return;
    if (rp.last !== null) rp.t += (now - rp.last) / 1000 * rp.speed;
    rp.last = now;
    // At the end the replay loops (as `view --help` says), unless the page was opened with ?once.
    if (rp.t > rp.span) {
      if (rp.loop) { rp.t = 0; rp.k = 0; rp.loops += 1; charts.clear(); } else { rp.t = rp.span; setPlaying(false); }
    }
    // Every frame up to the clock goes to the charts; the robot shows the newest.
    let moved = false;
    while (rp.k + 1 < frames.length && frames[rp.k + 1].t - rp.t0 <= rp.t) {
      rp.k += 1;
      if (rp.k % 2 === 0) charts.push(sampleOf(frames[rp.k]));
      moved = true;
    }
    if (moved || state.frames === 0) {
      applyFrame(frames[rp.k]);
      slider.value = String(rp.k);
      $('replay_time').textContent = `${rp.t.toFixed(2)} / ${rp.span.toFixed(2)} s`;
      if (state.done) $('conn').textContent = `stopped after ${state.frames} frames`;
      report();
    }
  };
}

async function main() {
  world = await loadWorld();
  $('mode').textContent = world.info.mode;
  $('solver').textContent = world.info.solver;
  report();
  const loop = () => {
    controls.update();
    renderer.render(world.scene, camera);
    charts.draw();
    state.chartsDrawn = charts.drawn;
    state.executed = world.executed.children.length;
    state.planned = world.planned.children.length;
    requestAnimationFrame(loop);
  };
  if ((world.info.mode || '').startsWith('replay')) {
    startReplay(await loadReplay());
    // The replay clock runs on a 50 Hz timer, not on animation frames: it keeps going where frames are
    // throttled (a hidden tab, a headless dump under virtual time) and the drawing follows on rAF.
    setInterval(() => state.replay.step(performance.now()), 20);
  } else {
    connect();
  }
  requestAnimationFrame(loop);
}

main().catch((e) => { $('status').textContent = `error: ${e}`; document.title = `telewalk view: error ${e}`; });
