// lumen's debugger as an app mounted on an element: the state and its updates, the layer view,
// the pins and their probe panels, lights (mute/solo) and materials (edits), and the 3D view
// (3d/main.js), which it feeds through its own events. Everything it asks of the backend goes
// through one transport (http.js for `lumen serve`'s page); where the pins, layer, exposure
// and view are kept between visits is a settings store (the page's URL hash, page.js).
import { MARKUP } from "./markup.js";
import { imageView } from "./view.js";
import { card, el } from "./panel.js";
import { mount3d } from "./3d/main.js";

const MAX_PINS = 8;
const VIEWS = ["image", "3d", "split"];

/** Settings kept nowhere: for an app whose host keeps none. */
const NO_SETTINGS = { read: () => ({}), write() {} };

/**
 * Builds the app into `root` (an element; its children are replaced) and starts it.
 * `transport`: see http.js. `settings`: { read() → { pins: [[x, y]], layer, exposure, view },
 * write(same) }, called on every change. Returns the handle its host holds: `view` (the
 * image view), `view3d` (the 3D view's hook), `edit`, `addPin`, `setView`, `state()`, `pins()`
 * and `unmount()`.
 */
export function mount(root, transport, { settings = NO_SETTINGS } = {}) {
  const $ = (id) => root.querySelector(`#${id}`);
  root.classList.add("lumen");
  root.innerHTML = MARKUP;
  const View = imageView(root);
  const events = new EventTarget();

  const app = {
    state: null, // the last state JSON
    base: null, // the last state of the generation before the current one (what "rebuilt" is since)
    shown: 0, // generation of the image on the canvas
    layer: "beauty",
    exposure: 0,
    pins: [], // { x, y, probe, arrows, generation, error }
    loadSeq: 0,
    requested: 0, // newest generation whose image and probes were asked for
    view: "image", // which view: the image, the 3D view, or both side by side
    hovered: null, // the image pixel last under the mouse, [x, y]
  };

  const emit = (type, detail) => events.dispatchEvent(new CustomEvent(type, { detail }));

  // ---- settings: pins, layer, exposure, view ------------------------------------------------

  function readSettings() {
    const s = settings.read();
    app.layer = s.layer || "beauty";
    const e = Number(s.exposure);
    app.exposure = Number.isFinite(e) ? e : 0;
    app.view = VIEWS.includes(s.view) ? s.view : "image";
    app.pins = (s.pins ?? []).slice(0, MAX_PINS)
      .filter(([x, y]) => Number.isInteger(x) && Number.isInteger(y) && x >= 0 && y >= 0)
      .map(([x, y]) => ({ x, y }));
  }

  function writeSettings() {
    settings.write({ pins: app.pins.map((p) => [p.x, p.y]), layer: app.layer, exposure: app.exposure, view: app.view });
  }

  // ---- the backend --------------------------------------------------------------------------

  async function edit(body) {
    const r = await transport.edit(body);
    if (!r.ok) { setStatus(`edit refused: ${r.message}`, true); return false; }
    onState(r.state);
    return true;
  }

  function setStatus(text, bad = false) {
    const s = $("status");
    s.textContent = text;
    s.style.color = bad ? "var(--err)" : "";
  }

  // ---- state --------------------------------------------------------------------------------

  function onState(s) {
    // Several states may share a generation (an edit, then its image): diff against the last
    // state of the previous generation, so "rebuilt" tells what this update rebuilt.
    if (app.state && app.state.generation !== s.generation) app.base = app.state;
    const prev = app.base;
    app.state = s;
    $("scene").textContent = `${s.scene.split(/[\\/]/).pop()}  ${s.width}x${s.height}${s.edited ? "  (edited in page)" : ""}`;
    $("scene").title = s.scene;
    const err = $("error");
    err.hidden = !s.error;
    err.textContent = s.error ? `${s.error}\n(the last good image and probes stay until the file is fixed)` : "";
    fillLayers(s.layers ?? []);
    showTimings(s, prev);
    showLights(s.lights ?? []);
    showMaterials(s.materials ?? []);
    // Ask once per generation: repeated states must not restart (and so starve) the downloads.
    if (s.generation > app.requested) {
      app.requested = s.generation;
      loadLayer();
      refreshPins();
    }
    emit("state", s);
  }

  function fillLayers(layers) {
    const sel = $("layer");
    const have = [...sel.options].map((o) => o.value).join();
    if (have !== layers.join()) {
      sel.replaceChildren(...layers.map((n) => new Option(n, n)));
    }
    if (!layers.includes(app.layer)) app.layer = layers[0] ?? "beauty";
    sel.value = app.layer;
  }

  function showTimings(s, prev) {
    const box = $("timings");
    box.replaceChildren();
    const rebuilt = Object.entries(s.rebuilds ?? {})
      .filter(([k, n]) => n > (prev?.rebuilds?.[k] ?? 0))
      .map(([k, n]) => `${k} (${n} so far)`);
    const head = el("span", { class: "step rebuilt", "data-rebuilt": rebuilt.map((r) => r.split(" ")[0]).join(",") },
      prev ? `gen ${s.generation} rebuilt: ${rebuilt.length ? rebuilt.join(", ") : "nothing"}` : `gen ${s.generation}: first image`);
    box.append(head);
    let total = 0;
    for (const t of s.timings ?? []) {
      total += t.ms;
      box.append(el("span", { class: "step", "data-step": t.step, "data-ms": String(t.ms) }, `${t.step} ${t.ms.toFixed(1)} ms`));
    }
    if ((s.timings ?? []).length) box.append(el("span", { class: "step dim" }, `total ${total.toFixed(1)} ms`));
  }

  // ---- the image ----------------------------------------------------------------------------

  async function loadLayer() {
    const seq = ++app.loadSeq;
    try {
      const l = await transport.layer(app.layer);
      if (seq !== app.loadSeq) return; // a newer request was made meanwhile
      app.shown = Math.max(app.shown, l.generation);
      redraw(l);
      const g = $("generation");
      g.textContent = String(l.generation);
      g.dataset.generation = String(l.generation);
    } catch (e) {
      setStatus(String(e.message ?? e), true);
    }
  }

  async function loadPreview() {
    try {
      const l = await transport.preview();
      if (l.generation <= app.shown) return; // the full image is already here
      l.preview = true;
      redraw(l);
    } catch (_) { /* no preview (any more): the full image follows */ }
  }

  function redraw(l = View.current()) {
    if (!l) return;
    View.draw(l, app.exposure, $("clip").checked);
    View.drawOverlay(app.state, app.pins, $("arrows").checked);
    // The read-out is of the image now shown, even when the mouse has not moved since.
    if (app.hovered) showHover(app.hovered);
    emit("image", l);
  }

  // ---- pins ---------------------------------------------------------------------------------

  async function probePin(pin) {
    const generation = app.state?.generation;
    try {
      const [probe, arrows] = await Promise.all([transport.probe(pin.x, pin.y), transport.arrows(pin.x, pin.y)]);
      Object.assign(pin, { probe, arrows, generation, error: null });
    } catch (e) {
      pin.error = `probe failed: ${e.message ?? e}`;
    }
  }

  async function refreshPins() {
    await Promise.all(app.pins.map(probePin));
    showPins();
  }

  function showPins() {
    $("pins").replaceChildren(...app.pins.map((pin, k) => card(pin, k, pin.probe, () => {
      app.pins.splice(app.pins.indexOf(pin), 1);
      writeSettings();
      showPins();
    })));
    if (!app.pins.length) $("pins").append(el("div", { class: "dim" }, "no pinned pixel"));
    View.drawOverlay(app.state, app.pins, $("arrows").checked);
    emit("pins", app.pins);
  }

  async function addPin(x, y) {
    if (app.pins.some((p) => p.x === x && p.y === y)) return;
    if (app.pins.length >= MAX_PINS) app.pins.shift();
    const pin = { x, y };
    app.pins.push(pin);
    writeSettings();
    showPins();
    await probePin(pin);
    showPins();
  }

  // ---- lights and materials -----------------------------------------------------------------

  function showLights(lights) {
    const t = $("lights");
    t.replaceChildren(el("tr", {}, ...["#", "name", "kind", "mute", "solo"].map((h) => el("th", {}, h))));
    for (const l of lights) {
      const mute = el("input", { type: "checkbox", "data-light-mute": String(l.index) });
      mute.checked = l.muted;
      mute.addEventListener("change", () => edit({ light: l.index, muted: mute.checked }));
      const solo = el("input", { type: "checkbox", "data-light-solo": String(l.index) });
      solo.checked = l.solo;
      solo.addEventListener("change", () => edit({ solo: solo.checked ? l.index : null }));
      t.append(el("tr", {}, el("td", {}, String(l.index)), el("td", {}, l.name ?? "–"),
        el("td", {}, l.kind), el("td", {}, mute), el("td", {}, solo)));
    }
  }

  function showMaterials(materials) {
    const box = $("materials");
    // Rebuilding while the user types would eat the keystrokes: wait until the field is left.
    if (box.contains(root.getRootNode().activeElement) && box.dataset.names === materials.map((m) => m.name).join()) return;
    box.dataset.names = materials.map((m) => m.name).join();
    box.replaceChildren(...materials.map(materialCard));
  }

  function materialCard(m) {
    const card = el("div", { class: "mat", "data-material": m.name }, el("b", {}, m.name));
    for (const field of ["emission", "ambient", "diffuse", "specular", "k_spec", "k_trans"]) {
      const v = m[field];
      const values = Array.isArray(v) ? v : [v];
      const inputs = values.map((x, c) => el("input", { type: "number", step: "0.01", value: String(Number(x.toPrecision(6))), "data-field": field, "data-channel": String(c) }));
      const row = el("div", { class: "row" }, el("span", { class: "label" }, field), ...inputs);
      for (const input of inputs) {
        input.addEventListener("change", () => {
          const nums = inputs.map((i) => Number(i.value));
          if (nums.some((n) => !Number.isFinite(n))) { setStatus(`${m.name}.${field}: not a number`, true); return; }
          edit({ material: m.name, field, value: Array.isArray(v) ? nums : nums[0] });
        });
      }
      card.append(row);
    }
    return card;
  }

  // ---- wiring -------------------------------------------------------------------------------

  function hover(ev) {
    const p = View.pixelAt(ev);
    if (p) app.hovered = p;
    showHover(p);
  }

  function showHover(p) {
    const v = p && View.valueAt(p[0], p[1]);
    $("hover").textContent = v
      ? `${p[0]}, ${p[1]}   ${app.layer}   R ${v[0].toPrecision(6)}  G ${v[1].toPrecision(6)}  B ${v[2].toPrecision(6)}`
      : "hover the image for linear RGB; click to pin a pixel";
    if (p) $("hover").dataset.pixel = `${p[0]},${p[1]}`;
    const l = View.current();
    if (l) $("hover").dataset.generation = String(l.generation);
  }

  function setView(view) {
    app.view = view;
    root.dataset.view = view;
    for (const b of root.querySelectorAll("#tabs [data-view]")) b.setAttribute("aria-pressed", String(b.dataset.view === view));
    writeSettings();
    emit("view", view);
  }

  function connect() {
    return transport.subscribe({
      connected: () => setStatus("live"),
      disconnected: () => setStatus("disconnected: retrying…", true),
      state: onState,
      preview: loadPreview,
    });
  }

  function init() {
    readSettings();
    if (transport.exportHref) $("export").setAttribute("href", transport.exportHref); else $("export").hidden = true;
    $("exposure").value = String(app.exposure);
    $("exposure-value").textContent = (app.exposure >= 0 ? "+" : "") + app.exposure.toFixed(2);
    $("exposure").addEventListener("input", () => {
      app.exposure = Number($("exposure").value);
      $("exposure-value").textContent = (app.exposure >= 0 ? "+" : "") + app.exposure.toFixed(2);
      writeSettings();
      redraw();
    });
    $("layer").addEventListener("change", () => { app.layer = $("layer").value; writeSettings(); loadLayer(); });
    $("clip").addEventListener("change", () => redraw());
    $("arrows").addEventListener("change", () => redraw());
    $("reset").addEventListener("click", () => edit({ reset: true }));
    for (const b of root.querySelectorAll("#tabs [data-view]")) b.addEventListener("click", () => setView(b.dataset.view));
    setView(app.view);
    View.canvas.addEventListener("mousemove", hover);
    View.canvas.addEventListener("click", (ev) => { const p = View.pixelAt(ev); if (p) addPin(p[0], p[1]); });
    showPins();
  }

  init();
  // What the 3D view uses of the app: its state, pins and image, its edits, and its events.
  const view3d = mount3d(root, {
    state: () => app.state,
    pins: () => app.pins,
    viewMode: () => app.view,
    on: (type, fn) => events.addEventListener(type, (e) => fn(e.detail)),
    probe: (x, y) => transport.probe(x, y),
    sceneGlb: () => transport.sceneGlb(),
    addPin, edit, setStatus,
    imageCanvas: View.canvas,
  });
  transport.state().then(onState, (e) => setStatus(String(e.message ?? e), true));
  const unsubscribe = connect();

  return {
    view: View, view3d, edit, addPin, setView,
    state: () => app.state,
    pins: () => app.pins,
    /** Stops the updates, frees the 3D view's WebGL context and empties `root`. */
    unmount() {
      unsubscribe();
      view3d.dispose();
      root.replaceChildren();
    },
  };
}
