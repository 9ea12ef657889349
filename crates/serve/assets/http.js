// The page's transport: the one object through which the app (app.js) talks to `lumen serve`,
// over fetch on /api/* and server-sent events on /events. A notebook widget gives the app
// another object with the same methods, over its own channel. Paths are relative to `base`.

/**
 * The transport over HTTP. Every method but `subscribe` returns a promise:
 * - `state()`: the state JSON; `probe(x, y)`, `arrows(x, y)`: a pixel's probe and 2D arrows;
 * - `layer(name)`, `preview()`: an image as { width, height, data: Float32Array (RGB), generation };
 * - `edit(body)`: { ok: true, state } when the server took the edit, { ok: false, message } when not;
 * - `sceneGlb()`: the edited scene as a glTF binary (ArrayBuffer);
 * - `subscribe({ connected, disconnected, state, preview })`: calls them as the server speaks
 *   (`state` only with a state that differs from the last one); returns the function that stops it.
 * `exportHref` is where the edited scene downloads as RON.
 */
export function httpTransport(base = "") {
  const at = (path) => `${base}${path}`;

  async function getJson(url) {
    const r = await fetch(url, { cache: "no-store" });
    if (!r.ok) throw new Error(`${r.status}: ${await r.text()}`);
    return r.json();
  }

  /** A layer (`/api/layer?name=` or `/api/preview`): little-endian f32 RGB, its size in headers. */
  async function getLayer(url) {
    const r = await fetch(url, { cache: "no-store" });
    if (!r.ok) throw new Error(`${url}: ${r.status} ${await r.text()}`);
    const width = Number(r.headers.get("X-Width"));
    const height = Number(r.headers.get("X-Height"));
    const buf = await r.arrayBuffer();
    if (buf.byteLength !== width * height * 12) throw new Error(`${url}: ${buf.byteLength} bytes for ${width}x${height}`);
    // The body is little-endian f32; a DataView keeps that true on any host.
    const dv = new DataView(buf);
    const data = new Float32Array(width * height * 3);
    for (let i = 0; i < data.length; i++) data[i] = dv.getFloat32(i * 4, true);
    return { width, height, data, generation: Number(r.headers.get("X-Generation")) };
  }

  return {
    state: () => getJson(at("api/state")),
    probe: (x, y) => getJson(at(`api/probe?x=${x}&y=${y}`)),
    arrows: (x, y) => getJson(at(`api/arrows?x=${x}&y=${y}`)),
    layer: (name) => getLayer(at(`api/layer?name=${encodeURIComponent(name)}`)),
    preview: () => getLayer(at("api/preview")),
    async edit(body) {
      const r = await fetch(at("api/edit"), { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
      if (!r.ok) return { ok: false, message: await r.text() };
      return { ok: true, state: await r.json() };
    },
    async sceneGlb() {
      const url = at("api/scene.glb");
      const r = await fetch(url, { cache: "no-store" });
      if (!r.ok) throw new Error(`${url}: ${r.status} ${await r.text()}`);
      return r.arrayBuffer();
    },
    exportHref: at("api/export.ron"),
    subscribe(on) {
      const es = new EventSource(at("events"));
      es.addEventListener("open", () => on.connected());
      es.addEventListener("error", () => on.disconnected());
      let last = "";
      es.addEventListener("state", (ev) => {
        if (ev.data === last) return; // nothing new: the app keeps its DOM (and any focused input)
        last = ev.data;
        on.state(JSON.parse(ev.data));
      });
      es.addEventListener("preview", () => on.preview());
      return () => es.close();
    },
  };
}
