// Narrow outputs: a notebook's output area is narrower than the page, so the probe panel must
// show every value whole at any width from 600 px up, in the image view and side by side. A
// text is cut off when its element overflows its own box (clipped or ellipsised), when a box
// that clips (overflow other than visible) hides part of it, or when it lies outside the
// viewport's width; the page must not need sideways scrolling either.
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import * as h from "./harness.mjs";

const FLOOR = [330, 300]; // the floor: lit by the sun and the spot, the lamp hidden by the blue ball
const WIDTHS = [600, 800, 1000, 1400, 1920];

/** Every text of the pin's panel that is not shown whole, as "text: why" (runs in the page). */
function cutOff(selector) {
  const out = [];
  const vw = document.documentElement.clientWidth;
  if (document.documentElement.scrollWidth > vw) out.push(`the page scrolls sideways: ${document.documentElement.scrollWidth} > ${vw}`);
  const walker = document.createTreeWalker(document.querySelector(selector), NodeFilter.SHOW_TEXT);
  for (let t = walker.nextNode(); t; t = walker.nextNode()) {
    const text = t.textContent.trim();
    if (!text) continue;
    const range = document.createRange();
    range.selectNodeContents(t);
    const rects = [...range.getClientRects()].filter((r) => r.width > 0);
    if (!rects.length) { out.push(`${text}: not laid out`); continue; }
    const left = Math.min(...rects.map((r) => r.left)), right = Math.max(...rects.map((r) => r.right));
    if (left < -0.5 || right > vw + 0.5) out.push(`${text}: ${left}..${right} outside the viewport's 0..${vw}`);
    for (let e = t.parentElement; e && e !== document.documentElement; e = e.parentElement) {
      const s = getComputedStyle(e);
      if (s.display !== "inline" && e.scrollWidth > e.clientWidth + 0.5 && e.clientWidth > 0 && s.overflowX !== "visible") {
        out.push(`${text}: its box ${e.tagName}.${e.className} overflows (${e.scrollWidth} > ${e.clientWidth}, overflow ${s.overflowX}, ${s.textOverflow})`);
        break;
      }
      if (s.overflowX !== "visible") {
        const b = e.getBoundingClientRect();
        if (left < b.left - 0.5 || right > b.right + 0.5) { out.push(`${text}: ${left}..${right} clipped by ${e.tagName}#${e.id}.${e.className} ${b.left}..${b.right}`); break; }
      }
    }
  }
  return out;
}

/** Runs the narrow-output test through `test(name, fn)`, on a server and browser of its own. */
export async function narrow(test) {
  const dir = h.copyScenes();
  const serve = await h.startServe(path.join(dir, "scenes/showcase.ron"));
  const browser = await h.startBrowser();
  const { page } = browser;
  try {
    await test("narrow: every value of a pin lit by several lights is shown whole from 600 to 1920 px, image and side by side", async () => {
      await page.goto(`${serve.url}#pins=${FLOOR}`);
      await h.waitGeneration(page, 1);
      const sel = `.pin[data-pin="${FLOOR}"]`;
      await page.waitForSelector(`${sel}[data-generation]`);
      const probe = await h.get(`${serve.url}api/probe?x=${FLOOR[0]}&y=${FLOOR[1]}`);
      assert.ok(probe.lights.length >= 2 && probe.lights.some((l) => l.occluded), "the pin should be lit by several lights, one occluded");
      const problems = [];
      for (const view of ["image", "split"]) {
        await page.click(`#tabs [data-view="${view}"]`);
        for (const width of WIDTHS) {
          await page.setViewportSize({ width, height: 900 });
          await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
          const cut = await page.evaluate(cutOff, sel);
          if (cut.length) problems.push(`${view} at ${width} px: ${cut.length} texts, e.g. ${cut.slice(0, 3).join("; ")}`);
        }
      }
      assert.equal(problems.length, 0, `cut off:\n${problems.join("\n")}`);
    });
  } finally {
    await browser.close();
    serve.proc.kill();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}
