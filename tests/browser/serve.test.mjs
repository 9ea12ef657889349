// End-to-end: `lumen serve` on a copy of the showcase, its page in headless chromium. Click a
// pixel and compare the panel with /api/probe; hover and compare with /api/layer; edit the
// scene file and see the page update without a reload; break it and see the error banner.
// Prints `N passed, M failed` and exits non-zero on a failure.
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import * as h from "./harness.mjs";
import { view3d } from "./view3d.mjs";
import { narrow } from "./narrow.mjs";

const PIXEL = [200, 170]; // on the red ball (material "red"), lit by the sun and the spot
const { test, leaves } = h;

/** The panel of the pin at (x, y): { path: value } read back from the page's data attributes. */
async function panelFields(page, [x, y]) {
  return page.$$eval(`.pin[data-pin="${x},${y}"] [data-field]`, (els) =>
    Object.fromEntries(els.map((e) => [e.dataset.field, JSON.parse(e.dataset.value)])));
}

function assertPanelIsProbe(fields, probe) {
  const want = leaves(probe).filter(([p]) => p !== "pixel"); // the pixel is the card's title
  for (const [p, v] of want) assert.deepEqual(fields[p], v, `panel field ${p}`);
  assert.deepEqual(Object.keys(fields).sort(), want.map(([p]) => p).sort(), "the panel shows exactly the probe's fields");
}

/** The byte a canvas shows for linear value v at 0 stops (as PNG output: round(255 clamp(v))). */
const byte = (v) => Math.round(255 * Math.min(Math.max(v, 0), 1));

async function layerPixel(url, name, [x, y]) {
  const r = await h.get(`${url}api/layer?name=${name}`, true);
  const w = Number(r.headers.get("X-Width"));
  const dv = new DataView(await r.arrayBuffer());
  return [0, 1, 2].map((c) => dv.getFloat32(((y * w + x) * 3 + c) * 4, true));
}

async function main() {
  if (!h.haveChromium()) { console.log(`skipped: ${h.CHROMIUM} not installed\n0 passed, 0 failed`); return; }
  const dir = h.copyScenes();
  const scene = path.join(dir, "scenes/showcase.ron");
  const serve = await h.startServe(scene);
  const browser = await h.startBrowser();
  const { page } = browser;
  const url = serve.url;
  try {
    await page.goto(url);
    const g0 = await h.waitGeneration(page, 1);

    await test("clicking a pixel pins it and the panel shows /api/probe's values exactly", async () => {
      await h.clickPixel(page, ...PIXEL);
      await page.waitForSelector(`.pin[data-pin="${PIXEL}"][data-generation]`);
      const probe = await h.get(`${url}api/probe?x=${PIXEL[0]}&y=${PIXEL[1]}`);
      assert.equal(probe.hit.object.length > 0, true);
      assertPanelIsProbe(await panelFields(page, PIXEL), probe);
      assert.match(await page.evaluate(() => location.hash), /pins=200,170/);
    });

    await test("the pin's n arrow is drawn at the end /api/arrows gives", async () => {
      const a = await h.get(`${url}api/arrows?x=${PIXEL[0]}&y=${PIXEL[1]}`);
      const [x1, y1] = a.n[1].map(Math.round);
      const rgba = await page.evaluate(([x, y]) => Array.from(document.getElementById("overlay").getContext("2d").getImageData(x - 1, y - 1, 3, 3).data), [x1, y1]);
      const alpha = Math.max(...rgba.filter((_, i) => i % 4 === 3));
      assert.ok(alpha > 0, `overlay empty around the n arrow's tip ${x1},${y1}`);
    });

    await test("hovering shows the pixel and its linear RGB from /api/layer", async () => {
      await h.hoverPixel(page, ...PIXEL);
      const text = await page.textContent("#hover");
      const v = await layerPixel(url, "beauty", PIXEL);
      assert.ok(text.startsWith(`${PIXEL[0]}, ${PIXEL[1]}`), text);
      for (const c of v) assert.ok(text.includes(c.toPrecision(6)), `${text} lacks ${c.toPrecision(6)}`);
      const shown = await page.evaluate((p) => View.shownAt(...p), PIXEL);
      assert.deepEqual(shown, v.map(byte), "canvas bytes at exposure 0");
    });

    await test("the hover read-out follows a new image under a mouse that does not move", async () => {
      await h.hoverPixel(page, ...PIXEL);
      const before = await page.textContent("#hover");
      const g = Number(await page.getAttribute("#generation", "data-generation"));
      // An in-page edit (from the page, so its Origin is the page's) makes a new image.
      const ok = await page.evaluate(() => window.lumenPage.edit({ material: "red", field: "diffuse", value: [0.2, 0.6, 0.1] }));
      assert.equal(ok, true);
      await h.waitGeneration(page, g + 1);
      await page.waitForFunction((g) => Number(document.getElementById("hover").dataset.generation) > g, g);
      const v = await layerPixel(url, "beauty", PIXEL);
      const text = await page.textContent("#hover");
      assert.notEqual(text, before, "the read-out kept the old image's value");
      for (const c of v) assert.ok(text.includes(c.toPrecision(6)), `${text} lacks ${c.toPrecision(6)} of the new image`);
      assert.equal(await page.evaluate(() => window.lumenPage.edit({ reset: true })), true);
      await h.waitGeneration(page, g + 2);
    });

    await test("editing the scene file updates the page without a reload", async () => {
      await page.evaluate(() => { window.__noReload = true; });
      const gNow = Number(await page.getAttribute("#generation", "data-generation"));
      const before = await page.evaluate((p) => View.shownAt(...p), PIXEL);
      const ron = fs.readFileSync(scene, "utf8");
      const edited = ron.replace('"red": (ambient: (0.5, 0.05, 0.05), diffuse: (0.75, 0.08, 0.06)',
        '"red": (ambient: (0.5, 0.05, 0.05), diffuse: (0.1, 0.08, 0.75)');
      assert.notEqual(edited, ron, "the showcase's red material was not found");
      fs.writeFileSync(scene, edited);
      const g1 = await h.waitGeneration(page, gNow + 1);
      assert.ok(g1 > gNow);
      assert.equal(await page.evaluate(() => window.__noReload), true, "the page was reloaded");
      const after = await page.evaluate((p) => View.shownAt(...p), PIXEL);
      assert.notDeepEqual(after, before, "the canvas pixel did not change");
      assert.deepEqual(after, (await layerPixel(url, "beauty", PIXEL)).map(byte));
      await page.waitForSelector(`.pin[data-pin="${PIXEL}"][data-generation="${g1}"]`);
      const probe = await h.get(`${url}api/probe?x=${PIXEL[0]}&y=${PIXEL[1]}`);
      assert.deepEqual(probe.material.diffuse, [0.1, 0.08, 0.75]);
      assertPanelIsProbe(await panelFields(page, PIXEL), probe);
      const rebuilt = await page.getAttribute("#timings [data-rebuilt]", "data-rebuilt");
      assert.ok(rebuilt.split(",").includes("materials") && !rebuilt.includes("geometry"), `rebuilt: ${rebuilt}`);
    });

    await test("a broken file shows its error with file:line:column and keeps the image", async () => {
      const good = fs.readFileSync(scene, "utf8");
      const shown = await page.getAttribute("#generation", "data-generation");
      try {
        fs.writeFileSync(scene, good.replace("radius: 0.", "radius: -0."));
        await page.waitForSelector("#error:not([hidden])", { timeout: 30000 });
        assert.match(await page.textContent("#error"), /showcase\.ron:\d+:\d+:/);
        assert.equal(await page.getAttribute("#generation", "data-generation"), shown);
        assert.ok(await page.$(`.pin[data-pin="${PIXEL}"] [data-field="value"]`), "the pin's panel was dropped");
      } finally {
        fs.writeFileSync(scene, good);
      }
      await page.waitForSelector("#error[hidden]", { state: "attached", timeout: 30000 });
    });

    await test("pins, layer and exposure survive a reload through the URL hash", async () => {
      await page.selectOption("#layer", "diffuse");
      await page.reload();
      await h.waitGeneration(page, 1);
      await page.waitForSelector(`.pin[data-pin="${PIXEL}"][data-generation]`);
      assert.equal(await page.inputValue("#layer"), "diffuse");
      const v = await layerPixel(url, "diffuse", PIXEL);
      assert.deepEqual(await page.evaluate((p) => View.shownAt(...p), PIXEL), v.map(byte));
    });
  } finally {
    await browser.close();
    serve.proc.kill();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

try { await main(); } catch (e) { h.fail("setup", e); }
if (h.haveChromium()) {
  try { await view3d(test); } catch (e) { h.fail("3D setup", e); }
  try { await narrow(test); } catch (e) { h.fail("narrow setup", e); }
}
h.report();
