// The 3D view of `lumen serve`'s page, in headless chromium (WebGL2 on SwiftShader): it draws
// the scene (pixels read back), "view from the camera" puts a pin's hit point on its pixel, the
// pins' vectors are the probe's, a click in 3D pins the pixel that sees the point (and nothing
// when the camera cannot see it), and dragging a light's gizmo with the mouse moves the light
// (lights rebuilt only) and changes the image. Expected values come from /api/probe,
// /api/state and the contract's camera model (below, written apart from the page's).
import assert from "node:assert/strict";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import * as h from "./harness.mjs";

const BALL = [200, 170]; // the red ball (object 1), lit by the sun and the spot
const FLOOR = [330, 300]; // the floor (object 0); the blue ball hides the lamp from it
const FLOOR2 = [420, 320]; // the floor again, for a click in 3D
const BLUE_CENTRE = [0.25, 0.45, 1.3]; // the showcase's blue ball

// ---- the render camera of shared/scene-format.md §2, for expected values ------------------

const sub = (a, b) => a.map((x, i) => x - b[i]);
const dot = (a, b) => a.reduce((s, x, i) => s + x * b[i], 0);
const norm = (a) => a.map((x) => x / Math.hypot(...a));
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const dist = (a, b) => Math.hypot(...sub(a, b));

/** The pixel whose square the world point `p` falls in, and its size in the world there. */
function cameraPixel(state, p) {
  const c = state.camera;
  const w = norm(sub(c.eye, c.look_at)), u = norm(cross(c.up, w)), v = cross(w, u);
  const h = Math.tan((c.fov_y * Math.PI) / 360), aspect = state.width / state.height;
  const d = sub(p, c.eye), depth = -dot(d, w);
  const x = ((dot(d, u) / (depth * h * aspect) + 1) / 2) * state.width;
  const y = ((1 - dot(d, v) / (depth * h)) / 2) * state.height;
  return { pixel: [Math.floor(x), Math.floor(y)], footprint: (2 * depth * h) / state.height };
}

const hexRgb = (hex) => [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
const near = (a, b, tol) => a.every((x, i) => Math.abs(x - b[i]) <= tol);

async function drag(page, from, to, steps = 8) {
  await page.mouse.move(...from);
  await page.mouse.down();
  for (let k = 1; k <= steps; k++) await page.mouse.move(from[0] + ((to[0] - from[0]) * k) / steps, from[1] + ((to[1] - from[1]) * k) / steps);
  await page.mouse.up();
}

/** Runs the 3D view's tests through `test(name, fn)`, on a server and browser of their own. */
export async function view3d(test) {
  const dir = h.copyScenes();
  const serve = await h.startServe(path.join(dir, "scenes/showcase.ron"));
  const browser = await h.startBrowser();
  const { page } = browser;
  const url = serve.url;
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  const hook = (name, ...args) => page.evaluate(([n, a]) => window.lumen3d[n](...a), [name, args]);
  try {
    /** Loads the page afresh with `hash` (a goto that changes only the hash would not reload). */
    const open = async (hash) => {
      await page.goto("about:blank");
      await page.goto(`${url}${hash}`);
      await h.waitGeneration(page, 1);
    };
    await open("#view=3d");
    const state = await h.get(`${url}api/state`);
    const ballProbe = await h.get(`${url}api/probe?x=${BALL[0]}&y=${BALL[1]}`);
    const floorProbe = await h.get(`${url}api/probe?x=${FLOOR[0]}&y=${FLOOR[1]}`);

    await test("3D: the view draws the scene's objects with WebGL2 (pixels read back)", async () => {
      const glb = await fetch(`${url}api/scene.glb`);
      if (!glb.ok) assert.fail(`GET /api/scene.glb: ${glb.status}: the 3D view loads the scene from it`);
      const info = await hook("ready");
      assert.equal(info.webgl2, true, "no WebGL2 context");
      assert.deepEqual(info.objects.map((o) => [o.name, o.material]), state.objects.map((o) => [o.name, o.material]), "the objects of /api/scene.glb are not the scene's");
      const s = await hook("stats");
      assert.ok(s.painted > 0.5 * s.width * s.height, `only ${s.painted} of ${s.width}x${s.height} pixels drawn`);
      assert.ok(s.colours > 50, `${s.colours} colours: not a shaded scene`);
      // From the render camera, the red ball and the blue ball are where the render has them.
      await hook("viewFromCamera");
      const [r, g, b] = await hook("pixel", ...BALL);
      assert.ok(r > 2 * g && r > 2 * b, `pixel ${BALL} of the 3D view is ${[r, g, b]}, not the red ball`);
      const bluePixel = cameraPixel(state, BLUE_CENTRE).pixel;
      const blue = await h.get(`${url}api/probe?x=${bluePixel[0]}&y=${bluePixel[1]}`);
      assert.equal(blue.hit?.object, "blue ball");
      const [r2, g2, b2] = await hook("pixel", ...bluePixel);
      assert.ok(b2 > r2 + 40, `pixel ${bluePixel} of the 3D view is ${[r2, g2, b2]}, not the blue ball`);
      assert.deepEqual(errors, []);
    });

    await test("3D: the URL keeps the view (image, 3D, side by side)", async () => {
      assert.equal(await page.evaluate(() => document.body.dataset.view), "3d");
      await page.click('#tabs [data-view="split"]');
      assert.match(await page.evaluate(() => location.hash), /view=split/);
      assert.equal(await page.isVisible("#stage3d"), true);
      assert.equal(await page.isVisible("#image"), true);
      await page.click('#tabs [data-view="image"]');
      assert.doesNotMatch(await page.evaluate(() => location.hash), /view=/);
      assert.equal(await page.isVisible("#stage3d"), false);
    });

    await test("3D: after a pin, 'view from the camera' puts its hit point on the pinned pixel", async () => {
      await h.clickPixel(page, ...BALL);
      await page.waitForSelector(`.pin[data-pin="${BALL}"][data-generation]`);
      await page.click('#tabs [data-view="3d"]');
      await page.click("#from-camera");
      for (const [px, probe] of [[BALL, ballProbe], [FLOOR, floorProbe]]) {
        const [x, y] = await hook("project", probe.hit.P);
        assert.ok(Math.abs(x - (px[0] + 0.5)) <= 0.5 && Math.abs(y - (px[1] + 0.5)) <= 0.5,
          `P of pixel ${px} is drawn at ${x}, ${y}, not within half a pixel of its centre`);
      }
      // The pin's marker at P is what the 3D view shows at the pinned pixel.
      const want = hexRgb(await page.evaluate(() => View.pinColour(0)));
      const got = await hook("pixel", ...BALL);
      assert.ok(near(got.slice(0, 3), want, 40), `pixel ${BALL} of the 3D view is ${got}, not the pin's colour ${want}`);
      assert.equal(await page.getAttribute("#stage3d", "data-from-camera"), "true");
    });

    await test("3D: a pin's vectors are the probe's: camera ray, n, ld, dr and shadow rays to the occluder", async () => {
      await open(`#pins=${FLOOR}&view=3d`);
      await hook("ready");
      await page.waitForFunction(() => window.lumen3d.vectors().length > 0);
      const drawn = await hook("vectors");
      const P = floorProbe.hit.P;
      const one = (kind, light) => drawn.filter((v) => v.kind === kind && v.light === light);
      assert.deepEqual(one("camera")[0].from, floorProbe.ray.origin);
      assert.deepEqual(one("camera")[0].to, P);
      const [n] = one("n");
      assert.ok(near(n.from, P, 0) && near(norm(sub(n.to, n.from)), floorProbe.hit.n, 1e-6), "n at P");
      let occluded = 0;
      for (const l of floorProbe.lights) {
        const [ld] = one("ld", l.index), [dr] = one("dr", l.index), [shadow] = one("shadow", l.index);
        assert.ok(near(ld.to, P, 0) && near(norm(sub(ld.to, ld.from)), l.ld, 1e-6), `ld of light ${l.index}`);
        assert.ok(near(dr.from, P, 0) && near(norm(sub(dr.to, dr.from)), l.dr, 1e-6), `dr of light ${l.index}`);
        const blocked = l.occluded || !l.shadow_ray;
        assert.equal(ld.dashed, blocked, `ld of light ${l.index} dashed`);
        assert.equal(dr.dashed, blocked, `dr of light ${l.index} dashed`);
        assert.deepEqual(shadow.from, P);
        if (l.occluded) {
          occluded++;
          assert.equal(shadow.case, "occluded");
          assert.deepEqual(shadow.to, l.occluder_point, `light ${l.index}'s shadow ray does not end at the occluder`);
          assert.equal(shadow.occluder, l.occluder_index);
        } else if (l.shadow_ray && l.d !== null) {
          const light = state.lights[l.index];
          assert.ok(dist(shadow.to, light.position) < 1e-4, `light ${l.index}'s shadow ray ends at ${shadow.to}, not the light`);
        }
      }
      assert.ok(occluded > 0, "the floor pixel should have an occluded light");
      const occluders = floorProbe.lights.filter((l) => l.occluded).map((l) => l.occluder_index).sort();
      assert.deepEqual((await hook("occluders")).sort(), [...new Set(occluders)]);
    });

    await test("3D: a click on a surface pins the pixel whose probe sees that point", async () => {
      await hook("orbitView");
      const target = (await h.get(`${url}api/probe?x=${FLOOR2[0]}&y=${FLOOR2[1]}`)).hit.P;
      const [cx, cy] = await hook("clientOf", target);
      assert.equal((await hook("pick", cx, cy))?.object, 0, "the floor is not under the click");
      const pins0 = await page.$$eval(".pin[data-pin]", (e) => e.length);
      await page.mouse.click(cx, cy);
      await page.waitForFunction(() => window.lumen3d.lastClick()?.pinned || window.lumen3d.lastClick()?.reason);
      const click = await hook("lastClick");
      assert.equal(click.pinned, true, click.reason);
      assert.ok(dist(click.point, target) < 0.05, `clicked ${click.point}, aimed at ${target}`);
      const { pixel, footprint } = cameraPixel(state, click.point);
      assert.deepEqual(click.pixel, pixel, "the page's pixel is not the camera model's");
      await page.waitForSelector(`.pin[data-pin="${pixel}"][data-generation]`);
      const probe = await h.get(`${url}api/probe?x=${pixel[0]}&y=${pixel[1]}`);
      assert.equal(probe.hit.object_index, 0);
      assert.ok(dist(probe.hit.P, click.point) < 2 * footprint, `the probe of ${pixel} sees ${probe.hit.P}, not ${click.point}`);
      assert.ok(Math.abs(pixel[0] - FLOOR2[0]) <= 2 && Math.abs(pixel[1] - FLOOR2[1]) <= 2, `pinned ${pixel}, aimed at ${FLOOR2}`);
      assert.equal(await page.$$eval(".pin[data-pin]", (e) => e.length), pins0 + 1);
    });

    await test("3D: a projection right after a move of the 3D camera sees the camera as moved", async () => {
      // In one task, so no frame is drawn in between (three.js updates a camera's matrices when
      // it draws): the target of lookFrom is at the view's centre, and what is picked there.
      const target = (await h.get(`${url}api/probe?x=${FLOOR2[0]}&y=${FLOOR2[1]}`)).hit.P;
      const got = await page.evaluate((t) => {
        const l = window.lumen3d;
        l.orbitView();
        l.lookFrom([t[0] + 1, t[1] + 4, t[2] + 2], t);
        const [x, y] = l.clientOf(t);
        return { at: [x, y], rect: document.querySelector("#stage3d canvas").getBoundingClientRect().toJSON(), pick: l.pick(x, y) };
      }, target);
      const centre = [got.rect.left + got.rect.width / 2, got.rect.top + got.rect.height / 2];
      assert.ok(Math.hypot(got.at[0] - centre[0], got.at[1] - centre[1]) < 0.5, `${got.at} is not the centre ${centre}`);
      assert.equal(got.pick?.object, 0);
      assert.ok(dist(got.pick.point, target) < 1e-3 * (1 + Math.hypot(...target)), `picked ${got.pick.point}, not ${target}`);
    });

    await test("3D: a click on a point hidden from the render camera pins nothing", async () => {
      // The floor behind the red ball, on pixel BALL's ray: seen from above, not by the camera.
      const o = ballProbe.ray.origin, d = ballProbe.ray.direction;
      const hidden = o.map((x, i) => x + d[i] * (-o[1] / d[1]));
      await hook("lookFrom", [hidden[0] - 1, hidden[1] + 6, hidden[2] + 1], hidden);
      const [cx, cy] = await hook("clientOf", hidden);
      assert.equal((await hook("pick", cx, cy))?.object, 0, "the floor is not under the click");
      const pins0 = await page.$$eval(".pin[data-pin]", (e) => e.length);
      const previous = JSON.stringify(await hook("lastClick"));
      await page.mouse.click(cx, cy);
      await page.waitForFunction((prev) => { const c = window.lumen3d.lastClick(); return c && JSON.stringify(c) !== prev && (c.pinned || c.reason); }, previous);
      const click = await hook("lastClick");
      assert.equal(click.pinned, false);
      assert.match(click.reason, /red ball/);
      assert.equal(await page.$$eval(".pin[data-pin]", (e) => e.length), pins0);
    });

    await test("3D: orbit, pan and zoom move the 3D camera, not the render camera", async () => {
      await hook("orbitView");
      const box = await page.locator("#stage3d canvas").boundingBox();
      const at = [box.x + box.width * 0.1, box.y + box.height * 0.9];
      const c0 = (await hook("info")).camera;
      await drag(page, at, [at[0] + 80, at[1] - 30]);
      const c1 = (await hook("info")).camera;
      assert.ok(dist(c1.position, c0.position) > 0.1, "a drag did not orbit");
      assert.ok(Math.abs(dist(c1.position, c1.target) - dist(c0.position, c0.target)) < 1e-6, "orbiting changed the distance");
      await page.mouse.move(...at);
      await page.mouse.wheel(0, -400);
      await page.waitForFunction((d) => { const c = window.lumen3d.info().camera; return Math.hypot(...c.position.map((x, i) => x - c.target[i])) < d - 1e-3; },
        dist(c1.position, c1.target));
      await page.mouse.move(...at);
      await page.mouse.down({ button: "right" });
      await page.mouse.move(at[0] + 40, at[1] - 20);
      await page.mouse.up({ button: "right" });
      const c3 = (await hook("info")).camera;
      assert.ok(dist(c3.target, c1.target) > 1e-3, "a right-drag did not pan");
      const s = await h.get(`${url}api/state`);
      assert.deepEqual(s.camera, state.camera, "the render camera moved");
    });

    await test("3D: hovering names the object and its material", async () => {
      await hook("viewFromCamera");
      const [cx, cy] = await hook("clientOf", ballProbe.hit.P);
      await page.mouse.move(cx + 3, cy + 3);
      await page.waitForFunction(() => document.querySelector("#stage3d .hover3d").dataset.object === "1");
      const text = await page.textContent("#stage3d .hover3d");
      assert.match(text, /red ball/);
      assert.match(text, /material red/);
    });

    await test("3D: dragging the point light's gizmo moves the light, rebuilding the lights only", async () => {
      await open(`#pins=${FLOOR}&view=3d`);
      await hook("ready");
      await hook("orbitView");
      const before = await h.get(`${url}api/state`);
      const lamp = before.lights[1];
      assert.equal(lamp.kind, "point");
      const imageBefore = Buffer.from(await (await h.get(`${url}api/image.png`, true)).arrayBuffer());
      const from = await hook("handleClient", 1, "position");
      assert.deepEqual(await hook("pick", ...from), { light: 1, part: "position" });
      const to = [from[0] - 60, from[1] + 25];
      await drag(page, from, to);
      const after = await h.poll(`${url}api/state`, (s) => s.generation > before.generation && dist(s.lights[1].position, lamp.position) > 1e-6);
      assert.equal(after.rebuilds.geometry, before.rebuilds.geometry, "the geometry was rebuilt");
      assert.equal(after.rebuilds.materials, before.rebuilds.materials, "the materials were rebuilt");
      assert.ok(after.rebuilds.lights > before.rebuilds.lights, "the lights were not rebuilt");
      // The light went where the mouse let go of it, in the plane facing the view.
      const at = await hook("clientOf", after.lights[1].position);
      assert.ok(Math.hypot(at[0] - to[0], at[1] - to[1]) < 2, `the lamp is drawn at ${at}, the mouse let go at ${to}`);
      const imageAfter = Buffer.from(await (await h.get(`${url}api/image.png`, true)).arrayBuffer());
      assert.ok(!imageAfter.equals(imageBefore), "the image did not change");
      // The pin was probed again, against the moved light.
      await page.waitForSelector(`.pin[data-pin="${FLOOR}"][data-generation="${after.generation}"]`);
      const probe = await h.get(`${url}api/probe?x=${FLOOR[0]}&y=${FLOOR[1]}`);
      assert.ok(Math.abs(probe.lights[1].d - dist(probe.hit.P, after.lights[1].position)) < 1e-4, "the probe's d is not to the moved lamp");
    });

    await test("3D: dragging the spot's target turns its axis", async () => {
      const before = await h.get(`${url}api/state`);
      const spot = before.lights[2];
      const from = await hook("handleClient", 2, "target");
      const grabbed = await hook("pick", ...from);
      assert.deepEqual([grabbed.light, grabbed.part], [2, "target"]);
      await drag(page, from, [from[0] + 50, from[1]]);
      const after = await h.poll(`${url}api/state`, (s) => s.generation > before.generation && dist(s.lights[2].direction, spot.direction) > 1e-6);
      assert.deepEqual(after.lights[2].position, spot.position, "the spot moved");
      assert.equal(after.rebuilds.geometry, before.rebuilds.geometry);
      assert.deepEqual(errors, []);
    });
  } finally {
    await browser.close();
    serve.proc.kill();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

// `node view3d.mjs` runs these tests alone (serve.test.mjs runs them after the 2D page's).
if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const failed = [];
  let passed = 0;
  const test = async (name, fn) => {
    const t0 = Date.now();
    try { await fn(); passed++; console.log(`ok   ${name} (${Date.now() - t0} ms)`); }
    catch (e) { failed.push(name); console.log(`FAIL ${name}\n${e.stack ?? e}`); }
  };
  if (h.haveChromium()) await view3d(test);
  console.log(`${passed} passed, ${failed.length} failed`);
  process.exitCode = failed.length ? 1 : 0;
}
