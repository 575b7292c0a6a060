#!/usr/bin/env node
// Opens a firefleet recording (--mcap FILE) or a live bridge (--ws URL) in Foxglove Studio 1.48
// (@foxglove/studio-base, installed at set-up time) in headless Chromium, as a user would, and
// prints one JSON report: the topics Studio lists, the text of its Problems tab, and what the 3D
// panel drew, counted from a screenshot (pixels of the forest's healthy, burning and burnt cells
// and of the UAVs' blue). The page is tests/npm/viewer/index.html, served with the recording from
// 127.0.0.1 (Range requests, as Studio's remote-file reader needs); Chromium is driven over the
// DevTools protocol (the ws package). Exits 77 when chromium is not installed, 1 with one line on
// stderr on any other failure. Usage: viewer_check.js (--mcap FILE [--at-end] | --ws URL)
// --topics N --out SHOT.png [--seconds S]  (waits up to S seconds, 60, for N topics; --at-end
// opens the recording at its last message, read from its summary, instead of its start).
"use strict";
const { spawn, execFileSync } = require("child_process");
const fs = require("fs");
const http = require("http");
const path = require("path");
const zlib = require("zlib");
const WebSocket = require("ws");

function fail(message) {
  process.stderr.write(`viewer_check: ${message}\n`);
  process.exit(1);
}
const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : fallback;
};
const mcap = arg("--mcap");
const wsUrl = arg("--ws");
const out = arg("--out");
const wantTopics = Number(arg("--topics", "0"));
const seconds = Number(arg("--seconds", "60"));
if ((!mcap) === (!wsUrl) || !out || !(wantTopics > 0)) fail("usage: viewer_check.js (--mcap FILE | --ws URL) --topics N --out SHOT.png");
let chromium = null;
for (const c of ["chromium", "chromium-browser"]) {
  try {
    execFileSync("sh", ["-c", `command -v ${c}`], { stdio: "ignore" });
    chromium = c;
    break;
  } catch {}
}
if (!chromium) {
  process.stderr.write("viewer_check: chromium is not installed (deploy/install-deps.sh)\n");
  process.exit(77);
}
const modules = (process.env.NODE_PATH ?? "").split(":").find((d) => fs.existsSync(path.join(d, "@foxglove/studio-base")));
if (!modules) fail("@foxglove/studio-base is not installed (deploy/npm-checks.sh)");

// The page, React 17 and Studio's bundle, and the recording, from 127.0.0.1 on a free port.
const files = {
  "/": path.join(__dirname, "viewer/index.html"),
  "/react.js": path.join(modules, "react/umd/react.production.min.js"),
  "/react-dom.js": path.join(modules, "react-dom/umd/react-dom.production.min.js"),
  "/run.mcap": mcap,
};
const studio = path.join(modules, "@foxglove/studio-base");
const types = { ".html": "text/html", ".js": "application/javascript", ".wasm": "application/wasm", ".png": "image/png" };
const server = http.createServer((req, res) => {
  const u = new URL(req.url, "http://127.0.0.1");
  let file = files[u.pathname];
  if (!file && /^\/(studio\/)?assets\/[\w.-]+$/.test(u.pathname)) file = path.join(studio, "assets", path.basename(u.pathname));
  if (!file || !fs.existsSync(file)) {
    res.writeHead(404);
    res.end();
    return;
  }
  const size = fs.statSync(file).size;
  const head = { "Content-Type": types[path.extname(file)] ?? "application/octet-stream", "Accept-Ranges": "bytes" };
  const m = /^bytes=(\d+)-(\d*)$/.exec(req.headers.range ?? "");
  if (m && Number(m[1]) < size) {
    const start = Number(m[1]);
    const end = m[2] ? Math.min(Number(m[2]), size - 1) : size - 1;
    res.writeHead(206, { ...head, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
    fs.createReadStream(file, { start, end }).pipe(res);
  } else {
    res.writeHead(200, { ...head, "Content-Length": size });
    fs.createReadStream(file).pipe(res);
  }
});

// An 8-bit RGB or RGBA, non-interlaced PNG (what Chromium's screenshots are) as RGBA pixels.
function decodePng(buf) {
  let pos = 8;
  let width = 0, height = 0, channels = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos);
    const type = buf.toString("ascii", pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === "IHDR") {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0 || (data[9] !== 2 && data[9] !== 6)) fail("unexpected PNG format");
      channels = data[9] === 6 ? 4 : 3;
    } else if (type === "IDAT") {
      idat.push(data);
    }
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const px = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? line[i - channels] : 0, b = prev[i], c = i >= channels ? prev[i - channels] : 0;
      const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
      const pred = [0, a, b, (a + b) >> 1, pa <= pb && pa <= pc ? a : pb <= pc ? b : c][f];
      line[i] = (line[i] + pred) & 255;
    }
    for (let x = 0; x < width; x++) {
      for (let k = 0; k < 4; k++) px[(y * width + x) * 4 + k] = k < channels ? line[x * channels + k] : 255;
    }
    prev = line;
  }
  return { width, height, px };
}

// The time of the recording's last message (its Statistics record), as Studio's ?time= wants it.
async function endTime(file) {
  const { McapIndexedReader } = require("@mcap/core");
  const fzstd = require("fzstd");
  const bytes = new Uint8Array(fs.readFileSync(file));
  const reader = await McapIndexedReader.Initialize({
    readable: { size: async () => BigInt(bytes.length), read: async (o, n) => bytes.subarray(Number(o), Number(o + n)) },
    decompressHandlers: { zstd: (b, n) => fzstd.decompress(b, new Uint8Array(Number(n))) },
  });
  const ns = reader.statistics.messageEndTime;
  const sec = ns / 1000000000n;
  return `${new Date(Number(sec) * 1000).toISOString().slice(0, 19)}.${String(ns % 1000000000n).padStart(9, "0")}Z`;
}

async function main() {
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  const port = server.address().port;
  const at = mcap && process.argv.includes("--at-end") ? `&time=${encodeURIComponent(await endTime(mcap))}` : "";
  const source = mcap
    ? `ds=remote-file&ds.url=${encodeURIComponent(`http://127.0.0.1:${port}/run.mcap`)}${at}`
    : `ds=foxglove-websocket&ds.url=${encodeURIComponent(wsUrl)}`;
  const profile = fs.mkdtempSync("/tmp/firefleet_chromium.");
  const browser = spawn(chromium, ["--headless=new", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader", "--window-size=1400,900", "--remote-debugging-port=0",
    `--user-data-dir=${profile}`, "about:blank"], { stdio: ["ignore", "ignore", "pipe"] });
  process.on("exit", () => {
    browser.kill("SIGKILL");
    try {
      fs.rmSync(profile, { recursive: true, force: true, maxRetries: 5 });
    } catch {
      // Chromium may still be writing its profile as it dies; /tmp is cleaned anyway.
    }
  });
  // Chromium prints the DevTools address on stderr.
  const devtools = await new Promise((ok, no) => {
    let text = "";
    browser.stderr.on("data", (d) => {
      text += d;
      const m = /DevTools listening on (ws:\/\/\S+)/.exec(text);
      if (m) ok(m[1]);
    });
    browser.on("exit", (code) => no(new Error(`chromium exited with ${code}: ${text.slice(-300)}`)));
    setTimeout(() => no(new Error("chromium did not start within 30 s")), 30000);
  });
  const ws = new WebSocket(devtools, { perMessageDeflate: false });
  await new Promise((ok, no) => { ws.on("open", ok); ws.on("error", no); });
  let next = 0;
  const pending = new Map();
  ws.on("message", (m) => {
    const j = JSON.parse(m);
    if (j.id && pending.has(j.id)) {
      pending.get(j.id)(j);
      pending.delete(j.id);
    }
  });
  const call = (method, params = {}, sessionId) => new Promise((ok) => {
    const id = ++next;
    pending.set(id, ok);
    ws.send(JSON.stringify({ id, method, params, sessionId }));
  });
  const { result: target } = await call("Target.createTarget", { url: "about:blank" });
  const { result: session } = await call("Target.attachToTarget", { targetId: target.targetId, flatten: true });
  const s = session.sessionId;
  const evaluate = async (expression) =>
    (await call("Runtime.evaluate", { expression, returnByValue: true }, s)).result?.result?.value;
  await call("Page.navigate", { url: `http://127.0.0.1:${port}/?${source}` }, s);

  // The Topics tab: each topic is its name then its schema name; wait for all of them.
  const readTopics = `(() => {
    const lines = document.body.innerText.split("\\n");
    const topics = [];
    for (let i = 0; i + 1 < lines.length; i++) {
      if (/^firefleet\\/[\\w/]+$/.test(lines[i])) topics.push({ topic: lines[i], schema: lines[i + 1] });
    }
    return topics;
  })()`;
  const deadline = Date.now() + seconds * 1000;
  let topics = [];
  while (Date.now() < deadline) {
    await new Promise((r) => setTimeout(r, 1000));
    topics = (await evaluate(readTopics)) ?? [];
    if (topics.length >= wantTopics) break;
  }
  // Let the 3D panel draw what it has, then read the Problems tab.
  await new Promise((r) => setTimeout(r, 3000));
  await evaluate(`[...document.querySelectorAll("button,[role=tab]")].find((b) => b.innerText.trim() === "Problems")?.click()`);
  await new Promise((r) => setTimeout(r, 1000));
  const problems = await evaluate(`(() => {
    const t = document.body.innerText;
    const at = t.indexOf("Problems\\n");
    return at < 0 ? null : t.slice(at + 9, at + 2009).split("\\n3D\\n")[0].trim();
  })()`);
  const shot = await call("Page.captureScreenshot", { format: "png" }, s);
  const png = Buffer.from(shot.result.data, "base64");
  fs.writeFileSync(out, png);

  // What the 3D panel drew: its area is right of the sidebar (x > 430) above the playback bar.
  const { width, height, px } = decodePng(png);
  const near = (i, rgb) => Math.abs(px[i] - rgb[0]) <= 6 && Math.abs(px[i + 1] - rgb[1]) <= 6 && Math.abs(px[i + 2] - rgb[2]) <= 6;
  const counts = { healthy: 0, on_fire: 0, burnt: 0, uav: 0 };
  for (let y = 40; y < height - 120; y++) {
    for (let x = 430; x < width; x++) {
      const i = (y * width + x) * 4;
      if (near(i, [46, 139, 58])) counts.healthy++;
      else if (near(i, [240, 80, 20])) counts.on_fire++;
      else if (near(i, [60, 52, 48])) counts.burnt++;
      // The UAVs' spheres are lit, so any strong blue: the colour (0.15, 0.45, 1.0), shaded.
      else if (px[i + 2] > 150 && px[i + 2] > px[i] * 2.2 && px[i + 2] > px[i + 1] * 1.2) counts.uav++;
    }
  }
  process.stdout.write(JSON.stringify({ topics, problems, pixels: counts, screenshot: out }, null, 1) + "\n");
  ws.close();
  server.close();
  browser.kill();
  await new Promise((r) => { browser.on("exit", r); setTimeout(r, 5000); });
  process.exit(0);
}

main().catch((e) => fail(e.message ?? String(e)));
