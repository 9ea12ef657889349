// Shared by the browser test and the README screenshot: `lumen serve` on a copy of the shipped
// scenes, and Debian's chromium driven headless by playwright-core (no browser download).
import { spawn } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
export const CHROMIUM = process.env.LUMEN_CHROMIUM || "/usr/bin/chromium";
// Flags for a closed network: without the background-networking ones chromium keeps trying
// Google's hosts. playwright adds --headless itself. WebGL2 (the 3D view) runs on ANGLE over
// SwiftShader, the CPU renderer chromium ships: with --disable-gpu chromium would fall back to
// it only implicitly, which newer versions refuse unless it is asked for by name.
const FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
  "--disable-sync", "--no-first-run", "--disable-quic", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"];

/** This process's test results: `test` runs one, `fail` records a failed setup, `report`
 * prints `N passed, M failed` and sets the exit code. */
const results = [];
export async function test(name, fn) {
  const t0 = Date.now();
  try { await fn(); results.push([name, null]); console.log(`ok   ${name} (${Date.now() - t0} ms)`); }
  catch (e) { fail(name, e); }
}
export function fail(name, e) {
  results.push([name, e]);
  console.log(`FAIL ${name}\n${e.stack ?? e}`);
}
export function report() {
  const failed = results.filter(([, e]) => e).length;
  console.log(`${results.length - failed} passed, ${failed} failed`);
  process.exitCode = failed ? 1 : 0;
}

/** Every leaf of a probe JSON as [path, value], paths as the panel's `data-field`s. */
export function leaves(obj, prefix = "", out = []) {
  for (const [k, v] of Object.entries(obj)) {
    const p = prefix ? `${prefix}.${k}` : k;
    const leaf = v === null || typeof v !== "object" || (Array.isArray(v) && v.every((x) => typeof x !== "object"));
    if (leaf) out.push([p, v]); else leaves(v, p, out);
  }
  return out;
}

/** Is chromium here? Under CI=true its absence is an error, never a silent skip. */
export function haveChromium() {
  if (fs.existsSync(CHROMIUM)) return true;
  if (process.env.CI === "true") throw new Error(`${CHROMIUM} is missing (apt-get install chromium)`);
  return false;
}

/** A temp dir with a copy of scenes/ (the meshes included), removed by `cleanup`. */
export function copyScenes() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), "lumen-browser-"));
  fs.cpSync(path.join(ROOT, "scenes"), path.join(dir, "scenes"), { recursive: true });
  return dir;
}

/** Starts `lumen serve SCENE --port 0 ...args`; resolves with { url, proc } once it prints its URL. */
export function startServe(scene, args = []) {
  const bin = process.env.LUMEN_BIN || path.join(ROOT, "target/debug/lumen");
  const proc = spawn(bin, ["serve", scene, "--port", "0", ...args], { stdio: ["ignore", "pipe", "pipe"] });
  let out = "";
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => { proc.kill(); reject(new Error(`no URL from lumen serve in 60 s:\n${out}`)); }, 60000);
    const read = (chunk) => {
      out += chunk;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) { clearTimeout(timer); resolve({ url: m[0], proc, log: () => out }); }
    };
    proc.stdout.on("data", read);
    proc.stderr.on("data", read);
    proc.on("exit", (code) => { clearTimeout(timer); reject(new Error(`lumen serve exited (${code}):\n${out}`)); });
  });
}

/** Headless chromium with a fresh profile; resolves with { context, page, close }. */
export async function startBrowser(viewport = { width: 1400, height: 900 }) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "lumen-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, args: FLAGS, viewport,
  });
  const page = context.pages()[0] ?? await context.newPage();
  const close = async () => { await context.close(); fs.rmSync(profile, { recursive: true, force: true }); };
  return { context, page, close };
}

/** Waits until the page shows a full image of at least generation `g`. */
export async function waitGeneration(page, g, timeout = 30000) {
  await page.waitForFunction((g) => Number(document.getElementById("generation").dataset.generation) >= g, g, { timeout });
  return Number(await page.getAttribute("#generation", "data-generation"));
}

/** Where to put the mouse for image pixel (x, y): chromium hands pages whole CSS pixels, so
 * take the first whole coordinate inside the pixel's square (one exists when the image is
 * shown at 1:1 or larger). */
async function clientPoint(page, x, y) {
  const box = await page.locator("#image").boundingBox();
  const [w, h] = await page.evaluate(() => [View.canvas.width, View.canvas.height]);
  return [Math.ceil(box.x + x * box.width / w), Math.ceil(box.y + y * box.height / h)];
}

/** Clicks image pixel (x, y). */
export async function clickPixel(page, x, y) {
  await page.mouse.click(...await clientPoint(page, x, y));
}

/** Moves the mouse over image pixel (x, y). */
export async function hoverPixel(page, x, y) {
  await page.mouse.move(...await clientPoint(page, x, y));
}

/** Waits until `GET url` as JSON satisfies `ok(json)`; resolves with that JSON. */
export async function poll(url, ok, timeout = 30000) {
  const t0 = Date.now();
  for (;;) {
    const v = await get(url);
    if (ok(v)) return v;
    if (Date.now() - t0 > timeout) throw new Error(`${url}: not as expected after ${timeout} ms: ${JSON.stringify(v).slice(0, 400)}`);
    await new Promise((r) => setTimeout(r, 100));
  }
}

/** `GET url` as JSON (or raw with `raw`). */
export async function get(url, raw = false) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status} ${await r.text()}`);
  return raw ? r : r.json();
}
