// End-to-end: the notebook inspector (lumen_rt.Inspector) in a real JupyterLab 4 and once in
// Notebook 7, each started here on a free port with a token, a fresh config, data and runtime
// folder and no network features, driven by Debian's headless chromium. The kernel is the
// Python whose `jupyter` is $LUMEN_JUPYTER (a venv's bin/jupyter, with lumen_rt installed).
// Usage: LUMEN_JUPYTER=venv/bin/jupyter node notebook.test.mjs [--screenshot OUT.png]
// Prints `N passed, M failed` and exits non-zero on a failure.
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import crypto from "node:crypto";
import fs from "node:fs";
import net from "node:net";
import os from "node:os";
import path from "node:path";
import * as h from "./harness.mjs";

const PIXEL = [200, 170]; // on the red ball
const JUPYTER = process.env.LUMEN_JUPYTER;
const shotAt = process.argv.indexOf("--screenshot");
const SHOT = shotAt > 0 ? path.resolve(process.argv[shotAt + 1]) : null;
const { test, leaves } = h;

const CELLS = [
  // 0: the README's three lines, the inspector kept in a variable
  `import lumen_rt as lumen\nscene = lumen.load("scenes/showcase.ron")\ninspector = scene.inspect()\ninspector`,
  // 1: what the cells below print with
  `import json`,
  // 2: a probe, as Python computes it (of the pixel the click pinned)
  `print(json.dumps(scene.probe(${PIXEL[0]}, ${PIXEL[1]})))`,
  // 3: a light moved in Python
  `scene.lights["lamp"].position = (-2.0, 1.0, 1.5)`,
  // 5 (below): SceneError's message for a bad cutoff
  // 4: the light the widget's gizmo moved, as Python reads it
  `print(json.dumps({"position": list(scene.lights[1].position), "rebuilds": scene.rebuilds}))`,
  `try:\n    scene.lights["spot"].cutoff = -5.0\nexcept lumen.SceneError as e:\n    print(json.dumps(str(e)))`,
  // 6: the synced pins, read and set from Python
  `print(json.dumps(inspector.pins))`,
];

function notebook() {
  return JSON.stringify({
    cells: CELLS.map((source) => ({ cell_type: "code", execution_count: null, metadata: {}, outputs: [], source })),
    metadata: { kernelspec: { name: "python3", display_name: "Python 3", language: "python" } },
    nbformat: 4, nbformat_minor: 5,
  });
}

function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.listen(0, "127.0.0.1", () => { const { port } = s.address(); s.close(() => resolve(port)); });
    s.on("error", reject);
  });
}

/** `jupyter lab` or `jupyter notebook` on a copy of the scenes; resolves with { url, stop }. */
async function startJupyter(app) {
  const dir = h.copyScenes();
  fs.writeFileSync(path.join(dir, "inspect.ipynb"), notebook());
  const home = fs.mkdtempSync(path.join(os.tmpdir(), "lumen-jupyter-"));
  // No news: the announcements plugin would ask whether to fetch them from the network.
  fs.mkdirSync(path.join(home, "config/labconfig"), { recursive: true });
  fs.writeFileSync(path.join(home, "config/labconfig/page_config.json"),
    JSON.stringify({ disabledExtensions: { "@jupyterlab/apputils-extension:announcements": true } }));
  const port = await freePort();
  const token = crypto.randomBytes(16).toString("hex");
  const env = {
    ...process.env,
    JUPYTER_CONFIG_DIR: path.join(home, "config"), JUPYTER_DATA_DIR: path.join(home, "data"),
    JUPYTER_RUNTIME_DIR: path.join(home, "runtime"), JUPYTERLAB_SETTINGS_DIR: path.join(home, "settings"),
    JUPYTERLAB_WORKSPACES_DIR: path.join(home, "workspaces"), IPYTHONDIR: path.join(home, "ipython"),
  };
  const cls = app === "lab" ? "LabApp" : "JupyterNotebookApp";
  const args = [app, "--no-browser", `--ServerApp.port=${port}`, "--ServerApp.ip=127.0.0.1", `--IdentityProvider.token=${token}`,
    `--ServerApp.root_dir=${dir}`, "--ServerApp.port_retries=0", "--allow-root", `--${cls}.expose_app_in_browser=True`,
    ...(app === "lab" ? ["--LabApp.news_url=", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
      "--LabApp.extension_manager=readonly"] : [])];
  const proc = spawn(JUPYTER, args, { env, cwd: dir, stdio: ["ignore", "pipe", "pipe"], detached: true });
  let log = "";
  proc.stdout.on("data", (c) => { log += c; });
  proc.stderr.on("data", (c) => { log += c; });
  const url = `http://127.0.0.1:${port}`;
  const t0 = Date.now();
  for (;;) {
    if (proc.exitCode !== null) throw new Error(`jupyter ${app} exited:\n${log}`);
    try { if ((await fetch(`${url}/api/status?token=${token}`)).ok) break; } catch (_) { /* not up yet */ }
    if (Date.now() - t0 > 90000) { process.kill(-proc.pid); throw new Error(`jupyter ${app} did not start:\n${log}`); }
    await new Promise((r) => setTimeout(r, 250));
  }
  const stop = () => new Promise((resolve) => {
    if (proc.exitCode !== null) { resolve(); return; }
    proc.on("exit", resolve);
    process.kill(-proc.pid, "SIGTERM");
    setTimeout(() => { try { process.kill(-proc.pid, "SIGKILL"); } catch (_) { /* gone */ } }, 10000);
  }).then(() => { fs.rmSync(dir, { recursive: true, force: true }); fs.rmSync(home, { recursive: true, force: true }); });
  return { url, token, stop, log: () => log };
}

/** Runs cell `k` of the open notebook and waits for it to finish; resolves with its text output. */
async function run(page, k, source = null) {
  return page.evaluate(async ([k, source]) => {
    const app = window.jupyterapp;
    const panel = app.shell.currentWidget;
    const nb = panel.content;
    nb.activeCellIndex = k;
    const cell = nb.widgets[k];
    if (source !== null) cell.model.sharedModel.setSource(source);
    await app.commands.execute("notebook:run-cell");
    // The run command returns when the request is sent; the cell is done when its prompt
    // has a number again.
    for (let t = 0; t < 1200 && (cell.model.executionCount === null || cell.promptNode?.textContent.includes("*")); t++) {
      await new Promise((r) => setTimeout(r, 50));
    }
    return cell.outputArea.node.innerText;
  }, [k, source]);
}

/** The inspector's host element (its shadow root holds the app) in cell 0's output. */
const HOST = ".lumen-inspector";
const inShadow = (page, fn, arg) => page.evaluate(([src, a]) => {
  const host = document.querySelector(".lumen-inspector");
  return new Function("host", "root", "arg", src)(host, host.shadowRoot, a);
}, [fn, arg]);

async function generation(page) {
  return inShadow(page, "return Number(root.querySelector('#generation')?.dataset.generation ?? 0)");
}

async function waitFor(page, what, ok, timeout = 30000) {
  const t0 = Date.now();
  for (;;) {
    const v = await what();
    if (ok(v)) return v;
    if (Date.now() - t0 > timeout) throw new Error(`not as expected after ${timeout} ms: ${JSON.stringify(v)}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

async function openNotebook(page, jupyter, pathPart) {
  await page.goto(`${jupyter.url}/${pathPart}/inspect.ipynb?token=${jupyter.token}`);
  await page.waitForFunction(() => window.jupyterapp?.shell?.currentWidget?.content?.widgets?.length >= 7
    && window.jupyterapp.shell.currentWidget.sessionContext?.session?.kernel?.connectionStatus === "connected", null, { timeout: 90000 });
  await page.waitForFunction(() => window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === "idle", null, { timeout: 90000 });
}

async function showInspector(page) {
  await run(page, 0);
  await page.waitForSelector(HOST, { timeout: 60000 });
  await waitFor(page, () => generation(page), (g) => g >= 1, 60000);
  await run(page, 1);
}

async function lab() {
  const jupyter = await startJupyter("lab");
  const browser = await h.startBrowser({ width: 1400, height: 1000 });
  const { page } = browser;
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  try {
    await openNotebook(page, jupyter, "lab/tree");

    await test("lab: a cell showing scene.inspect() draws the render", async () => {
      await showInspector(page);
      // Pixels read back from the canvas: the showcase is lit, not a blank canvas.
      const lit = await inShadow(page, `const c = root.querySelector('#image');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let n = 0;
        for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 60) n++;
        return [c.width, c.height, n];`);
      assert.deepEqual(lit.slice(0, 2), [640, 360]);
      assert.ok(lit[2] > 640 * 360 * 0.3, `only ${lit[2]} lit pixels`);
      assert.deepEqual(errors, []);
    });

    await test("lab: a click pins the pixel and its panel shows scene.probe(x, y)", async () => {
      const canvas = page.locator(`${HOST} #image`);
      await canvas.scrollIntoViewIfNeeded();
      const box = await canvas.boundingBox();
      const sx = box.width / 640, sy = box.height / 360;
      await page.mouse.click(box.x + (PIXEL[0] + 0.5) * sx, box.y + (PIXEL[1] + 0.5) * sy);
      // The image may be shown scaled down to the output's width: a click lands on a pixel
      // next to the one aimed at; the panel is compared with Python's probe of that one.
      await page.waitForSelector(`${HOST} .pin[data-generation]`, { timeout: 30000 });
      const [x, y] = await page.evaluate(() => { const p = document.querySelector(".lumen-inspector").lumen.pins()[0]; return [p.x, p.y]; });
      assert.ok(Math.abs(x - PIXEL[0]) <= 1 && Math.abs(y - PIXEL[1]) <= 1, `pinned ${x},${y}`);
      const sel = `${HOST} .pin[data-pin="${x},${y}"][data-generation]`;
      const fields = await page.$$eval(`${sel} [data-field]`, (els) =>
        Object.fromEntries(els.map((e) => [e.dataset.field, JSON.parse(e.dataset.value)])));
      const out = await run(page, 2, `print(json.dumps(scene.probe(${x}, ${y})))`);
      const python = JSON.parse(out.trim());
      const want = leaves(python).filter(([p]) => p !== "pixel");
      for (const [p, v] of want) assert.deepEqual(fields[p], v, `panel field ${p}`);
      assert.deepEqual(Object.keys(fields).sort(), want.map(([p]) => p).sort());
      if (SHOT) {
        // The widget's top (bar, image, the pin's panel) as the notebook shows it.
        await page.evaluate(() => document.querySelector(".lumen-inspector").scrollIntoView({ block: "start" }));
        await h.hoverPixel(page, x, y).catch(() => {});
        await page.waitForTimeout(300);
        const b = await page.locator(HOST).boundingBox();
        const top = Math.max(0, b.y - 8);
        await page.screenshot({ path: SHOT, clip: { x: Math.max(0, b.x - 8), y: top, width: Math.min(b.width + 16, 1400), height: Math.min(b.height + 16, 1000 - top, 720) } });
        console.log(`wrote ${SHOT} (${fs.statSync(SHOT).size} bytes)`);
      }
    });

    await test("lab: inspector.pins reads the clicked pin, and pins set in Python show in the widget", async () => {
      const clicked = await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.pins().map((p) => [p.x, p.y]));
      assert.deepEqual(JSON.parse((await run(page, 6)).trim()), clicked);
      await run(page, 6, "inspector.pins = [[10, 300], [600, 40]]\nprint(json.dumps(inspector.pins))");
      await page.waitForSelector(`${HOST} .pin[data-pin="10,300"][data-generation]`, { timeout: 10000 });
      await page.waitForSelector(`${HOST} .pin[data-pin="600,40"][data-generation]`, { timeout: 10000 });
      assert.equal(await page.locator(`${HOST} .pin[data-pin]`).count(), 2);
    });

    await test("lab: a light moved in Python changes the widget's image within 1 s", async () => {
      const g0 = await generation(page);
      const before = await inShadow(page, "return Array.from(root.querySelector('#image').getContext('2d').getImageData(0, 0, 640, 360).data.filter((_, i) => i % 97 === 0))");
      await run(page, 3);
      const t0 = Date.now();
      await waitFor(page, () => generation(page), (g) => g > g0, 5000);
      const took = Date.now() - t0;
      const after = await inShadow(page, "return Array.from(root.querySelector('#image').getContext('2d').getImageData(0, 0, 640, 360).data.filter((_, i) => i % 97 === 0))");
      assert.ok(after.some((v, i) => v !== before[i]), "the image did not change");
      assert.ok(took <= 1000, `the new image took ${took} ms after the cell finished`);
    });

    await test("lab: a bad edit from the widget is refused with SceneError's message, shown in the widget", async () => {
      const took = await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.edit({ light: 2, field: "cutoff", value: -5 }));
      assert.equal(took, false);
      const python = JSON.parse((await run(page, 5)).trim());
      const status = await inShadow(page, "return root.querySelector('#status').textContent");
      assert.equal(status, `edit refused: ${python}`);
    });

    await test("lab: the 3D view draws, and dragging the lamp's gizmo moves scene.lights[1]", async () => {
      await inShadow(page, "root.querySelector('#tabs [data-view=\"3d\"]').click()");
      await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.view3d.ready());
      const hook = (name, ...args) => page.evaluate(([n, a]) => document.querySelector(".lumen-inspector").lumen.view3d[n](...a), [name, args]);
      const stats = await hook("stats");
      assert.ok(stats.width > 0 && stats.painted > stats.width * stats.height * 0.05 && stats.colours > 20, JSON.stringify(stats));
      const g0 = await generation(page);
      const lamp0 = await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.state().lights[1].position);
      await hook("orbitView");
      await page.locator(`${HOST} #stage3d`).scrollIntoViewIfNeeded();
      const from = await hook("handleClient", 1, "position");
      assert.deepEqual(await hook("pick", ...from), { light: 1, part: "position" });
      const to = [from[0] - 60, from[1] + 25];
      const stage0 = await page.locator(`${HOST} #stage3d canvas`).first().boundingBox();
      await page.mouse.move(...from);
      await page.mouse.down();
      for (let k = 1; k <= 8; k++) await page.mouse.move(from[0] + ((to[0] - from[0]) * k) / 8, from[1] + ((to[1] - from[1]) * k) / 8);
      await page.mouse.up();
      await waitFor(page, async () => [await generation(page), await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.state().lights[1].position)],
        ([g, p]) => g > g0 && Math.hypot(p[0] - lamp0[0], p[1] - lamp0[1], p[2] - lamp0[2]) > 1e-6, 10000);
      // The light went where the mouse let go of it (before a cell runs and scrolls the page).
      const shown = await page.evaluate(() => document.querySelector(".lumen-inspector").lumen.state().lights[1].position);
      // In the stage's own coordinates: the notebook may have moved it since (the status line).
      const at = await hook("clientOf", shown);
      const stage1 = await page.locator(`${HOST} #stage3d canvas`).first().boundingBox();
      const dx = at[0] - stage1.x - (to[0] - stage0.x), dy = at[1] - stage1.y - (to[1] - stage0.y);
      assert.ok(Math.hypot(dx, dy) < 2, `the lamp is drawn at ${at}, the mouse let go at ${to}`);
      const { position, rebuilds } = JSON.parse((await run(page, 4)).trim());
      assert.deepEqual(position, shown, "Python's scene.lights[1].position is not the dragged one");
      assert.ok(Math.hypot(position[0] + 2.0, position[1] - 1.0, position[2] - 1.5) > 1e-3, `scene.lights[1].position is still ${position}`);
      assert.equal(rebuilds.geometry, 1, JSON.stringify(rebuilds));
      assert.ok(rebuilds.lights >= 3, JSON.stringify(rebuilds));
    });
  } finally {
    await browser.close();
    await jupyter.stop();
  }
}

async function notebook7() {
  const jupyter = await startJupyter("notebook");
  const browser = await h.startBrowser({ width: 1400, height: 1000 });
  const { page } = browser;
  try {
    await openNotebook(page, jupyter, "notebooks");
    await test("notebook 7: the inspector draws the render and a click pins a pixel", async () => {
      await showInspector(page);
      const canvas = page.locator(`${HOST} #image`);
      await canvas.scrollIntoViewIfNeeded();
      const box = await canvas.boundingBox();
      await page.mouse.click(box.x + (PIXEL[0] + 0.5) * (box.width / 640), box.y + (PIXEL[1] + 0.5) * (box.height / 360));
      await page.waitForSelector(`${HOST} .pin[data-generation]`, { timeout: 30000 });
    });
  } finally {
    await browser.close();
    await jupyter.stop();
  }
}

if (!JUPYTER) {
  if (process.env.CI === "true") throw new Error("LUMEN_JUPYTER (a venv's bin/jupyter with lumen_rt) is not set");
  console.log("LUMEN_JUPYTER is not set: skipped");
} else if (h.haveChromium()) {
  try { await lab(); } catch (e) { h.fail("lab setup", e); }
  if (!SHOT) {
    try { await notebook7(); } catch (e) { h.fail("notebook 7 setup", e); }
  }
}
h.report();
