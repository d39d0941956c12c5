// Opens a recording in a built Foxglove-Studio-family web app (Lichtblick, the open-source
// continuation of Foxglove Studio) with the shipped layout, in headless Chromium, waits until the
// 3D panel shows the arm, and saves a screenshot (docs/images/foxglove_view.png).
//
// usage: node screenshot_foxglove.mjs WEB_DIR RUN.mcap LAYOUT.json OUT.png [TIMEOUT_S] [SEEK_S]
//
// SEEK_S, when given, opens the player at that sim time (seconds; the recording's stamps are sim
// time from 0, so 1.0 is 1970-01-01T00:00:01Z).
// WEB_DIR is the app's built web bundle (for Lichtblick: `yarn web:build:dev` leaves it in
// `web/.webpack`). This script does not build the app. It serves WEB_DIR and the recording on
// localhost (with HTTP range requests, which the app's remote-file source needs), puts the layout
// in the app's default-layout slot of index.html, and opens
// `?ds=remote-file&ds.url=<the recording>`.
//
// Prints one JSON line: {"arm_pixels", "plot_pixels", "width", "height", "waited_s"}:
// - arm_pixels: orange_pixels + mesh_pixels in the 3D panel (the left half): orange pixels (the
//   arm's URDF material; with the URDF layer hidden the same view gives about 0) and steel-blue
//   pixels (the embedded /robot_meshes/visual models of a mesh arm; about 0 for a recording made
//   with --mesh-embedding none);
// - plot_pixels: coloured (non-grey) pixels in the right half, where the layout's plots are.
import { hsv, launchChromium } from "./browser.mjs";
import { PNG } from "pngjs";
import { createServer } from "node:http";
import { readFileSync, statSync, createReadStream, existsSync } from "node:fs";
import { writeFile } from "node:fs/promises";
import { join, extname, resolve } from "node:path";

const [webDir, mcapPath, layoutPath, out, timeoutArg, seekArg] = process.argv.slice(2);
if (!webDir || !mcapPath || !layoutPath || !out) {
  console.error("usage: node screenshot_foxglove.mjs WEB_DIR RUN.mcap LAYOUT.json OUT.png [TIMEOUT_S]");
  process.exit(2);
}
const timeoutS = Number(timeoutArg ?? 240);
const W = 1600;
const H = 1000;
const PLACEHOLDER = "/*LICHTBLICK_SUITE_DEFAULT_LAYOUT_PLACEHOLDER*/";

const indexHtml = readFileSync(join(webDir, "index.html"), "utf8");
if (!indexHtml.includes(PLACEHOLDER)) {
  console.error(`${webDir}/index.html has no default-layout slot (${PLACEHOLDER}); not a Lichtblick web build?`);
  process.exit(2);
}
const layout = JSON.parse(readFileSync(layoutPath, "utf8"));
const page = indexHtml.replace(PLACEHOLDER, JSON.stringify(layout));

const TYPES = {
  ".html": "text/html",
  ".js": "text/javascript",
  ".wasm": "application/wasm",
  ".png": "image/png",
  ".ico": "image/x-icon",
  ".json": "application/json",
  ".css": "text/css",
  ".svg": "image/svg+xml",
};

function serveFile(req, res, path, type) {
  const size = statSync(path).size;
  const headers = {
    "Content-Type": type,
    "Accept-Ranges": "bytes",
    "Access-Control-Allow-Origin": "*",
    "Access-Control-Expose-Headers": "Content-Range, Content-Length, Accept-Ranges",
  };
  const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
  if (range) {
    const start = range[1] === "" ? size - Number(range[2]) : Number(range[1]);
    const end = range[1] === "" || range[2] === "" ? size - 1 : Math.min(Number(range[2]), size - 1);
    res.writeHead(206, { ...headers, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
    createReadStream(path, { start, end }).pipe(res);
  } else {
    res.writeHead(200, { ...headers, "Content-Length": size });
    if (req.method === "HEAD") res.end();
    else createReadStream(path).pipe(res);
  }
}

const root = resolve(webDir);
const server = createServer((req, res) => {
  const url = new URL(req.url, "http://localhost");
  if (url.pathname === "/" || url.pathname === "/index.html") {
    res.writeHead(200, { "Content-Type": "text/html" });
    res.end(page);
    return;
  }
  if (url.pathname === "/run.mcap") {
    serveFile(req, res, mcapPath, "application/octet-stream");
    return;
  }
  const path = resolve(join(root, decodeURIComponent(url.pathname)));
  if (!path.startsWith(root) || !existsSync(path) || !statSync(path).isFile()) {
    res.writeHead(404);
    res.end();
    return;
  }
  serveFile(req, res, path, TYPES[extname(path)] ?? "application/octet-stream");
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const port = server.address().port;
const base = `http://127.0.0.1:${port}`;


function count(png) {
  const { width, height, data } = png;
  let arm = 0;
  let orange = 0;
  let mesh = 0;
  let plot = 0;
  const top = Math.round(0.08 * height);
  for (let y = top; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const i = 4 * (y * width + x);
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      const [h, s, v] = hsv(r, g, b);
      if (x < width / 2) {
        // Orange (hue 15..45 degrees): the arm's links; the red, green and blue axis triads, the
        // blue grid and the yellow tf lines fall outside it.
        if (h >= 15 && h <= 45 && s > 0.45 && v > 0.4) {
          arm += 1;
          orange += 1;
        } else if (h >= 216 && h <= 235 && s > 0.12 && s < 0.6 && v > 0.25) {
          // Steel blue (hue 216..235): the recording's embedded /robot_meshes/visual SceneUpdate
          // models, drawn with color 0.55 0.62 0.78 (hue about 222 degrees, s about 0.3) and
          // shaded by the panel's lights. The grid (#248eff) stays at hue about 211 however its
          // anti-aliased lines blend into the background, and the blue axes have s 1.
          arm += 1;
          mesh += 1;
        }
      } else if (s > 0.35 && Math.max(r, g, b) > 80) {
        plot += 1;
      }
    }
  }
  return { arm_pixels: arm, orange_pixels: orange, mesh_pixels: mesh, plot_pixels: plot, width, height };
}

const browser = await launchChromium(W, H);
const tab = browser.pages()[0] ?? (await browser.newPage());
tab.on("pageerror", (e) => console.error(`page error: ${e.message}`));
if (process.env.SINGULAR_DEBUG_BROWSER) {
  tab.on("console", (m) => console.error(`console ${m.type()}: ${m.text()}`));
  tab.on("requestfailed", (r) => console.error(`request failed: ${r.url()} ${r.failure()?.errorText}`));
}
const started = Date.now();
let query = `ds=remote-file&ds.url=${encodeURIComponent(`${base}/run.mcap`)}`;
if (seekArg !== undefined) {
  const ns = Math.round(Number(seekArg) * 1e9);
  const secs = Math.floor(ns / 1e9);
  const frac = String(ns % 1e9).padStart(9, "0");
  const time = new Date(secs * 1000).toISOString().replace(/\.\d{3}Z$/, `.${frac}Z`);
  query += `&time=${encodeURIComponent(time)}`;
}
await tab.goto(`${base}/?${query}`);

let result = null;
let last = null;
while ((Date.now() - started) / 1000 < timeoutS) {
  await tab.waitForTimeout(5000);
  // Dismiss first-run dialogs if any are open.
  await tab.keyboard.press("Escape").catch(() => {});

  const shot = await tab.screenshot();
  last = shot;
  const c = count(PNG.sync.read(shot));
  if (c.arm_pixels > 2000 && c.plot_pixels > 500) {
    // Close the left (panel settings) sidebar, which the app opens on first start, so the panels
    // get the width ("[" toggles it); let the panels settle, then take the picture that is kept.
    await tab.mouse.click(0.25 * W, 0.9 * H);
    await tab.keyboard.press("[");
    await tab.waitForTimeout(12000);
    last = await tab.screenshot();
    result = count(PNG.sync.read(last));
    break;
  }
}
if (last) await writeFile(out, last);
const waited = (Date.now() - started) / 1000;
await browser.close();
server.close();
const final = result ?? (last ? count(PNG.sync.read(last)) : { arm_pixels: 0, plot_pixels: 0, width: 0, height: 0 });
console.log(JSON.stringify({ ...final, waited_s: waited }));
process.exit(result ? 0 : 1);
