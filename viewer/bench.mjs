// How fast a `mimic view` page draws while it plays, in headless Chromium, in real time (not the
// tests' virtual time): opens the page, waits for its first frames, then counts the frames drawn
// (status.drawn) and shown (status.stepped) over a few seconds of the page's clock.
//   node --experimental-websocket viewer/bench.mjs PAGE.html [seconds=5] [width=1000] [height=700] [hash]
// Prints one JSON line: drawn_per_second, stepped_per_second, the page's own timings; and
// wall_seconds, stepped: the same interval on this script's clock, which the page does not keep
// (each read timed at the middle of its round trip), and the frames the counter moved over it.
// Exits 3 when this node has no WebSocket (older than 21 without --experimental-websocket).
import { spawn } from "node:child_process";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";

const [page, seconds = "5", width = "1000", height = "700", hash = ""] = process.argv.slice(2);
if (!page) {
  console.error("usage: node --experimental-websocket viewer/bench.mjs PAGE.html [seconds] [width] [height] [hash]");
  process.exit(2);
}
if (typeof WebSocket === "undefined") {
  console.error("bench: this node has no WebSocket (node 21 or later, or 20 with --experimental-websocket)");
  process.exit(3);
}
const profile = mkdtempSync(join(tmpdir(), "mimic-bench-"));
const port = 9300 + Math.floor(Math.random() * 600);
const url = "file://" + resolve(page) + (hash ? "#" + hash : "");
const chromium = spawn("chromium", ["--headless", "--no-sandbox", "--disable-gpu", `--window-size=${width},${height}`,
                                    "--host-resolver-rules=MAP * ~NOTFOUND", `--remote-debugging-port=${port}`,
                                    `--user-data-dir=${profile}`, url], { stdio: "ignore" });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
let result = 1;
try {
  let target = null;
  for (let i = 0; i < 200 && !target; ++i) {
    await sleep(100);
    try {
      const list = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
      target = list.find((t) => t.type === "page");
    } catch {}
  }
  if (!target) throw new Error("chromium did not start");
  const ws = new WebSocket(target.webSocketDebuggerUrl);
  await new Promise((ok, fail) => { ws.onopen = ok; ws.onerror = fail; });
  let id = 0;
  const waiting = new Map();
  const traced = [];
  let traceDone = null;
  ws.onmessage = (m) => {
    const msg = JSON.parse(m.data);
    if (msg.method === "Tracing.dataCollected") traced.push(...msg.params.value);
    if (msg.method === "Tracing.tracingComplete" && traceDone) traceDone();
    if (waiting.has(msg.id)) waiting.get(msg.id)(msg), waiting.delete(msg.id);
  };
  const evaluate = (expression) => new Promise((ok) => {
    waiting.set(++id, (msg) => ok(msg.result?.result?.value));
    ws.send(JSON.stringify({ id, method: "Runtime.evaluate", params: { expression, returnByValue: true } }));
  });
  const page = () => evaluate(`(() => { const s = document.getElementById("status"); const j = s && s.textContent ? JSON.parse(s.textContent) : null;
                                         return j && Object.assign(j, { now: performance.now() }); })()`);
  // The page's status, with `wall`: when it was read on this script's clock, in ms.
  const read = async () => {
    const before = performance.now();
    const s = await page();
    return s && Object.assign(s, { wall: (before + performance.now()) / 2 });
  };
  let s0 = null;
  for (let i = 0; i < 1200 && !(s0 && s0.drawn >= 5); ++i) await sleep(100), (s0 = await read());
  if (!s0) throw new Error("the page shows no status");
  if (process.env.BENCH_EVAL) console.log(await evaluate(process.env.BENCH_EVAL)), await sleep(1000), (s0 = await read());
  const send = (method, params = {}) => new Promise((ok) => { waiting.set(++id, ok); ws.send(JSON.stringify({ id, method, params })); });
  if (process.env.BENCH_TRACE)
    await send("Tracing.start", { categories: "devtools.timeline,disabled-by-default-devtools.timeline,gpu,viz,cc,blink,v8", transferMode: "ReportEvents" });
  await sleep(1000 * Number(seconds));
  const s1 = await read();
  if (process.env.BENCH_TRACE) {
    const done = new Promise((ok) => (traceDone = ok));
    await send("Tracing.end");
    await done;
    (await import("node:fs")).writeFileSync(process.env.BENCH_TRACE, JSON.stringify({ traceEvents: traced }));
  }
  const dt = (s1.now - s0.now) / 1000;
  const out = { seconds: +dt.toFixed(2), drawn_per_second: +((s1.drawn - s0.drawn) / dt).toFixed(1),
                stepped_per_second: +((s1.stepped - s0.stepped) / dt).toFixed(1), fps: s1.fps, window: `${width}x${height}`,
                wall_seconds: +((s1.wall - s0.wall) / 1000).toFixed(3), stepped: s1.stepped - s0.stepped };
  for (const k of ["frames", "playing", "nonblank", "bar_top_mm"]) if (k in s1) out[k] = s1[k];
  for (const k of ["pixel_ratio", "play_triangles", "partial", "drawn", "skipped", "update_ms", "render_ms", "bench_frames_per_second"]) if (k in s1) out[k] = s1[k];
  console.log(JSON.stringify(out));
  ws.close();
  result = 0;
} catch (e) {
  console.error("bench: " + e.message);
} finally {
  const gone = new Promise((ok) => chromium.once("exit", ok));
  chromium.kill();
  await Promise.race([gone, sleep(3000)]);
  try { rmSync(profile, { recursive: true, force: true }); } catch {}
}
process.exit(result);
