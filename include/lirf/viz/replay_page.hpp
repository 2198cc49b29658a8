#pragma once
// The replay page's own style, markup and script (lirf/viz/replay_html.hpp puts the episode's
// data and, if present, three.js between them). The script reads the data element, builds the
// scene once (three.js if the page has it and WebGL works, else its own canvas renderer: flat-
// shaded polygons in depth order), and redraws on every change of the frame or the view. Poses
// between two recorded frames are interpolated, so that playing is smooth at any control rate.
namespace lirf::viz {

inline constexpr const char* replay_page_head = R"lirf(<style>
body { font: 14px/1.4 system-ui, sans-serif; margin: 12px; color: #222; background: #fff; }
h1 { font-size: 18px; margin: 0 0 2px; }
#description { color: #555; margin: 0 0 8px; }
#main { display: flex; gap: 16px; align-items: flex-start; }
#view { width: 720px; height: 440px; border: 1px solid #ccc; cursor: grab; touch-action: none; display: block; }
#plot { width: 720px; height: 180px; border: 1px solid #ccc; display: block; margin-top: 6px; }
#controls { display: flex; gap: 6px; align-items: center; margin-top: 6px; width: 722px; }
#controls input[type=range] { flex: 1; }
#phase { font-weight: 600; min-width: 190px; }
aside { max-width: 330px; }
#truth { padding: 6px 8px; border: 2px dashed #888; margin-bottom: 10px; }
#truth.success { border-color: #2a8a3a; } #truth.failure { border-color: #b8322a; }
.swatch { display: inline-block; width: 12px; height: 12px; margin-right: 6px; vertical-align: -1px; border: 1px solid #0003; }
ul { padding-left: 0; list-style: none; margin: 4px 0; } li { margin: 2px 0; }
.note { color: #555; font-size: 12px; margin-left: 20px; }
#status { font-size: 12px; color: #777; } #status.error { color: #b8322a; font-weight: 600; }
</style>
)lirf";

inline constexpr const char* replay_page_body = R"lirf(<h1 id="title"></h1>
<p id="description"></p>
<div id="main"><div>
<canvas id="view" width="720" height="440"></canvas>
<div id="controls">
<button id="back" title="one frame back">&#9664;</button>
<button id="play">pause</button>
<button id="forward" title="one frame on">&#9654;</button>
<input id="slider" type="range" min="0" max="0" step="1" value="0">
<span id="clock"></span>
</div>
<div><span id="phase"></span></div>
<canvas id="plot" width="720" height="180"></canvas>
</div>
<aside>
<div id="truth"></div>
<div id="verdict"></div>
<h3>Parts</h3><ul id="legend"></ul>
<p class="note">Drag to turn, wheel to zoom, double click for the first view.
Space plays and pauses, the arrow keys step.</p>
<p id="status">loading</p>
</aside></div>
)lirf";

inline constexpr const char* replay_page_script = R"lirf((function () {
'use strict';
const statusEl = document.getElementById('status');
function fail(message) {
  statusEl.textContent = 'error: ' + message;
  statusEl.className = 'error';
}
window.onerror = function (message, source, line) { fail(message + ' (line ' + line + ')'); };

const data = JSON.parse(document.getElementById('lirf-data').textContent);
const params = new URLSearchParams(window.location.search);
const shapes = data.shapes, poses = data.poses, frames = poses.length;
const $ = (id) => document.getElementById(id);

// ---- text -------------------------------------------------------------------------------------
$('title').textContent = data.title || (data.world + ' replay');
$('description').textContent = data.description;
const truth = $('truth');
if (data.ground_truth === null) {
  truth.textContent = 'Ground truth: not recorded.';
} else {
  truth.className = data.ground_truth ? 'success' : 'failure';
  truth.innerHTML = '<b>Ground truth: ' + (data.ground_truth ? 'success' : 'failure') + '</b><br>' +
    '<small>evaluation only: read from the simulator after the episode, never seen by any learner.</small>';
  if (data.ground_truth_note) truth.innerHTML += '<br><small>' + escapeHtml(data.ground_truth_note) + '</small>';
}
function escapeHtml(s) { return s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;'); }
function hex(c) {
  const h = (v) => Math.max(0, Math.min(255, Math.round(255 * v))).toString(16).padStart(2, '0');
  return '#' + h(c[0]) + h(c[1]) + h(c[2]);
}
for (const s of shapes) {
  const li = document.createElement('li');
  li.innerHTML = '<span class="swatch" style="background:' + hex(s.colour) + '"></span>' + escapeHtml(s.name) +
    (s.marked ? ' <b>(marked)</b><div class="note">' + escapeHtml(s.note) + '</div>' : '');
  $('legend').appendChild(li);
}
if (data.verdicts.length) {
  $('verdict').innerHTML = '<b>Verdicts D*</b> (' + escapeHtml(data.verdict_rule || 'D of the probe\'s last frame') +
    ', threshold ' + data.threshold + '): ' + data.verdicts.map((v) => v.d_star.toFixed(3) +
    (v.claimed ? ' claims success' : ' no claim')).join('; ');
}

// ---- segments: the phase of every frame ------------------------------------------------------
function segmentAt(f) {
  let k = 0;
  for (let i = 0; i < data.segments.length; ++i) if (data.segments[i].first <= f) k = i;
  return data.segments[k];
}
const hasTask = data.segments.some((s) => s.kind === 'task');
function phaseName(s) {
  if (!s) return '';
  if (s.kind === 'probe') return hasTask ? 'probe (verifying attempt ' + s.attempt + ')' : 'probe';
  return s.attempt === 1 ? 'task policy' : 're-perform ' + (s.attempt - 1);
}

// ---- poses ------------------------------------------------------------------------------------
// Part i of frame f: row-major basis b[0..8], origin o[0..2]. Between frames: positions lerped,
// bases lerped and made orthonormal again.
function poseAt(u, i) {
  const f0 = Math.max(0, Math.min(frames - 1, Math.floor(u))), f1 = Math.min(frames - 1, f0 + 1), w = u - f0;
  const a = poses[f0], b = poses[f1], m = new Array(12);
  for (let k = 0; k < 12; ++k) m[k] = (1 - w) * a[12 * i + k] + w * b[12 * i + k];
  if (w > 0) orthonormalise(m);
  return m;
}
function orthonormalise(m) {
  // Columns x = (m0, m3, m6), y = (m1, m4, m7); z = x × y.
  let x = [m[0], m[3], m[6]], y = [m[1], m[4], m[7]];
  x = norm(x);
  const d = dot(x, y);
  y = norm([y[0] - d * x[0], y[1] - d * x[1], y[2] - d * x[2]]);
  const z = cross(x, y);
  m[0] = x[0]; m[3] = x[1]; m[6] = x[2]; m[1] = y[0]; m[4] = y[1]; m[7] = y[2]; m[2] = z[0]; m[5] = z[1]; m[8] = z[2];
}
function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
function norm(a) { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }
function apply(m, p) {
  return [m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[9], m[3] * p[0] + m[4] * p[1] + m[5] * p[2] + m[10],
          m[6] * p[0] + m[7] * p[1] + m[8] * p[2] + m[11]];
}

// ---- the camera: an orbit around the moving parts ---------------------------------------------
// How far part i reaches from its centre along world axis k, at pose p.
function reach(s, p, i, k) {
  const z = s.size, row = p.slice(12 * i + 3 * k, 12 * i + 3 * k + 3).map(Math.abs);
  if (s.kind === 'box') return row[0] * z[0] + row[1] * z[1] + row[2] * z[2];
  if (s.kind === 'sphere') return z[0];
  return z[0] + row[2] * z[1];
}
const moving = shapes.map((s, i) => poses.some((p) => poses[0].slice(12 * i, 12 * i + 12).some((v, k) => v !== p[12 * i + k])));
const framed = moving.some((x) => x) ? moving : shapes.map(() => true);
const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (const p of poses) for (let i = 0; i < shapes.length; ++i) {
  if (!framed[i]) continue;
  for (let k = 0; k < 3; ++k) {
    const r = reach(shapes[i], p, i, k);
    lo[k] = Math.min(lo[k], p[12 * i + 9 + k] - r);
    hi[k] = Math.max(hi[k], p[12 * i + 9 + k] + r);
  }
}
const target = [0, 1, 2].map((k) => (lo[k] + hi[k]) / 2);
const extent = Math.max(0.12, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
const home = { azimuth: -Math.PI / 3, elevation: 0.45, distance: 2.5 * extent };
const orbit = Object.assign({}, home);
function eye() {
  const c = Math.cos(orbit.elevation);
  return [target[0] + orbit.distance * c * Math.cos(orbit.azimuth), target[1] + orbit.distance * c * Math.sin(orbit.azimuth),
          target[2] + orbit.distance * Math.sin(orbit.elevation)];
}
const light = norm([0.4, -0.8, 1.3]);
const view = $('view');

// ---- renderer 1: three.js (WebGL) --------------------------------------------------------------
function threeRenderer() {
  const renderer = new THREE.WebGLRenderer({ canvas: view, antialias: true, preserveDrawingBuffer: true });
  renderer.setClearColor(0xf3f5f8);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  const sun = new THREE.DirectionalLight(0xffffff, 0.75);
  sun.position.set(light[0], light[1], light[2]);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, view.width / view.height, 0.01, 100);
  camera.up.set(0, 0, 1);
  const objects = shapes.map((s) => {
    const material = new THREE.MeshLambertMaterial({ color: new THREE.Color(s.colour[0], s.colour[1], s.colour[2]) });
    let object;
    if (s.kind === 'box') {
      object = new THREE.Mesh(new THREE.BoxGeometry(2 * s.size[0], 2 * s.size[1], 2 * s.size[2]), material);
    } else if (s.kind === 'sphere') {
      object = new THREE.Mesh(new THREE.SphereGeometry(s.size[0], 24, 16), material);
    } else {
      // three.js cylinders run along y; ours along z.
      const body = new THREE.CylinderGeometry(s.size[0], s.size[0], 2 * s.size[1], 24);
      body.rotateX(Math.PI / 2);
      object = new THREE.Group();
      object.add(new THREE.Mesh(body, material));
      if (s.kind === 'capsule') for (const end of [-1, 1]) {
        const cap = new THREE.Mesh(new THREE.SphereGeometry(s.size[0], 16, 12), material);
        cap.position.set(0, 0, end * s.size[1]);
        object.add(cap);
      }
    }
    object.matrixAutoUpdate = false;
    scene.add(object);
    return object;
  });
  return {
    name: 'webgl',
    draw(u) {
      objects.forEach((o, i) => {
        const m = poseAt(u, i);
        o.matrix.set(m[0], m[1], m[2], m[9], m[3], m[4], m[5], m[10], m[6], m[7], m[8], m[11], 0, 0, 0, 1);
        o.matrixWorldNeedsUpdate = true;
      });
      const e = eye();
      camera.position.set(e[0], e[1], e[2]);
      camera.lookAt(target[0], target[1], target[2]);
      renderer.render(scene, camera);
    },
  };
}

// ---- renderer 2: canvas 2D, flat-shaded polygons far to near -----------------------------------
function ring(n, r, z) {
  const p = [];
  for (let k = 0; k < n; ++k) p.push([r * Math.cos(2 * Math.PI * k / n), r * Math.sin(2 * Math.PI * k / n), z]);
  return p;
}
function sphereFaces(r, dz, from, to) {  // latitude bands from..to (radians, -pi/2..pi/2), shifted by dz
  const faces = [], n = 12, bands = 6;
  for (let b = 0; b < bands; ++b) {
    const t0 = from + (to - from) * b / bands, t1 = from + (to - from) * (b + 1) / bands;
    const r0 = ring(n, r * Math.cos(t0), r * Math.sin(t0) + dz), r1 = ring(n, r * Math.cos(t1), r * Math.sin(t1) + dz);
    for (let k = 0; k < n; ++k) faces.push([r0[k], r0[(k + 1) % n], r1[(k + 1) % n], r1[k]]);
  }
  return faces;
}
function facesOf(s) {
  const z = s.size;
  if (s.kind === 'box') {
    const faces = [];
    for (let axis = 0; axis < 3; ++axis) for (const sign of [-1, 1]) {
      const u = (axis + 1) % 3, v = (axis + 2) % 3, face = [];
      for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
        const p = [0, 0, 0];
        p[axis] = sign * z[axis]; p[u] = a * z[u]; p[v] = b * z[v];
        face.push(p);
      }
      faces.push(face);
    }
    return faces;
  }
  if (s.kind === 'sphere') return sphereFaces(z[0], 0, -Math.PI / 2, Math.PI / 2);
  const n = 16, bottom = ring(n, z[0], -z[1]), top = ring(n, z[0], z[1]), faces = [];
  for (let k = 0; k < n; ++k) faces.push([bottom[k], bottom[(k + 1) % n], top[(k + 1) % n], top[k]]);
  if (s.kind === 'cylinder') { faces.push(bottom.slice().reverse()); faces.push(top); }
  else faces.push(...sphereFaces(z[0], -z[1], -Math.PI / 2, 0), ...sphereFaces(z[0], z[1], 0, Math.PI / 2));
  return faces;
}
function canvasRenderer() {
  const ctx = view.getContext('2d');
  // Faces wound outwards (every part is convex about its centre), with their outward normals.
  const meshes = shapes.map((s) => facesOf(s).map((face) => {
    const c = face.reduce((a, p) => [a[0] + p[0] / face.length, a[1] + p[1] / face.length, a[2] + p[2] / face.length], [0, 0, 0]);
    let n = norm(cross([face[1][0] - face[0][0], face[1][1] - face[0][1], face[1][2] - face[0][2]],
                       [face[2][0] - face[0][0], face[2][1] - face[0][1], face[2][2] - face[0][2]]));
    if (dot(n, c) < 0) n = [-n[0], -n[1], -n[2]];
    return { points: face, centre: c, normal: n };
  }));
  // Large flat parts (floors, walls) are drawn first: depth order by face centre fails for them.
  const background = shapes.map((s) => s.kind === 'box' && Math.max(s.size[0], s.size[1], s.size[2]) > 0.2);
  return {
    name: 'canvas',
    draw(u) {
      const w = view.width, h = view.height, e = eye();
      const f = norm([target[0] - e[0], target[1] - e[1], target[2] - e[2]]);
      const r = norm(cross(f, [0, 0, 1])), up = cross(r, f);
      const focal = 0.5 * h / Math.tan(20 * Math.PI / 180);
      const polygons = [];
      meshes.forEach((mesh, i) => {
        const m = poseAt(u, i), s = shapes[i];
        for (const face of mesh) {
          const c = apply(m, face.centre);
          const n = [m[0] * face.normal[0] + m[1] * face.normal[1] + m[2] * face.normal[2],
                     m[3] * face.normal[0] + m[4] * face.normal[1] + m[5] * face.normal[2],
                     m[6] * face.normal[0] + m[7] * face.normal[1] + m[8] * face.normal[2]];
          if (dot(n, [e[0] - c[0], e[1] - c[1], e[2] - c[2]]) <= 0) continue;  // facing away
          const shade = 0.45 + 0.75 * Math.max(0, dot(n, light));
          const screen = [];
          let ok = true;
          for (const p of face.points) {
            const q = apply(m, p), d = [q[0] - e[0], q[1] - e[1], q[2] - e[2]], depth = dot(d, f);
            if (depth < 0.01) { ok = false; break; }
            screen.push([w / 2 + focal * dot(d, r) / depth, h / 2 - focal * dot(d, up) / depth]);
          }
          if (!ok) continue;
          const depth = dot([c[0] - e[0], c[1] - e[1], c[2] - e[2]], f);
          polygons.push({ screen, depth, layer: background[i] ? 0 : 1,
                          colour: hex(s.colour.map((v) => v * shade)) });
        }
      });
      polygons.sort((a, b) => a.layer - b.layer || b.depth - a.depth);
      ctx.fillStyle = '#f3f5f8';
      ctx.fillRect(0, 0, w, h);
      for (const p of polygons) {
        ctx.beginPath();
        ctx.moveTo(p.screen[0][0], p.screen[0][1]);
        for (let k = 1; k < p.screen.length; ++k) ctx.lineTo(p.screen[k][0], p.screen[k][1]);
        ctx.closePath();
        ctx.fillStyle = p.colour;
        ctx.strokeStyle = p.colour;
        ctx.fill();
        ctx.stroke();
      }
    },
  };
}

function makeRenderer() {
  if (params.get('renderer') !== 'canvas' && window.THREE) {
    try { return threeRenderer(); } catch (e) { /* no WebGL here: the canvas renderer draws */ }
  }
  return canvasRenderer();
}
const renderer = makeRenderer();

// ---- the plot: D(o_t), the threshold, the verdicts, the phases, the cursor ---------------------
const plot = $('plot'), pctx = plot.getContext('2d');
function drawPlot(u) {
  const w = plot.width, h = plot.height, left = 40, right = 10, top = 18, bottom = 22;
  const x = (f) => left + (w - left - right) * (frames > 1 ? f / (frames - 1) : 0.5);
  const y = (v) => top + (h - top - bottom) * (1 - v);
  pctx.clearRect(0, 0, w, h);
  pctx.font = '11px system-ui, sans-serif';
  data.segments.forEach((s, i) => {
    const end = i + 1 < data.segments.length ? data.segments[i + 1].first : frames;
    pctx.fillStyle = s.kind === 'probe' ? '#fdebd3' : s.attempt === 1 ? '#e3eefc' : '#ece4fb';
    pctx.fillRect(x(s.first), top, Math.max(1, x(Math.max(s.first, end - 1)) - x(s.first)), h - top - bottom);
    // The longest label that fits the band: many re-performs make narrow bands.
    const labels = s.kind === 'probe' ? ['probe', 'p'] : s.attempt === 1 ? ['task', 't'] :
      ['re-perform ' + (s.attempt - 1), 'r' + (s.attempt - 1)];
    const room = x(Math.max(s.first, end - 1)) - x(s.first) - 3;
    const label = labels.find((l) => pctx.measureText(l).width <= room);
    pctx.fillStyle = '#555';
    if (label) pctx.fillText(label, x(s.first) + 2, top - 4);
  });
  pctx.strokeStyle = '#999';
  pctx.beginPath(); pctx.moveTo(left, top); pctx.lineTo(left, h - bottom); pctx.lineTo(w - right, h - bottom); pctx.stroke();
  pctx.fillStyle = '#555';
  for (const v of [0, 0.5, 1]) pctx.fillText(v.toFixed(1), 8, y(v) + 4);
  pctx.fillText('frame', w - right - 32, h - 6);
  pctx.setLineDash([5, 4]);
  pctx.beginPath(); pctx.moveTo(left, y(data.threshold)); pctx.lineTo(w - right, y(data.threshold)); pctx.stroke();
  pctx.setLineDash([]);
  if (data.d.length) {
    pctx.strokeStyle = '#1f4fa8'; pctx.lineWidth = 1.5;
    pctx.beginPath();
    data.d.forEach((v, f) => (f ? pctx.lineTo(x(f), y(v)) : pctx.moveTo(x(f), y(v))));
    pctx.stroke();
    pctx.lineWidth = 1;
    pctx.fillStyle = '#1f4fa8';
    pctx.fillText('D(o_t)', left + 4, top + 12);
  } else {
    pctx.fillStyle = '#777';
    pctx.fillText('no classifier on this page', left + 4, top + 12);
  }
  pctx.fillStyle = '#777';
  pctx.fillText('threshold ' + data.threshold, w - right - 80, y(data.threshold) - 4);
  let labelled = -Infinity;  // where the last verdict's label ended: labels never overlap
  for (const v of data.verdicts) {
    pctx.fillStyle = v.claimed ? '#2a8a3a' : '#b8322a';
    pctx.beginPath(); pctx.arc(x(v.frame), y(v.d_star), 5, 0, 2 * Math.PI); pctx.fill();
    const text = 'D* ' + v.d_star.toFixed(2), at = Math.min(x(v.frame) + 6, w - 60);
    if (at > labelled) {
      pctx.fillText(text, at, y(v.d_star) - 6);
      labelled = at + pctx.measureText(text).width + 4;
    }
  }
  pctx.strokeStyle = '#000';
  pctx.beginPath(); pctx.moveTo(x(u), top); pctx.lineTo(x(u), h - bottom); pctx.stroke();
}

// ---- playing ------------------------------------------------------------------------------------
const slider = $('slider'), playButton = $('play');
slider.max = String(frames - 1);
let u = 0, playing = true, last = null;
// Frames per second: a short episode (the blocks' few primitives) still takes a few seconds.
const rate = Math.max(2, Math.min(12, frames / 6));
if (params.has('t')) {
  const t = Math.max(0, Math.min(1, parseFloat(params.get('t')) || 0));
  u = Math.round(t * (frames - 1));
  playing = false;
}
function show() {
  const f = Math.round(u);
  slider.value = String(f);
  $('clock').textContent = 'frame ' + f + ' / ' + (frames - 1);
  const s = segmentAt(f);
  let text = phaseName(s);
  if (data.d.length) text += ', D(o_t) = ' + data.d[f].toFixed(3);
  $('phase').textContent = text;
  playButton.textContent = playing ? 'pause' : 'play';
  renderer.draw(u);
  drawPlot(u);
}
function tick(now) {
  if (playing) {
    if (last !== null) u += rate * (now - last) / 1000;
    if (u >= frames - 1) { u = frames - 1; playing = false; }
    last = now;
    show();
  } else {
    last = null;
  }
  requestAnimationFrame(tick);
}
function pause() { playing = false; }
playButton.onclick = () => { if (!playing && u >= frames - 1) u = 0; playing = !playing; show(); };
$('back').onclick = () => { pause(); u = Math.max(0, Math.round(u) - 1); show(); };
$('forward').onclick = () => { pause(); u = Math.min(frames - 1, Math.round(u) + 1); show(); };
slider.oninput = () => { pause(); u = parseInt(slider.value, 10); show(); };
document.addEventListener('keydown', (e) => {
  if (e.key === ' ') { e.preventDefault(); playButton.onclick(); }
  else if (e.key === 'ArrowLeft') $('back').onclick();
  else if (e.key === 'ArrowRight') $('forward').onclick();
});
let drag = null;
view.addEventListener('pointerdown', (e) => { drag = [e.clientX, e.clientY]; view.setPointerCapture(e.pointerId); });
view.addEventListener('pointerup', () => { drag = null; });
view.addEventListener('pointermove', (e) => {
  if (!drag) return;
  orbit.azimuth -= 0.01 * (e.clientX - drag[0]);
  orbit.elevation = Math.max(-1.4, Math.min(1.5, orbit.elevation + 0.01 * (e.clientY - drag[1])));
  drag = [e.clientX, e.clientY];
  show();
});
view.addEventListener('wheel', (e) => {
  e.preventDefault();
  orbit.distance = Math.max(0.05, Math.min(20, orbit.distance * Math.exp(0.001 * e.deltaY)));
  show();
}, { passive: false });
view.addEventListener('dblclick', () => { Object.assign(orbit, home); show(); });

show();  // the first picture now, not at the next animation frame
if (!statusEl.className) statusEl.textContent = 'ok renderer=' + renderer.name;
requestAnimationFrame(tick);
})();
)lirf";

}  // namespace lirf::viz
