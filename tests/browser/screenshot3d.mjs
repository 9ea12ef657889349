// The README's picture of the 3D view of `lumen serve`: the showcase with a pinned pixel on
// the floor in the red ball's shadow, its vectors, and the shadow rays of the sun and the spot
// meeting the ball (highlighted), with the lights' gizmos and the render camera's frustum.
// Usage: node screenshot3d.mjs OUT.png (tools/readme-images.sh).
import fs from "node:fs";
import path from "node:path";
import * as h from "./harness.mjs";

const PIN = [160, 225]; // the floor behind the red ball: the sun and the spot are occluded by it
const out = path.resolve(process.argv[2] ?? path.join(h.ROOT, "docs/images/serve-3d.png"));
if (!h.haveChromium()) throw new Error(`${h.CHROMIUM} is needed for the screenshot`);
const dir = h.copyScenes();
const serve = await h.startServe(path.join(dir, "scenes/showcase.ron"));
const browser = await h.startBrowser({ width: 1280, height: 860 });
const { page } = browser;
try {
  await page.goto(`${serve.url}#pins=${PIN}&layer=beauty&exposure=0&view=3d`);
  await h.waitGeneration(page, 1);
  await page.waitForSelector(`.pin[data-pin="${PIN}"][data-generation]`);
  await page.evaluate(() => window.lumen3d.ready());
  await page.waitForFunction(() => window.lumen3d.vectors().some((v) => v.kind === "shadow" && v.case === "occluded"));
  const P = (await h.get(`${serve.url}api/probe?x=${PIN[0]}&y=${PIN[1]}`)).hit.P;
  // From the left of the scene, above: P, the ball, the lamp, the spot's cone, the camera ray.
  const eye = [P[0] - 3.8, P[1] + 3.3, P[2] + 3.9];
  const target = [P[0] + 1.1, P[1] + 1.0, P[2] + 0.9];
  await page.evaluate(([e, t]) => window.lumen3d.lookFrom(e, t), [eye, target]);
  // Hover the occluder so the read-out names it.
  const [cx, cy] = await page.evaluate(() => window.lumen3d.clientOf([-1.55, 1.1, 0.3]));
  await page.mouse.move(cx, cy);
  await page.waitForTimeout(300);
  await page.screenshot({ path: out });
  console.log(`wrote ${out} (${fs.statSync(out).size} bytes)`);
} finally {
  await browser.close();
  serve.proc.kill();
  fs.rmSync(dir, { recursive: true, force: true });
}
