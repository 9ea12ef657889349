// The README's picture of `lumen serve`: the showcase with a pinned pixel, its arrows and its
// panel, taken by headless chromium. Usage: node screenshot.mjs OUT.png (tools/readme-images.sh).
import fs from "node:fs";
import path from "node:path";
import * as h from "./harness.mjs";

const out = path.resolve(process.argv[2] ?? path.join(h.ROOT, "docs/images/serve.png"));
if (!h.haveChromium()) throw new Error(`${h.CHROMIUM} is needed for the screenshot`);
const dir = h.copyScenes();
const serve = await h.startServe(path.join(dir, "scenes/showcase.ron"));
const browser = await h.startBrowser({ width: 1280, height: 860 });
try {
  await browser.page.goto(`${serve.url}#pins=200,170&layer=beauty&exposure=0`);
  await h.waitGeneration(browser.page, 1);
  await browser.page.waitForSelector('.pin[data-pin="200,170"][data-generation]');
  await h.hoverPixel(browser.page, 200, 170);
  await browser.page.screenshot({ path: out });
  console.log(`wrote ${out} (${fs.statSync(out).size} bytes)`);
} finally {
  await browser.close();
  serve.proc.kill();
  fs.rmSync(dir, { recursive: true, force: true });
}
