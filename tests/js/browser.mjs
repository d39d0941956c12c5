// What the two viewer screenshot scripts share: headless Debian Chromium with software rendering,
// and the colour helper their pixel checks use.
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

/** Hue (degrees), saturation and value (0..1) of an 8-bit RGB colour. */
export function hsv(r, g, b) {
  const max = Math.max(r, g, b);
  const min = Math.min(r, g, b);
  const d = max - min;
  let h = 0;
  if (d > 0) {
    if (max === r) h = 60 * (((g - b) / d) % 6);
    else if (max === g) h = 60 * ((b - r) / d + 2);
    else h = 60 * ((r - g) / d + 4);
  }
  return [(h + 360) % 360, max === 0 ? 0 : d / max, max / 255];
}

/** Headless Chromium (`$CHROMIUM` or /usr/bin/chromium) with a fresh profile every run
 * (playwright passes it as --user-data-dir), WebGL through SwiftShader. The profile (about
 * 50 MB) is removed, best effort, when the context closes and again when the process exits. */
export async function launchChromium(width, height) {
  const profile = mkdtempSync(join(tmpdir(), "singular-chromium-"));
  // Best effort: Chromium's helper processes (the crash handler among them) can still be
  // writing into the profile when the context reports "close", so a removal that races them
  // (ENOTEMPTY) is retried, and a profile that still cannot go is left behind rather than
  // failing the screenshot that already succeeded. The exit hook tries once more.
  const removeProfile = () => {
    try {
      rmSync(profile, { recursive: true, force: true, maxRetries: 20, retryDelay: 50 });
    } catch (err) {
      process.stderr.write(`note: could not remove ${profile}: ${err.code ?? err}\n`);
    }
  };
  process.on("exit", removeProfile);
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    viewport: { width, height },
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader",
      "--ignore-gpu-blocklist",
    ],
  });
  context.on("close", removeProfile);
  return context;
}
