// Watching Window viewer. The page talks Zenoh through the router's REST plugin: one
// server-sent event stream per subscription in booth.json (the tracker's outputs, its status and
// the truth, the previews, the feature images), a GET query for a camera's plugin and a POST
// query carrying wasm bytes to swap it. No build step: this file is served as it is.
'use strict';

const state = {
  booth: null,
  hands: null,
  head: null,
  pose: null,
  status: null,
  truthByFrame: new Map(), // frame -> joints_mm, the last few frames
  cams: new Map(), // id -> camera state
  open: new Set(), // subscriptions whose stream is open
  dirty: true,
};
const TRUTH_FRAMES = 90;

const $ = (sel, root = document) => root.querySelector(sel);

// ---- Zenoh over REST ----------------------------------------------------------------------

function subscribe(key) {
  const es = new EventSource(`${state.booth.rest_url}/${key}`);
  es.addEventListener('PUT', (ev) => {
    let sample;
    try {
      sample = JSON.parse(ev.data);
    } catch {
      return; // not a sample: nothing to show
    }
    onSample(sample.key, sample.value);
  });
  // EventSource reconnects by itself after an error (a router restart, say).
  es.onopen = () => { state.open.add(key); showConnection(); };
  es.onerror = () => { state.open.delete(key); showConnection(); };
}

function showConnection() {
  const n = state.booth.streams.subscribe.length;
  const el = $('#connection');
  el.textContent = `${state.booth.rest_url}: ${state.open.size} of ${n} streams open`;
  el.classList.toggle('error', state.open.size < n);
}

async function query(key, body) {
  const init = body === undefined ? {} : {
    method: 'POST',
    body,
    // text/plain keeps the request "simple" (no CORS preflight); the bytes go through as they are.
    headers: { 'Content-Type': 'text/plain' },
  };
  const response = await fetch(`${state.booth.rest_url}/${key}`, init);
  if (!response.ok) throw new Error(`${response.status} ${await response.text()}`);
  return response.json(); // [{key, value, encoding, timestamp}]
}

function onSample(key, value) {
  const s = state.booth.streams;
  if (key === s.hands) { state.hands = value; showHands(); }
  else if (key === s.head) { state.head = value; showHands(); }
  else if (key === s.pose) { state.pose = value; }
  else if (key === s.status) { state.status = value; showStatus(); }
  else if (key === s.truth) { addTruth(value); }
  else {
    const cam = cameraOf(key);
    if (!cam) return;
    if (key === cam.view.preview) showPreview(cam, value);
    else if (key === cam.view.feature) showFeature(cam, value);
  }
  state.dirty = true;
}

function cameraOf(key) {
  const prefix = `${state.booth.prefix}/cam/`;
  if (!key.startsWith(prefix)) return null;
  return state.cams.get(key.slice(prefix.length).split('/')[0]) || null;
}

function addTruth(t) {
  state.truthByFrame.set(t.frame, t.joints_mm);
  for (const f of state.truthByFrame.keys()) {
    if (f + TRUTH_FRAMES < t.frame || f > t.frame) state.truthByFrame.delete(f);
  }
}

// ---- binary payloads ----------------------------------------------------------------------

function base64Bytes(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

// Postcard: unsigned integers are LEB128 varints, byte strings a varint length then the bytes.
function varint(bytes, at) {
  let value = 0;
  let scale = 1;
  for (;;) {
    if (at.i >= bytes.length) throw new Error('truncated');
    const b = bytes[at.i++];
    value += (b & 0x7f) * scale;
    if (b < 0x80) return value;
    scale *= 128;
    if (scale > 2 ** 63) throw new Error('varint too long');
  }
}

// model/src/wire/feature.rs: version, frame_index, capture_time_us, width, height, bits.
function decodeFeature(bytes) {
  const at = { i: 0 };
  const version = varint(bytes, at);
  if (version !== state.booth.wire_version) throw new Error(`wire version ${version}`);
  const frame = varint(bytes, at);
  varint(bytes, at); // capture time
  const width = varint(bytes, at);
  const height = varint(bytes, at);
  const n = varint(bytes, at);
  if (n !== Math.ceil((width * height) / 8) || at.i + n > bytes.length) throw new Error('bad sizes');
  return { frame, width, height, bits: bytes.subarray(at.i, at.i + n) };
}

// ---- cameras --------------------------------------------------------------------------------

function addCamera(view) {
  const node = $('#camera-template').content.firstElementChild.cloneNode(true);
  node.id = `camera-${view.name}`;
  node.dataset.camera = view.name;
  $('.name', node).textContent = view.name;
  const canvas = $('canvas', node);
  canvas.width = view.width_px;
  canvas.height = view.height_px;
  const feature = document.createElement('canvas');
  feature.width = view.width_px;
  feature.height = view.height_px;
  const select = $('select', node);
  for (const name of state.booth.plugins) select.add(new Option(name, name));
  const cam = {
    view, node, canvas, ctx: canvas.getContext('2d'),
    feature, featureCtx: feature.getContext('2d'), featureImage: null, featureFrame: null,
    preview: null, plugin: null,
  };
  $('form', node).addEventListener('submit', (ev) => {
    ev.preventDefault();
    swapPlugin(cam, select.value);
  });
  $('#cameras').append(node);
  state.cams.set(view.name, cam);
}

function showPreview(cam, b64) {
  const img = new Image();
  img.onload = () => { cam.preview = img; state.dirty = true; };
  img.src = `data:image/png;base64,${b64}`;
}

function showFeature(cam, b64) {
  let f;
  try {
    f = decodeFeature(base64Bytes(b64));
  } catch (e) {
    $('.rate', cam.node).textContent = `bad feature image: ${e.message}`;
    return;
  }
  if (!cam.featureImage || cam.featureImage.width !== f.width || cam.featureImage.height !== f.height) {
    cam.feature.width = f.width;
    cam.feature.height = f.height;
    cam.featureImage = cam.featureCtx.createImageData(f.width, f.height);
  }
  const d = cam.featureImage.data;
  const n = f.width * f.height;
  for (let i = 0; i < n; i++) {
    const on = f.bits[i >> 3] & (0x80 >> (i & 7));
    const o = i * 4;
    d[o] = 56; d[o + 1] = 224; d[o + 2] = 122; d[o + 3] = on ? 210 : 0;
  }
  cam.featureCtx.putImageData(cam.featureImage, 0, 0);
  cam.featureFrame = f.frame;
  cam.node.dataset.featureFrame = String(f.frame);
}

async function refreshPlugin(cam) {
  try {
    const replies = await query(cam.view.plugin);
    const info = replies.length ? replies[0].value : null;
    setPlugin(cam, info && info.ok ? info.name : null);
  } catch {
    setPlugin(cam, null);
  }
}

function setPlugin(cam, name) {
  cam.plugin = name;
  cam.node.dataset.plugin = name || '';
  $('.plugin', cam.node).textContent = name ? `plugin ${name}` : 'no agent answers';
  if (name) $('select', cam.node).value = name;
}

async function swapPlugin(cam, name) {
  const out = $('output', cam.node);
  out.classList.remove('error');
  out.textContent = `sending ${name}`;
  try {
    const wasm = await fetch(`plugins/${name}.wasm`);
    if (!wasm.ok) throw new Error(await wasm.text());
    const replies = await query(cam.view.plugin, await wasm.arrayBuffer());
    if (!replies.length) throw new Error('no agent answered');
    const r = replies[0].value;
    if (!r.ok) throw new Error(r.error || 'refused');
    setPlugin(cam, r.name);
    out.textContent = `now ${r.name} (was ${r.previous})`;
  } catch (e) {
    out.classList.add('error');
    out.textContent = `refused: ${e.message}`;
    out.title = e.message;
  }
}

// ---- drawing --------------------------------------------------------------------------------

function mm(joints, name, scale) {
  const p = joints && joints[name];
  return p ? [p[0] * scale, p[1] * scale, p[2] * scale] : null;
}

function skeleton(joints, scale, project, ctx, color, dashed) {
  if (!joints) return;
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.setLineDash(dashed ? [4, 3] : []);
  ctx.beginPath();
  for (const [a, b] of state.booth.bones) {
    const pa = project(mm(joints, a, scale));
    const pb = project(mm(joints, b, scale));
    if (!pa || !pb) continue;
    ctx.moveTo(pa[0], pa[1]);
    ctx.lineTo(pb[0], pb[1]);
  }
  ctx.stroke();
  ctx.setLineDash([]);
  for (const name of ['head', 'left_palm', 'right_palm']) {
    const p = project(mm(joints, name, scale));
    if (!p) continue;
    ctx.beginPath();
    ctx.arc(p[0], p[1], name === 'head' ? 6 : 4, 0, 2 * Math.PI);
    if (dashed) ctx.stroke(); else ctx.fill();
  }
}

function pixelOf(view) {
  const P = view.pixel_from_world;
  return (p) => {
    if (!p) return null;
    const h = P.map((r) => r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + r[3]);
    return h[2] > 1 ? [h[0] / h[2], h[1] / h[2]] : null;
  };
}

function truthFor(frame) {
  return frame === undefined ? null : state.truthByFrame.get(frame) || null;
}

function drawCamera(cam) {
  const { ctx, canvas } = cam;
  ctx.fillStyle = '#000';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (cam.preview) {
    ctx.globalAlpha = 0.8;
    ctx.drawImage(cam.preview, 0, 0, canvas.width, canvas.height);
    ctx.globalAlpha = 1;
  }
  if (cam.featureImage) ctx.drawImage(cam.feature, 0, 0, canvas.width, canvas.height);
  const project = pixelOf(cam.view);
  ctx.lineWidth = 2;
  skeleton(truthFor(state.pose && state.pose.frame), 1, project, ctx, cssVar('--truth'), true);
  skeleton(state.pose && state.pose.joints_m, 1000, project, ctx, cssVar('--estimate'), false);
}

// An orbit camera around the booth's middle, world y up; drag to turn.
const orbit = { yaw: Math.PI - 0.55, pitch: 0.35, distance_mm: 5600, target_mm: [0, 1200, 800] };

function orbitProject(canvas) {
  const f = canvas.height * 1.25;
  const [cy, sy, cp, sp] = [Math.cos(orbit.yaw), Math.sin(orbit.yaw), Math.cos(orbit.pitch), Math.sin(orbit.pitch)];
  return (p) => {
    if (!p) return null;
    const [x, y, z] = [p[0] - orbit.target_mm[0], p[1] - orbit.target_mm[1], p[2] - orbit.target_mm[2]];
    const x1 = cy * x + sy * z;
    const z1 = -sy * x + cy * z;
    const y2 = cp * y - sp * z1;
    const z2 = sp * y + cp * z1;
    const depth = orbit.distance_mm - z2;
    return depth > 100 ? [canvas.width / 2 + (f * x1) / depth, canvas.height / 2 - (f * y2) / depth] : null;
  };
}

function draw3d() {
  const canvas = $('#view3d');
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#0b0c0f';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  const project = orbitProject(canvas);
  const line = (a, b) => {
    const pa = project(a);
    const pb = project(b);
    if (pa && pb) { ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); }
  };
  // Floor (y = 0) in half-metre squares, and the screen's edge at z = 0.
  ctx.strokeStyle = '#2a2f38';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = -1500; x <= 1500; x += 500) line([x, 0, -500], [x, 0, 2500]);
  for (let z = -500; z <= 2500; z += 500) line([-1500, 0, z], [1500, 0, z]);
  ctx.stroke();
  ctx.strokeStyle = '#4a5260';
  ctx.beginPath();
  line([-1200, 0, 0], [1200, 0, 0]);
  line([-1200, 2200, 0], [1200, 2200, 0]);
  line([-1200, 0, 0], [-1200, 2200, 0]);
  line([1200, 0, 0], [1200, 2200, 0]);
  ctx.stroke();
  ctx.fillStyle = cssVar('--dim');
  ctx.font = '12px system-ui, sans-serif';
  for (const view of state.booth.cameras) {
    const p = project(view.position_mm);
    if (!p) continue;
    ctx.fillRect(p[0] - 4, p[1] - 4, 8, 8);
    ctx.fillText(view.name, p[0] + 7, p[1] + 4);
  }
  ctx.lineWidth = 3;
  skeleton(truthFor(state.pose && state.pose.frame), 1, project, ctx, cssVar('--truth'), true);
  skeleton(state.pose && state.pose.joints_m, 1000, project, ctx, cssVar('--estimate'), false);
}

function setup3d() {
  const canvas = $('#view3d');
  let last = null;
  canvas.addEventListener('pointerdown', (e) => { last = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { last = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!last) return;
    orbit.yaw += (e.clientX - last[0]) * 0.01;
    orbit.pitch = Math.min(1.4, Math.max(-0.2, orbit.pitch + (e.clientY - last[1]) * 0.01));
    last = [e.clientX, e.clientY];
    state.dirty = true;
  });
}

const cssCache = new Map();
function cssVar(name) {
  if (!cssCache.has(name)) cssCache.set(name, getComputedStyle(document.documentElement).getPropertyValue(name).trim());
  return cssCache.get(name);
}

function draw() {
  if (state.dirty) {
    state.dirty = false;
    for (const cam of state.cams.values()) drawCamera(cam);
    draw3d();
  }
  requestAnimationFrame(draw);
}

// ---- text -----------------------------------------------------------------------------------

function fixed(v, digits) {
  return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(digits) : '-';
}

function showRow(id, position_m, truth_mm, tracking) {
  const cells = document.querySelectorAll(`#${id} td`);
  for (let i = 0; i < 3; i++) cells[i].textContent = fixed(position_m[i], 3);
  cells[3].textContent = truth_mm
    ? fixed(100 * Math.hypot(...position_m.map((v, i) => v - truth_mm[i] / 1000)), 1)
    : '-';
  cells[4].textContent = tracking ? 'yes' : 'no';
}

function showHands() {
  const h = state.hands;
  const truth = truthFor(h ? h.frame : state.head && state.head.frame);
  if (h) {
    showRow('hand-left', h.left.position_m, truth && truth.left_palm, h.left.tracking);
    showRow('hand-right', h.right.position_m, truth && truth.right_palm, h.right.tracking);
    $('#hands').dataset.frame = String(h.frame);
    $('#frame').textContent = `frame ${h.frame}`;
  }
  if (state.head) showRow('head', state.head.position_m, truthFor(state.head.frame)?.head, state.head.tracking);
}

function showStatus() {
  const s = state.status;
  $('#status').dataset.state = s.tracking ? 'tracking' : 'lost';
  $('#tracking').textContent = `${s.tracking ? 'tracking' : 'searching'} (${s.scheme}, ${s.losses} losses)`;
  $('#fps').textContent = fixed(s.fps, 1);
  $('#latency').textContent = `p50 ${fixed(s.latency_ms.p50, 0)} ms, p99 ${fixed(s.latency_ms.p99, 0)} ms`;
  const missing = s.cameras_missing.map((m) => `${m.camera} (${m.reason})`);
  $('#cameras-in-use').textContent =
    `${s.cameras_in_use.join(', ') || 'none'}${missing.length ? `; missing ${missing.join(', ')}` : ''}`;
  $('#particles').textContent = Object.entries(s.particles).map(([k, v]) => `${k} ${v}`).join(', ');
}

// ---- start ----------------------------------------------------------------------------------

async function main() {
  try {
    const r = await fetch('booth.json');
    if (!r.ok) throw new Error(`booth.json: ${r.status}`);
    state.booth = await r.json();
  } catch (e) {
    $('#connection').textContent = `cannot load the booth: ${e.message}`;
    $('#connection').classList.add('error');
    return;
  }
  for (const view of state.booth.cameras) addCamera(view);
  for (const key of state.booth.streams.subscribe) subscribe(key);
  showConnection();
  setup3d();
  for (const cam of state.cams.values()) refreshPlugin(cam);
  setInterval(() => state.cams.forEach(refreshPlugin), 5000);
  requestAnimationFrame(draw);
}

main();
