// The notebook inspector's front end (an anywidget module): `lumen serve`'s app (app.js),
// mounted in a shadow root of the output cell, talking to the kernel over the widget's comm
// instead of HTTP. The app's modules and three.js are not copied here: the kernel sends the
// page's own files (built into lumen_rt's native module from crates/serve/assets) once per
// browser page, and they are imported from blob URLs, their import specifiers pointed at each
// other's blobs, as the page's import map points `three` at the vendored build.

/** Where the page's import map sends a bare specifier; `null` for a relative one. */
function bare(spec) {
  if (spec === "three") return "vendor/three/build/three.module.min.js";
  if (spec.startsWith("three/addons/")) return `vendor/three/examples/jsm/${spec.slice("three/addons/".length)}`;
  return null;
}

/** The file a specifier in the file at `from` names (paths relative to the assets folder). */
function resolve(from, spec) {
  const mapped = bare(spec);
  if (mapped) return mapped;
  const parts = from.split("/").slice(0, -1);
  for (const seg of spec.split("/")) {
    if (seg === "..") parts.pop();
    else if (seg !== ".") parts.push(seg);
  }
  return parts.join("/");
}

// `from "x"`, `from'x'`, `import "x"`: the static import and re-export specifiers.
const SPECIFIER = /(\bfrom\s*|\bimport\s*)(["'])([^"'\n]+)\2/g;

/**
 * Blob URLs of the files (path → text), each module's imports rewritten to its deps' URLs.
 * The page's modules import no cycle; a match that would close one is in a comment (three's
 * addons quote their own import line in their doc comments) and is left as it is.
 */
function link(files) {
  const urls = new Map();
  const visiting = new Set();
  function url(path) {
    if (urls.has(path)) return urls.get(path);
    visiting.add(path);
    const text = files.get(path).replace(SPECIFIER, (all, head, q, spec) => {
      const dep = resolve(path, spec);
      return files.has(dep) && !visiting.has(dep) ? `${head}${q}${url(dep)}${q}` : all;
    });
    const u = URL.createObjectURL(new Blob([text], { type: "text/javascript" }));
    visiting.delete(path);
    urls.set(path, u);
    return u;
  }
  return url;
}

/** A request/answer channel over the comm: `call(method, args)` resolves with {value, buffers}. */
function channel(model) {
  let next = 1;
  const waiting = new Map();
  const listeners = new Set();
  function onMessage(msg, buffers) {
    if (msg && msg.id !== undefined && waiting.has(msg.id)) {
      const { resolve, reject } = waiting.get(msg.id);
      waiting.delete(msg.id);
      if (msg.ok) resolve({ value: msg.value, buffers: buffers ?? [] });
      else reject(new Error(msg.message));
    } else if (msg && msg.event) {
      for (const fn of listeners) fn(msg);
    }
  }
  model.on("msg:custom", onMessage);
  return {
    call(method, args = {}) {
      const id = next++;
      return new Promise((resolve, reject) => {
        waiting.set(id, { resolve, reject });
        model.send({ id, method, args });
      });
    },
    listen(fn) { listeners.add(fn); return () => listeners.delete(fn); },
    close() {
      model.off("msg:custom", onMessage);
      for (const { reject } of waiting.values()) reject(new Error("the inspector was closed"));
      waiting.clear();
    },
  };
}

/** A buffer of a comm message (a DataView, ArrayBuffer or typed array) as a DataView. */
function view(buf) {
  if (buf instanceof DataView) return buf;
  if (buf instanceof ArrayBuffer) return new DataView(buf);
  return new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
}

/** The transport app.js takes (the methods of http.js), answered by the kernel. */
function commTransport(ch) {
  async function layer(method, args) {
    const { value, buffers } = await ch.call(method, args);
    const dv = view(buffers[0]);
    const data = new Float32Array(value.width * value.height * 3);
    for (let i = 0; i < data.length; i++) data[i] = dv.getFloat32(i * 4, true);
    return { width: value.width, height: value.height, data, generation: value.generation };
  }
  const json = async (method, args) => (await ch.call(method, args)).value;
  return {
    state: () => json("state"),
    probe: (x, y) => json("probe", { x, y }),
    arrows: (x, y) => json("arrows", { x, y }),
    layer: (name) => layer("layer", { name }),
    preview: () => Promise.reject(new Error("no preview")),
    async edit(body) {
      try {
        return { ok: true, state: await json("edit", { body }) };
      } catch (e) {
        return { ok: false, message: String(e.message ?? e) };
      }
    },
    async sceneGlb() {
      const dv = view((await ch.call("scene_glb")).buffers[0]);
      return dv.buffer.slice(dv.byteOffset, dv.byteOffset + dv.byteLength);
    },
    exportHref: null,
    subscribe(on) {
      on.connected();
      let last = "";
      return ch.listen((msg) => {
        if (msg.event !== "state") return;
        const text = JSON.stringify(msg.state);
        if (text === last) return;
        last = text;
        on.state(msg.state);
      });
    },
  };
}

/** The page's files, linked once per browser page (every inspector shares the modules). */
function modules(ch, key) {
  const cache = (globalThis.__lumenInspector ??= new Map());
  if (!cache.has(key)) {
    cache.set(key, ch.call("files").then(({ value, buffers }) => {
      const decoder = new TextDecoder();
      const files = new Map(value.map((path, i) => [path, decoder.decode(view(buffers[i]))]));
      const url = link(files);
      return import(url("app.js")).then((app) => ({ mount: app.mount, css: files.get("app.css") }));
    }));
  }
  return cache.get(key);
}

/** The settings store of an inspector: its widget's synced `pins`, `layer` and `view`. */
function modelSettings(model) {
  let exposure = 0;
  return {
    read: () => ({ pins: model.get("pins"), layer: model.get("layer"), view: model.get("view"), exposure }),
    write(s) {
      exposure = s.exposure;
      const pins = s.pins.map(([x, y]) => [x, y]);
      if (JSON.stringify(pins) !== JSON.stringify(model.get("pins"))) model.set("pins", pins);
      if (s.layer !== model.get("layer")) model.set("layer", s.layer);
      if (s.view !== model.get("view")) model.set("view", s.view);
      model.save_changes();
    },
  };
}

async function render({ model, el }) {
  const ch = channel(model);
  const host = document.createElement("div");
  host.className = "lumen-inspector";
  el.append(host);
  const shadow = host.attachShadow({ mode: "open" });
  let app = null;
  let closed = false;
  const settings = modelSettings(model);
  let loaded;
  try {
    loaded = await modules(ch, model.get("_files_key"));
  } catch (e) {
    host.textContent = `lumen inspector: ${e.message ?? e}`;
    return () => ch.close();
  }
  if (closed) return () => {};
  const style = document.createElement("style");
  style.textContent = loaded.css;
  const root = document.createElement("div");
  shadow.append(style, root);
  const start = () => {
    app = loaded.mount(root, commTransport(ch), { settings });
    // Hooks for the notebook tests (tests/browser), as page.js sets them on the page.
    host.lumen = app;
  };
  start();
  // Pins, layer or view set from Python: the app reads its settings when mounted.
  const fromPython = () => {
    const s = settings.read();
    const pins = JSON.stringify(app.pins().map((p) => [p.x, p.y]));
    if (pins === JSON.stringify(s.pins) && s.view === root.dataset.view && s.layer === root.querySelector("#layer")?.value) return;
    if (pins === JSON.stringify(s.pins) && s.layer === root.querySelector("#layer")?.value) { app.setView(s.view); return; }
    app.unmount();
    start();
  };
  model.on("change:pins", fromPython);
  model.on("change:layer", fromPython);
  model.on("change:view", fromPython);
  return () => {
    closed = true;
    model.off("change:pins", fromPython);
    model.off("change:layer", fromPython);
    model.off("change:view", fromPython);
    app?.unmount();
    ch.close();
  };
}

export default { render };
