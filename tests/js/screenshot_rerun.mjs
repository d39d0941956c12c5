// Opens the Rerun web viewer in headless Chromium, waits until the 3D view shows the arm, and
// saves a screenshot (run by crates/singular/tests/view_browser.rs).
//
// usage: node screenshot_rerun.mjs VIEWER_URL OUT.png [TIMEOUT_S] [ARM_COLOUR] [MIN_ARM] [MIN_SINGULAR] [MIN_WARM]
//
// Waits until the 3D view has at least MIN_ARM arm pixels (default 2000) and MIN_WARM warm
// pixels (default 0), and the σ_min plot at least MIN_SINGULAR singular-region pixels (default
// 50), or TIMEOUT_S (default 180) has passed. Prints one JSON line: {"arm_pixels",
// "warm_pixels", "singular_pixels", "width", "height", "waited_s"}:
// - arm_pixels: pixels in the 3D view (the left 3/5, below the top bar, above the log) with the
//   arm's colour as the software rasterizer shades it. ARM_COLOUR `orange` (default): the warm
//   tint of the shipped arms' orange URDF material; `steel`: the light steel blue of embedded
//   meshes whose URDF gives no colour (the published arms), which the warm table and the neutral
//   background and grid do not have;
// - warm_pixels: pixels in the 3D view of the `orange` class (the shipped arms, or the table of
//   the obstacle scenarios);
// - singular_pixels: pixels in the σ_min plot (the top-right cell) of the red singular-region
//   overlay (230, 40, 40).
import { hsv, launchChromium } from "./browser.mjs";
import { PNG } from "pngjs";
import { writeFile } from "node:fs/promises";

const [url, out, timeoutArg, armArg, minArmArg, minSingularArg, minWarmArg] = process.argv.slice(2);
const timeoutS = Number(timeoutArg ?? 180);
const armColour = armArg ?? "orange";
const minArm = Number(minArmArg ?? 2000);
const minSingular = Number(minSingularArg ?? 50);
const minWarm = Number(minWarmArg ?? 0);
const W = 1600;
const H = 1000;


/** Whether an 8-bit colour is the arm's, for the colour classes above. */
function isArm(colour, r, g, b) {
  const [h, s, v] = hsv(r, g, b);
  if (colour === "steel") return h >= 200 && h <= 235 && s >= 0.12 && s < 0.6 && v > 0.2 && v < 0.97;
  // The arm's orange links, as the software rasterizer shades them: a warm tint (red clearly
  // above blue), neither white background nor the saturated axis triad.
  return r - b >= 15 && r > 120 && r < 245 && s < 0.45;
}

export function count(png, colour = "orange") {
  const { width, height, data } = png;
  let arm = 0;
  let warm = 0;
  let singular = 0;
  const armBox = [0, Math.round(0.05 * height), Math.round(0.58 * width), Math.round(0.7 * height)];
  // The σ_min plot (it has no legend, so no red legend dot can count).
  const sigmaBox = [Math.round(0.62 * width), Math.round(0.06 * height), Math.round(0.8 * width), Math.round(0.32 * height)];
  const inside = (x, y, [x0, y0, x1, y1]) => x >= x0 && x < x1 && y >= y0 && y < y1;
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const i = 4 * (y * width + x);
      const [r, g, b] = [data[i], data[i + 1], data[i + 2]];
      if (inside(x, y, armBox)) {
        if (isArm(colour, r, g, b)) arm += 1;
        if (isArm("orange", r, g, b)) warm += 1;
      }
      if (inside(x, y, sigmaBox) && Math.abs(r - 230) < 30 && g < 80 && b < 80) singular += 1;
    }
  }
  return { arm_pixels: arm, warm_pixels: warm, singular_pixels: singular, width, height };
}

const browser = await launchChromium(W, H);
const started = Date.now();
let result = null;
let shot = null;
try {
  const page = browser.pages()[0] ?? (await browser.newPage());
  await page.goto(url, { waitUntil: "load", timeout: 120_000 });
  // Straight through the DevTools protocol: playwright's screenshot waits for web fonts, which
  // a busy wasm page under software rendering can keep pending for minutes.
  const cdp = await browser.newCDPSession(page);
  const capture = async () =>
    Buffer.from((await cdp.send("Page.captureScreenshot", { format: "png" })).data, "base64");
  // The wasm viewer loads, then streams the recording: poll until the arm is drawn.
  while ((Date.now() - started) / 1000 < timeoutS) {
    await page.waitForTimeout(5000);
    shot = await capture();
    result = count(PNG.sync.read(shot), armColour);
    // Done when the arm is drawn and the recording has streamed in far enough to show the
    // singular region (the viewer ingests a few MB slowly under software rendering).
    if (result.arm_pixels >= minArm && result.warm_pixels >= minWarm && result.singular_pixels >= minSingular) {
      // Let the plots and the time cursor settle, then take the final picture.
      await page.waitForTimeout(10000);
      shot = await capture();
      result = count(PNG.sync.read(shot), armColour);
      break;
    }
  }
} finally {
  await browser.close();
}
if (shot) await writeFile(out, shot);
console.log(JSON.stringify({ ...result, waited_s: (Date.now() - started) / 1000 }));
