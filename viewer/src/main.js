// The page `mimic view` writes: A's result in 3D beside F and the truth, in one view (so they
// turn together), coloured by the error against the truth or by the displacement from F, with a
// colour bar in mm; for a sequence or a fit's iterations, play / pause / scrub and a per-frame
// error plot. Everything it shows is in the page: the data are in <script id="mimic-data">.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const data = JSON.parse(document.getElementById("mimic-data").textContent);

// ---- the data: base64 arrays, positions as int16 offsets from F ------------------------
function bytes(b64) {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
  return out.buffer;
}
const faces = new Uint32Array(bytes(data.faces));
const reference = new Float32Array(bytes(data.reference));
const V = reference.length / 3;
// Each set of frames: int16 offsets from F, times `scale` (world units per step).
function frameSet(set) {
  if (!set) return null;
  const q = new Int16Array(bytes(set.offsets));
  const n = q.length / (3 * V);
  const frames = [];
  for (let k = 0; k < n; ++k) {
    const p = new Float32Array(3 * V);
    for (let i = 0; i < 3 * V; ++i) p[i] = reference[i] + set.scale * q[3 * V * k + i];
    frames.push(p);
  }
  return frames;
}
const results = frameSet(data.results);
const truths = frameSet(data.truth);  // one per result frame, or one for all, or none
const points = data.points ? new Float32Array(bytes(data.points)) : null;
const N = results.length;
const mm = data.unit_mm;
const truthOf = (k) => (truths ? truths[Math.min(k, truths.length - 1)] : null);

// ---- per-vertex measures, mm -----------------------------------------------------------
function distances(a, b) {
  const d = new Float32Array(V);
  for (let v = 0; v < V; ++v) {
    const x = a[3 * v] - b[3 * v], y = a[3 * v + 1] - b[3 * v + 1], z = a[3 * v + 2] - b[3 * v + 2];
    d[v] = Math.sqrt(x * x + y * y + z * z) * mm;
  }
  return d;
}
const mean = (d) => d.reduce((s, x) => s + x, 0) / d.length;
// Per frame: the mean error of the result and of doing nothing (F), against the truth.
const errorPlot = truths ? results.map((r, k) => [mean(distances(r, truthOf(k))), mean(distances(reference, truthOf(k)))]) : null;
// The colour scale's top: the 98th percentile over all frames, so one outlier does not wash
// the rest out; the same for every frame, so colours compare across frames.
function scaleTop(measure) {
  const all = [];
  for (let k = 0; k < N; k += Math.max(1, Math.floor(N / 20))) all.push(...measure(k));
  all.sort((a, b) => a - b);
  const top = all.length ? all[Math.floor(0.98 * (all.length - 1))] : 1;
  const nice = [0.5, 1, 2, 3, 5, 8, 10, 15, 20, 30, 50, 100];
  return nice.find((x) => x >= 0.999 * top) || Math.ceil(top);  // 0.999: the int16 offsets' rounding
}
const modes = {};
if (truths) modes.error = { label: "error against the truth", of: (k) => distances(results[k], truthOf(k)) };
modes.displacement = { label: "displacement from F", of: (k) => distances(results[k], reference) };
for (const m of Object.values(modes)) m.top = scaleTop(m.of);
let mode = truths ? "error" : "displacement";

// A perceptual-ish ramp (dark blue, teal, yellow, red): the viridis-like stops of the SVG pictures.
const stops = [[0.23, 0.30, 0.75], [0.13, 0.62, 0.62], [0.55, 0.80, 0.30], [0.99, 0.80, 0.15], [0.85, 0.15, 0.12]];
function ramp(t) {
  t = Math.min(1, Math.max(0, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(t)), f = t - i;
  return stops[i].map((c, j) => c + f * (stops[i + 1][j] - c));
}

// ---- the scene: F, the result (with the target points), the truth, side by side ---------
// One box around every shape shown, so that side by side they never overlap.
const box = new THREE.Box3().setFromArray(reference);
for (const p of [...results, ...(truths || [])]) box.union(new THREE.Box3().setFromArray(p));
const size = box.getSize(new THREE.Vector3());
const gap = 1.15 * size.x;
// No multisampling, and Lambert shading: without a GPU (a headless browser, a remote desktop)
// WebGL runs in software, where 4x multisampling and physically based shading each cost about
// half the frame rate (measured in headless Chromium on 2 cores: 6 -> 14 frames/s for the first).
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
const view = document.getElementById("view");
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404048, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
scene.add(sun);

function meshOf(positions, coloured) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(positions), 3));
  g.setIndex(new THREE.BufferAttribute(faces, 1));
  if (coloured) g.setAttribute("color", new THREE.BufferAttribute(new Float32Array(3 * V), 3));
  g.computeVertexNormals();
  const m = new THREE.MeshLambertMaterial({ color: coloured ? 0xffffff : 0xc9c4bc, vertexColors: coloured, side: THREE.DoubleSide });
  return new THREE.Mesh(g, m);
}
const panels = [];
function panel(object, title) {
  object.position.x = panels.length * gap;
  scene.add(object);
  panels.push(title);
  return object;
}
const fMesh = panel(meshOf(reference, false), "F (A neutral)");
const rMesh = panel(meshOf(results[0], true), data.result_title || "mimic");
let pMesh = null;
if (points) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(points, 3));
  pMesh = new THREE.Points(g, new THREE.PointsMaterial({ color: 0x2050c0, size: 0.0006 * size.length() * Math.max(1, Math.sqrt(20000 / (points.length / 3))),
                                                           sizeAttenuation: true,
                                                           transparent: true, opacity: 0.45 }));
  pMesh.position.x = rMesh.position.x;
  scene.add(pMesh);
}
const tMesh = truths ? panel(meshOf(truths[0], false), "truth") : null;
document.getElementById("titles").innerHTML = panels.map((t) => `<span>${t}</span>`).join("");

const camera = new THREE.PerspectiveCamera(30, 1, size.length() / 100, size.length() * 100);
const centre = box.getCenter(new THREE.Vector3()).add(new THREE.Vector3(((panels.length - 1) * gap) / 2, 0, 0));
const controls = new OrbitControls(camera, renderer.domElement);
function frameAll() {
  const width = (panels.length - 1) * gap + size.x;
  const fit = Math.max(width / camera.aspect, size.y) * 1.15;
  camera.position.copy(centre).add(new THREE.Vector3(0, 0, fit / (2 * Math.tan((camera.fov * Math.PI) / 360)) + size.z));
  controls.target.copy(centre);
  controls.update();
}
function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
resize();
frameAll();
window.addEventListener("resize", () => { resize(); frameAll(); });

// ---- showing frame k --------------------------------------------------------------------
function setPositions(mesh, p) {
  mesh.geometry.attributes.position.array.set(p);
  mesh.geometry.attributes.position.needsUpdate = true;
  mesh.geometry.computeVertexNormals();
}
function colour(k) {
  const d = modes[mode].of(k), top = modes[mode].top;
  const c = rMesh.geometry.attributes.color.array;
  for (let v = 0; v < V; ++v) c.set(ramp(d[v] / top), 3 * v);
  rMesh.geometry.attributes.color.needsUpdate = true;
  drawBar();
}
let frame = 0;
function show(k) {
  frame = k;
  setPositions(rMesh, results[k]);
  if (tMesh) setPositions(tMesh, truthOf(k));
  colour(k);
  const label = data.frame_labels ? data.frame_labels[k] : `frame ${k + 1} / ${N}`;
  document.getElementById("frame").textContent = label;
  document.getElementById("scrub").value = k;
  drawPlot();
}

// ---- the colour bar and the error plot --------------------------------------------------
function drawBar() {
  const bar = document.getElementById("bar"), g = bar.getContext("2d");
  const w = bar.width, h = bar.height, top = modes[mode].top;
  g.clearRect(0, 0, w, h);
  for (let x = 0; x < w - 40; ++x) {
    const [r, gg, b] = ramp(x / (w - 41));
    g.fillStyle = `rgb(${255 * r},${255 * gg},${255 * b})`;
    g.fillRect(x + 20, 4, 1, 14);
  }
  g.fillStyle = "#222";
  g.font = "12px sans-serif";
  g.textAlign = "center";
  const ticks = top / 4 >= 1 && Number.isInteger(top / 4) ? 4 : top % 5 === 0 ? 5 : top % 3 === 0 ? 3 : 2;
  for (let i = 0; i <= ticks; ++i) g.fillText(`${+((top * i) / ticks).toFixed(1)}`, 20 + (i * (w - 41)) / ticks, 32);
  document.getElementById("barlabel").textContent = `${modes[mode].label}, mm (top of the scale: ${top} mm)`;
}
function drawPlot() {
  const plot = document.getElementById("plot");
  if (!errorPlot || N < 2) { plot.style.display = "none"; return; }
  const g = plot.getContext("2d"), w = plot.width, h = plot.height, pad = 30;
  const top = Math.max(...errorPlot.flat()) * 1.1 || 1;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = "#bbb";
  g.strokeRect(pad, 6, w - pad - 6, h - pad);
  const X = (k) => pad + ((w - pad - 6) * k) / (N - 1), Y = (e) => 6 + (h - pad) * (1 - e / top);
  for (const [i, colour] of [[1, "#999"], [0, "#c03020"]]) {
    g.strokeStyle = colour;
    g.lineWidth = 1.5;
    g.beginPath();
    errorPlot.forEach((e, k) => (k ? g.lineTo(X(k), Y(e[i])) : g.moveTo(X(k), Y(e[i]))));
    g.stroke();
  }
  g.strokeStyle = "#2050c0";
  g.beginPath();
  g.moveTo(X(frame), 6);
  g.lineTo(X(frame), h - pad + 6);
  g.stroke();
  g.fillStyle = "#222";
  g.font = "12px sans-serif";
  g.fillText(`${top.toFixed(1)} mm`, 2, 14);
  g.fillText("mean error per frame over all vertices, mm: mimic (red), doing nothing (grey)", pad + 6, h - 8);
}

// ---- controls ---------------------------------------------------------------------------
const scrub = document.getElementById("scrub");
scrub.max = N - 1;
scrub.addEventListener("input", () => { playing = false; show(Number(scrub.value)); });
const play = document.getElementById("play");
let playing = N > 1 && data.fps > 0;
play.textContent = playing ? "pause" : "play";
play.addEventListener("click", () => { playing = !playing; play.textContent = playing ? "pause" : "play"; last = null; });
if (N < 2) document.getElementById("transport").style.display = "none";
document.getElementById("rate").textContent = data.fps > 0 ? `${data.fps} frames/s` : "";
const modeButton = document.getElementById("mode");
modeButton.style.display = Object.keys(modes).length > 1 ? "" : "none";
modeButton.addEventListener("click", () => { mode = mode === "error" ? "displacement" : "error"; colour(frame); });
const pointsButton = document.getElementById("points");
pointsButton.style.display = pMesh ? "" : "none";
pointsButton.addEventListener("click", () => { pMesh.visible = !pMesh.visible; });

// ---- the loop, and what a test reads: #status holds the page's state as JSON --------------
// `stepped` frames were shown by playing, over `played_ms` of the page's clock.
const status = { frames: N, frame: 0, drawn: 0, drawn_per_second: 0, playing, stepped: 0, played_ms: 0, mode, bar_top_mm: 0,
                 nonblank: false };
let last = null, previous = 0, drawnAt = [];
function nonblank() {
  // The whole canvas against the background: thin shapes (the heart example's line) miss any
  // grid of samples. Blank means fewer than 1 in 2000 pixels of another colour.
  const gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(4 * w * h);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let other = 0;
  for (let i = 0; i < px.length; i += 4)
    if (Math.abs(px[i] - 244) + Math.abs(px[i + 1] - 244) + Math.abs(px[i + 2] - 242) > 12) ++other;
  return other > (w * h) / 2000;
}
function loop(now) {
  if (playing && data.fps > 0) {
    if (last === null) last = now;
    else status.played_ms += now - previous;
    const step = Math.floor(((now - last) / 1000) * data.fps);
    if (step > 0) { last += (step * 1000) / data.fps; status.stepped += step; show((frame + step) % N); }
  }
  sun.position.copy(camera.position).add(new THREE.Vector3(0, size.y, 0));
  renderer.render(scene, camera);
  drawnAt.push(now);
  while (drawnAt.length && now - drawnAt[0] > 1000) drawnAt.shift();
  Object.assign(status, { frame, drawn: status.drawn + 1, drawn_per_second: drawnAt.length, playing, mode, bar_top_mm: modes[mode].top });
  if (status.drawn === 2 || status.drawn % 30 === 0) status.nonblank = nonblank();
  document.getElementById("status").textContent = JSON.stringify(status);
  previous = now;
  requestAnimationFrame(loop);
}
// The address may ask for a frame and a pause: page.html#frame=20&pause (as the README's pictures do).
const ask = new URLSearchParams(location.hash.slice(1));
if (ask.has("pause")) playing = false;
play.textContent = playing ? "pause" : "play";
show(Math.min(N - 1, Math.max(0, Number(ask.get("frame")) || 0)));
// page.html#bench=60: how fast frames can be shown here, each updated, drawn and finished (a
// one-pixel read waits for the GPU, or the software renderer); in status.bench_frames_per_second.
if (ask.has("bench"))
  setTimeout(() => {
    const n = Number(ask.get("bench")) || 60, gl = renderer.getContext(), px = new Uint8Array(4);
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) {
      show((frame + 1) % N);
      renderer.render(scene, camera);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    }
    status.bench_frames_per_second = (1000 * n) / (performance.now() - t0);
    document.getElementById("status").textContent = JSON.stringify(status);
  }, 0);
requestAnimationFrame(loop);
