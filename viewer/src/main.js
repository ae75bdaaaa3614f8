// The page `mimic view` writes: A's result in 3D beside F and the truth, in one view (so they
// turn together), coloured by the error against the truth or by the displacement from F, with a
// colour bar in mm; for a sequence or a fit's iterations, play / pause / scrub and a per-frame
// error plot. Everything it shows is in the page: the data are in <script id="mimic-data">.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { MeshoptSimplifier } from "meshoptimizer/simplifier";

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
let playing = N > 1 && data.fps > 0;  // a sequence plays from the start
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
// No multisampling, and the lighting worked out per vertex on the CPU: without a GPU (a
// headless browser, a remote desktop) WebGL runs in software, where 4x multisampling and
// physically based shading each cost about half the frame rate, and three's Lambert shading
// (lit per pixel) costs about a third of it again beside an unlit material whose vertex colours
// hold the same light. The drawing is kept between frames (preserveDrawingBuffer), so that a new
// frame of a sequence redraws only the panels that move, not F (see draw()).
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
// While a sequence plays, the view is drawn at `playScale` of the screen's pixels (#scale=1 for
// all of them); paused, at all of them. Software WebGL's time grows with the pixels drawn.
const ask0 = new URLSearchParams(location.hash.slice(1));
const playScale = Math.min(1, Math.max(0.25, Number(ask0.get("scale")) || 0.75));
renderer.setPixelRatio(window.devicePixelRatio);
const view = document.getElementById("view");
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
// The light: three's Lambert model, worked out per vertex (Gouraud shading; a triangle here covers
// a few pixels, so per pixel would look the same). A hemisphere light (white from above, dark
// grey from below) and a sun above the camera, which follows it, both of strength 1.6:
// colour = albedo / pi * 1.6 * (mix(ground, sky, (1 + n.y) / 2) + |n . sun|), in linear light;
// |n . sun|, since either side of the surface may face the camera.
const ground = new THREE.Color(0x404048), grey = new THREE.Color(0xc9c4bc), strength = 1.6 / Math.PI;
const sunDirection = new THREE.Vector3(), lit = new THREE.Vector3(NaN);
function light(mesh) {
  const n = mesh.userData.normals, albedo = mesh.userData.albedo, c = mesh.geometry.attributes.color.array;
  const [sx, sy, sz] = [sunDirection.x, sunDirection.y, sunDirection.z];
  for (let i = 0; i < 3 * V; i += 3) {
    const w = 0.5 + 0.5 * n[i + 1], d = Math.abs(n[i] * sx + n[i + 1] * sy + n[i + 2] * sz);
    const r = albedo ? albedo[i] : grey.r, g = albedo ? albedo[i + 1] : grey.g, b = albedo ? albedo[i + 2] : grey.b;
    c[i] = r * strength * (ground.r + w * (1 - ground.r) + d);
    c[i + 1] = g * strength * (ground.g + w * (1 - ground.g) + d);
    c[i + 2] = b * strength * (ground.b + w * (1 - ground.b) + d);
  }
  mesh.geometry.attributes.color.needsUpdate = true;
}

// Vertex normals, area-weighted, straight on typed arrays (three's computeVertexNormals goes
// through a Vector3 a corner; this is several times faster, and each frame's are kept).
function normalsOf(p) {
  const n = new Float32Array(3 * V);
  for (let f = 0; f < faces.length; f += 3) {
    const a = 3 * faces[f], b = 3 * faces[f + 1], c = 3 * faces[f + 2];
    const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
    const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
    const x = uy * vz - uz * vy, y = uz * vx - ux * vz, z = ux * vy - uy * vx;
    n[a] += x, n[a + 1] += y, n[a + 2] += z;
    n[b] += x, n[b + 1] += y, n[b + 2] += z;
    n[c] += x, n[c + 1] += y, n[c + 2] += z;
  }
  for (let i = 0; i < 3 * V; i += 3) {
    const l = Math.hypot(n[i], n[i + 1], n[i + 2]) || 1;
    n[i] /= l, n[i + 1] /= l, n[i + 2] /= l;
  }
  return n;
}
// What each frame needs, made once and kept: positions and normals for the
// result and the truth, and the result's colours for each colour mode.
const cache = new Map();
function cached(key, make) {
  if (!cache.has(key)) cache.set(key, make());
  return cache.get(key);
}
const normalsOfResult = (k) => cached(`rn${k}`, () => normalsOf(results[k]));
const normalsOfTruth = (k) => cached(`tn${Math.min(k, truths.length - 1)}`, () => normalsOf(truthOf(k)));
// All the triangles, and, while a sequence plays, a third of them (meshoptimizer's simplifier on
// F: the same vertices, fewer and larger triangles; without a GPU, WebGL's time grows with the
// triangles drawn). The light is worked out on the full mesh's normals either way.
const allFaces = new THREE.BufferAttribute(faces, 1);
let playFaces = null;
function meshOf(positions) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(positions), 3));
  g.setIndex(allFaces);
  g.setAttribute("color", new THREE.BufferAttribute(new Float32Array(3 * V), 3));
  const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }));
  mesh.userData = { normals: normalsOf(positions), albedo: null };
  return mesh;
}
const panels = [];
function panel(object, title) {
  object.position.x = panels.length * gap;
  scene.add(object);
  panels.push(title);
  return object;
}
const fMesh = panel(meshOf(reference), "F (A neutral)");
const rMesh = panel(meshOf(results[0]), data.result_title || "mimic");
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
const tMesh = truths ? panel(meshOf(truths[0]), "truth") : null;
// Where each panel can be, over all its frames, in its own frame: what a frame's change redraws.
function boxOf(sets) {
  const b = new THREE.Box3();
  for (const p of sets) b.union(new THREE.Box3().setFromArray(p));
  return b;
}
const moving = [[rMesh, boxOf(points ? [...results, points] : results)], ...(tMesh ? [[tMesh, boxOf(truths)]] : [])];
const still = [[fMesh, boxOf([reference])]];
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
  renderer.setPixelRatio(window.devicePixelRatio * (playing ? playScale : 1));
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
resize();
frameAll();
window.addEventListener("resize", () => { resize(); frameAll(); dirty = true; });

// ---- showing frame k --------------------------------------------------------------------
// Only what changed is sent to WebGL: a frame's positions, normals and colours, kept from the
// first time it was shown, are copied into the meshes' buffers.
function setAttribute(mesh, name, values) {
  const a = mesh.geometry.attributes[name];
  a.array.set(values);
  a.needsUpdate = true;
}
function setPositions(mesh, p, n) {
  setAttribute(mesh, "position", p);
  mesh.userData.normals = n;
  light(mesh);
}
function coloursOf(k) {
  return cached(`c${mode}${k}`, () => {
    const d = modes[mode].of(k), top = modes[mode].top, c = new Float32Array(3 * V);
    for (let v = 0; v < V; ++v) c.set(ramp(d[v] / top), 3 * v);
    return c;
  });
}
// `dirty`: the whole view must be drawn again; `changed`: only the panels that move.
let frame = 0, dirty = true, changed = false;
function show(k) {
  frame = k;
  rMesh.userData.albedo = coloursOf(k);
  setPositions(rMesh, results[k], normalsOfResult(k));
  if (tMesh) setPositions(tMesh, truthOf(k), normalsOfTruth(k));
  changed = true;
  const label = data.frame_labels ? data.frame_labels[k] : `frame ${k + 1} / ${N}`;
  document.getElementById("frame").textContent = label;
  document.getElementById("scrub").value = k;
  drawCursor();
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
// The plot is drawn once; the current frame is a line over it (#cursor), moved frame by frame.
let X = null;
function drawPlot() {
  const plot = document.getElementById("plot");
  if (!errorPlot || N < 2) { document.getElementById("plotbox").style.display = "none"; return; }
  const g = plot.getContext("2d"), w = plot.width, h = plot.height, pad = 30;
  const top = Math.max(...errorPlot.flat()) * 1.1 || 1;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = "#bbb";
  g.strokeRect(pad, 6, w - pad - 6, h - pad);
  X = (k) => pad + ((w - pad - 6) * k) / (N - 1);
  const Y = (e) => 6 + (h - pad) * (1 - e / top);
  for (const [i, colour] of [[1, "#999"], [0, "#c03020"]]) {
    g.strokeStyle = colour;
    g.lineWidth = 1.5;
    g.beginPath();
    errorPlot.forEach((e, k) => (k ? g.lineTo(X(k), Y(e[i])) : g.moveTo(X(k), Y(e[i]))));
    g.stroke();
  }
  g.fillStyle = "#222";
  g.font = "12px sans-serif";
  g.fillText(`${top.toFixed(1)} mm`, 2, 14);
  g.fillText("mean error per frame over all vertices, mm: mimic (red), doing nothing (grey)", pad + 6, h - 8);
  const cursor = document.getElementById("cursor");
  cursor.style.top = "6px";
  cursor.style.height = `${h - pad}px`;
}
function drawCursor() {
  if (X) document.getElementById("cursor").style.transform = `translateX(${X(frame) - 0.75}px)`;
}
drawPlot();
drawBar();
// Every frame's normals and colours made now, at the page's opening (half a second for the
// 90-frame video), so that playing does no more than copy them.
for (let k = 0; k < N; ++k) {
  normalsOfResult(k), coloursOf(k);
  if (truths) normalsOfTruth(k);
}

// ---- controls ---------------------------------------------------------------------------
const scrub = document.getElementById("scrub");
scrub.max = N - 1;
scrub.addEventListener("input", () => { if (playing) setPlaying(false); show(Number(scrub.value)); });
const play = document.getElementById("play");
play.textContent = playing ? "pause" : "play";
// While playing: fewer triangles (once the simplifier is ready) and fewer pixels.
function detail() {
  for (const m of [fMesh, rMesh, tMesh]) if (m) m.geometry.setIndex(playing && playFaces ? playFaces : allFaces);
}
const lodShare = Math.min(1, Math.max(0.05, Number(ask0.get("lod")) || 1 / 3));
if (lodShare < 1 && N > 1)
  MeshoptSimplifier.ready.then(() => {
    const [lod] = MeshoptSimplifier.simplify(faces, reference, 3, 3 * Math.floor((lodShare * faces.length) / 3), 0.01, ["LockBorder"]);
    playFaces = new THREE.BufferAttribute(lod, 1);
    status.play_triangles = lod.length / 3;
    detail();
    dirty = true;
  });
function setPlaying(on) {
  playing = on;
  detail();
  play.textContent = playing ? "pause" : "play";
  last = null;
  resize();  // fewer pixels while playing, all of them paused
  dirty = true;
}
play.addEventListener("click", () => setPlaying(!playing));
if (N < 2) document.getElementById("transport").style.display = "none";
document.getElementById("rate").textContent = data.fps > 0 ? `${data.fps} frames/s` : "";
const modeButton = document.getElementById("mode");
modeButton.style.display = Object.keys(modes).length > 1 ? "" : "none";
modeButton.addEventListener("click", () => { mode = mode === "error" ? "displacement" : "error"; show(frame); drawBar(); });
const pointsButton = document.getElementById("points");
pointsButton.style.display = pMesh ? "" : "none";
pointsButton.addEventListener("click", () => { pMesh.visible = !pMesh.visible; dirty = true; });
controls.addEventListener("change", () => { dirty = true; });

// ---- the loop, and what a test reads: #status holds the page's state as JSON --------------
// `stepped` frames were shown by playing, over `played_ms` of the page's clock; `skipped` of them
// were passed over undrawn, to keep the video's time. `drawn` counts the times the view was
// drawn: only when something changed (a frame, the camera, the colours, the window).
// `update_ms` and `render_ms` are running means of the time the page spends on a frame's change
// and on handing it to WebGL (the drawing itself runs in the browser's GPU process).
const status = { frames: N, fps: data.fps, frame: 0, drawn: 0, drawn_per_second: 0, playing, stepped: 0, skipped: 0, played_ms: 0,
                 mode, bar_top_mm: 0, nonblank: false, pixel_ratio: 1, triangles: faces.length / 3, play_triangles: faces.length / 3,
                 partial: 0, update_ms: 0, render_ms: 0 };
let last = null, previous = 0, drawnAt = [];
const mean9 = (m, x) => +(0.9 * m + 0.1 * x).toFixed(3);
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
// The part of the canvas, in CSS pixels, where the given panels can be: their boxes' corners
// as the camera sees them, or null when some corner is behind the camera.
const corner = new THREE.Vector3();
function screenRect(list) {
  const w = view.clientWidth, h = view.clientHeight;
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const [mesh, b] of list)
    for (let i = 0; i < 8; ++i) {
      corner.set(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z).add(mesh.position);
      corner.project(camera);
      if (corner.z < -1 || corner.z > 1) return null;
      x0 = Math.min(x0, corner.x), x1 = Math.max(x1, corner.x), y0 = Math.min(y0, corner.y), y1 = Math.max(y1, corner.y);
    }
  // NDC to pixels (from the bottom, as WebGL's scissor counts), with a margin for rounding.
  const r = { x: Math.floor(((x0 + 1) / 2) * w) - 2, y: Math.floor(((y0 + 1) / 2) * h) - 2 };
  r.w = Math.ceil(((x1 + 1) / 2) * w) + 2 - r.x, r.h = Math.ceil(((y1 + 1) / 2) * h) + 2 - r.y;
  return r;
}
const overlap = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
// Draws the view: all of it, or, when only a frame changed, the moving panels' part of the
// canvas (cleared and drawn again, the rest kept), with F only where it reaches into that part.
function draw() {
  sunDirection.copy(camera.position).add(new THREE.Vector3(0, size.y, 0)).normalize();
  if (!sunDirection.equals(lit)) {  // the camera moved: light every mesh again
    lit.copy(sunDirection);
    for (const m of [fMesh, rMesh, tMesh]) if (m) light(m);
    dirty = true;
  }
  const part = dirty ? null : screenRect(moving);
  if (part) {
    const f = screenRect(still);
    fMesh.visible = !f || overlap(f, part);
    renderer.setScissor(part.x, part.y, part.w, part.h);
    renderer.setScissorTest(true);
  }
  renderer.render(scene, camera);
  renderer.setScissorTest(false);
  fMesh.visible = true;
  status.partial += part ? 1 : 0;
  dirty = changed = false;
}
function loop(now) {
  if (playing && data.fps > 0) {
    if (last === null) last = now;
    else status.played_ms += now - previous;
    const step = Math.floor(((now - last) / 1000) * data.fps);
    if (step > 0) {
      last += (step * 1000) / data.fps;
      status.stepped += step;
      status.skipped += step - 1;
      const t = performance.now();
      show((frame + step) % N);
      status.update_ms = mean9(status.update_ms, performance.now() - t);
    }
  }
  if (dirty || changed) {
    const t = performance.now();
    draw();
    status.render_ms = mean9(status.render_ms, performance.now() - t);
    status.drawn += 1;
    drawnAt.push(now);
    if (status.drawn <= 2 || status.drawn % (status.nonblank ? 300 : 30) === 0) status.nonblank = nonblank();
  }
  while (drawnAt.length && now - drawnAt[0] > 1000) drawnAt.shift();
  Object.assign(status, { frame, drawn_per_second: drawnAt.length, playing, pixel_ratio: renderer.getPixelRatio(), mode, bar_top_mm: modes[mode].top });
  document.getElementById("status").textContent = JSON.stringify(status);
  previous = now;
  requestAnimationFrame(loop);
}
// The address may ask for a frame and a pause: page.html#frame=20&pause (as the README's pictures do).
const ask = new URLSearchParams(location.hash.slice(1));
setPlaying(playing && !ask.has("pause"));
show(Math.min(N - 1, Math.max(0, Number(ask.get("frame")) || 0)));
// page.html#bench=60: how fast frames can be shown here, each updated, drawn and finished (a
// one-pixel read waits for the GPU, or the software renderer); in status.bench_frames_per_second.
if (ask.has("bench"))  // once the fewer triangles for playing are made
  MeshoptSimplifier.ready.then(() => setTimeout(() => {
    const n = Number(ask.get("bench")) || 60, gl = renderer.getContext(), px = new Uint8Array(4);
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) {
      show((frame + 1) % N);
      draw();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    }
    status.bench_frames_per_second = (1000 * n) / (performance.now() - t0);
    document.getElementById("status").textContent = JSON.stringify(status);
  }, 50));
requestAnimationFrame(loop);
