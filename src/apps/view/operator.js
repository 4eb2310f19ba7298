// The operator page: what a headset would show. The robot's eyes (an eye source: here rendered from
// the streamed robot state at the URDF's eye frames, see eye_source.js), the operator panel (command,
// link state) and an emergency stop that the robot's runtime latches like the link's (POST /estop).
//
// Head-motion-to-frame latency: each streamed frame echoes the operator command its cycle used, with
// the operator's send time on the system clock (cmd_sent_s). When an eye frame showing a new command
// is drawn, the page takes the requestAnimationFrame time, maps it to the server's clock with an
// offset estimated from /time (the sample with the shortest round trip, midpoint rule), and records
// drawn - sent. p50 / p99 and the eye view's frame rate are shown and posted to /report (the robot
// run's summary prints them).
import * as THREE from 'three';
import { loadWorld, SAFETY } from '/world.js';
import { RenderedEyeSource } from '/eye_source.js';

const $ = (id) => document.getElementById(id);
const state = { frames: 0, eyeDraws: 0, fps: 0, latency: { n: 0, p50: null, p99: null }, offset_s: null, rtt_ms: null,
                neck: null, safety: -1, estop: null, cmdSeq: 0 };
window.telewalk = state;  // for tests and the console

const renderer = new THREE.WebGLRenderer({ antialias: false });  // cheap: software GL must keep >= 30 frames/s
$('eyes').appendChild(renderer.domElement);
function resize() { renderer.setSize(window.innerWidth, window.innerHeight); }
window.addEventListener('resize', resize);

// Adaptive resolution: a headset's image must keep its frame rate, and software GL on a loaded machine
// cannot at full size (15-20 frames/s at 800x450 beside two CPU hogs). The drawing buffer shrinks by
// 0.75 per step (the page's size on screen stays) while the rate is under 33 frames/s, and grows back
// above 50; one step per 1.5 s, so that the 1 s rate window has seen the new size. Floor: a quarter.
// A size found too slow is not tried again for 10 s (else the size would flip between two steps, one
// too slow and one capped at the display's 60 frames/s).
const kMinFps = 30, kScaleStep = 0.75, kMinScale = 0.25;
let lastAdaptMs = 0, tooSlowScale = Infinity, tooSlowUntilMs = 0;
state.renderScale = 1;
function showResolution() {
  const w = Math.round(window.innerWidth * state.renderScale), h = Math.round(window.innerHeight * state.renderScale);
  state.resolution = `${w}x${h}`;
  $('eyeres').textContent = `${state.resolution} px (scale ${state.renderScale.toFixed(2)}), ${state.fps.toFixed(0)} frames/s`;
}
function setRenderScale(scale) {
  state.renderScale = scale;
  renderer.setPixelRatio(scale);
  resize();
}
function adaptResolution(nowMs) {
  if (nowMs - lastAdaptMs < 1500 || drawTimes.length < 5) return;
  lastAdaptMs = nowMs;
  if (state.fps < kMinFps + 3 && state.renderScale > kMinScale) {
    tooSlowScale = state.renderScale;
    tooSlowUntilMs = nowMs + 10000;
    setRenderScale(Math.max(kMinScale, state.renderScale * kScaleStep));
  } else if (state.fps > 50 && state.renderScale < 1) {
    const larger = Math.min(1, state.renderScale / kScaleStep);
    if (larger < tooSlowScale - 1e-9 || nowMs > tooSlowUntilMs) setRenderScale(larger);
  }
  showResolution();
}
setRenderScale(1);

const nowServer = (perfMs) => (performance.timeOrigin + perfMs) / 1000 + (state.offset_s ?? 0);

async function estimateOffset(samples = 8) {
  let best = null;
  for (let i = 0; i < samples; ++i) {
    const a = performance.now();
    const r = await fetch('/time', { cache: 'no-store' });
    const { t } = await r.json();
    const b = performance.now();
    const rtt = b - a;
    if (!best || rtt < best.rtt) best = { rtt, offset: t - (performance.timeOrigin + (a + b) / 2) / 1000 };
  }
  state.offset_s = best.offset;
  state.rtt_ms = best.rtt;
  $('offset').textContent = `${(best.offset * 1e3).toFixed(2)} ms (round trip ${best.rtt.toFixed(2)} ms)`;
}

// The newest frame (applied at the next animation frame) and the latency samples.
let pending = null;
const latencies = [];
let lastMeasuredSeq = 0;
const drawTimes = [];

function percentile(sorted, p) {
  if (sorted.length === 0) return null;
  const k = Math.min(sorted.length - 1, Math.max(0, Math.ceil(p * sorted.length) - 1));
  return sorted[k];
}

function updatePanel(f) {
  state.safety = f.safety;
  $('safety').textContent = f.safety === undefined || f.safety < 0 ? 'no link' : SAFETY[f.safety] || `${f.safety}`;
  $('safety').style.color = f.safety === 0 ? '#86efac' : '#fca5a5';
  if (f.command && f.command[0] !== null && f.command[0] > 0.05) state.walkingSeen = true;
  state.executed = f.executed ? f.executed.length : 0;
  $('cmd').textContent = !f.command || f.command[0] === null ? 'none'
    : `${f.command[0].toFixed(2)} m/s, heading ${((f.command[1] ?? 0) * 180 / Math.PI).toFixed(0)} deg`;
  if (f.link) $('link').textContent = `received ${f.link[0]}, accepted ${f.link[1]}, dropped ${f.link[2]}`;
}

function report() {
  const l = state.latency;
  showResolution();
  const s = `frames=${state.frames} eye_draws=${state.eyeDraws} fps=${state.fps.toFixed(1)} res=${state.resolution} latency_n=${l.n}` +
            (l.n ? ` p50=${l.p50.toFixed(1)} p99=${l.p99.toFixed(1)}` : '') + ` safety=${state.safety}`;
  $('status').textContent = s;
  document.title = `telewalk operator: ${s}`;
}

async function postReport() {
  const l = state.latency;
  if (!l.n) return;
  const q = `latency_p50_ms=${l.p50.toFixed(3)}&latency_p99_ms=${l.p99.toFixed(3)}&latency_samples=${l.n}&eye_fps=${state.fps.toFixed(2)}`;
  try { await fetch(`/report?${q}`, { method: 'POST' }); } catch (e) { /* the robot run may have ended */ }
}

$('estop').onclick = async () => {
  $('estop').classList.add('sent');
  try {
    const r = await fetch('/estop', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ estop: true }) });
    state.estop = r.ok ? 'accepted' : `refused ${r.status}`;
  } catch (e) {
    state.estop = `failed: ${e}`;
  }
  $('estop_result').textContent = `e-stop ${state.estop}`;
};

async function main() {
  const world = await loadWorld();
  addSurroundings(world.scene);
  const eyes = new RenderedEyeSource(world, renderer, world.info.eye_frames || ['head']);
  $('eyeinfo').textContent = `${eyes.eyes === 2 ? 'stereo' : 'mono'} (${(world.info.eye_frames || []).join(', ')}), rendered`;
  await estimateOffset();
  setInterval(() => { estimateOffset(4).catch(() => {}); }, 5000);
  const es = new EventSource('/events');
  es.onopen = () => { $('conn').textContent = 'connected'; };
  es.onerror = () => { $('conn').textContent = 'reconnecting'; };
  es.onmessage = (ev) => {
    pending = JSON.parse(ev.data);
    state.frames += 1;
  };
  const loop = (now) => {
    let shown = null;
    if (pending) {
      shown = pending;
      pending = null;
      world.apply(shown);
      updatePanel(shown);
      state.neck = shown.neck;
    }
    eyes.draw();
    state.eyeDraws = eyes.draws;
    drawTimes.push(now);
    while (drawTimes.length && now - drawTimes[0] > 1000) drawTimes.shift();
    state.fps = drawTimes.length > 1 ? (drawTimes.length - 1) * 1000 / (now - drawTimes[0]) : 0;
    adaptResolution(now);
    // A frame carrying a command not seen drawn before: the operator's head pose of that command is
    // now on screen (the neck's reference of that cycle).
    if (shown && shown.cmd_seq && shown.cmd_seq !== lastMeasuredSeq && shown.cmd_sent_s > 0 && state.offset_s !== null) {
      lastMeasuredSeq = shown.cmd_seq;
      state.cmdSeq = shown.cmd_seq;
      latencies.push((nowServer(now) - shown.cmd_sent_s) * 1e3);
      if (latencies.length > 20000) latencies.splice(0, latencies.length - 20000);
      if (latencies.length % 10 === 0) {
        const sorted = latencies.slice().sort((a, b) => a - b);
        state.latency = { n: sorted.length, p50: percentile(sorted, 0.5), p99: percentile(sorted, 0.99) };
        $('latency').textContent = `p50 ${state.latency.p50.toFixed(1)} ms, p99 ${state.latency.p99.toFixed(1)} ms (${sorted.length})`;
      }
    }
    if (state.eyeDraws % 15 === 0) report();
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  setInterval(postReport, 1000);
}

// Something for the eyes to see: posts and boxes around the start, so that a head turn moves the image.
function addSurroundings(scene) {
  const colours = [0xef4444, 0x22c55e, 0x3b82f6, 0xeab308, 0xa855f7, 0x14b8a6];
  for (let i = 0; i < 12; ++i) {
    const a = (i / 12) * 2 * Math.PI, r = 2.2 + (i % 3) * 0.6;
    const box = new THREE.Mesh(new THREE.BoxGeometry(0.3, 0.3, 0.4 + 0.3 * (i % 4)),
      new THREE.MeshLambertMaterial({ color: colours[i % colours.length] }));
    box.position.set(r * Math.cos(a), r * Math.sin(a), box.geometry.parameters.depth / 2);
    scene.add(box);
  }
}

main().catch((e) => { $('status').textContent = `error: ${e}`; document.title = `telewalk operator: error ${e}`; });
