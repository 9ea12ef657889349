// The 3D view's entry: made the first time the app shows it (no WebGL context before), fed
// the app's state, pins and image through its events. It returns the hook the host keeps
// (the page makes it `window.lumen3d` for scripts and the browser tests): projections,
// pixels read back, handles.
import * as THREE from "three";
import { Stage } from "./stage.js";

/**
 * The 3D view of the app mounted on `root`. `page`: what it uses of the app: state(), pins(),
 * viewMode(), on(type, fn) for "view", "state", "pins" and "image", probe(x, y), sceneGlb(),
 * addPin(x, y), edit(body), setStatus(text, bad) and imageCanvas.
 */
export function mount3d(root, page) {
  let stage = null;
  let disposed = false;

  function ensure() {
    if (stage) return stage;
    stage = new Stage(page, root.querySelector("#stage3d"));
    root.querySelector("#from-camera").addEventListener("click", () => stage.viewFromCamera());
    root.querySelector("#orbit-view").addEventListener("click", () => stage.orbitView());
    if (page.state()) stage.onState(page.state());
    return stage;
  }

  function shown() {
    return !disposed && page.viewMode() !== "image";
  }

  page.on("view", () => { if (shown()) ensure().resize(); });
  page.on("state", (s) => { if (stage) stage.onState(s); else if (shown()) ensure(); });
  page.on("pins", () => stage?.onPins(page.pins()));
  page.on("image", () => stage?.onImage());
  if (shown()) ensure();

  /** Client (CSS) coordinates of world point `p` in the 3D view. */
  function clientOf(p) {
    stage.camera.updateMatrixWorld(); // as the camera is now, drawn or not
    const v = new THREE.Vector3(...p).project(stage.camera);
    const r = stage.canvas.getBoundingClientRect();
    return [r.left + ((v.x + 1) / 2) * r.width, r.top + ((1 - v.y) / 2) * r.height];
  }

  return {
    /** Frees the WebGL context and stops watching the stage's size (the app is unmounted). */
    dispose() {
      disposed = true;
      stage?.dispose();
      stage = null;
    },
    /** Resolves once the 3D view exists and its geometry has loaded (or failed to). */
    async ready() {
      ensure();
      while (!stage.loading) await new Promise((r) => setTimeout(r, 20));
      await stage.loading;
      stage.renderNow();
      return this.info();
    },
    info: () => ({
      objects: stage.geometry.objects.filter(Boolean).map((o) => ({ index: o.index, name: o.name, material: o.material, kind: o.kind })),
      lights: stage.gizmos.handles.map((h) => h.userData),
      fromCamera: stage.fromCamera,
      camera: { position: stage.camera.position.toArray(), target: stage.controls.target.toArray(), fov: stage.camera.fov },
      bounds: stage.bounds,
      webgl2: stage.renderer.capabilities.isWebGL2 !== false && stage.renderer.getContext() instanceof WebGL2RenderingContext,
    }),
    /** Where world point `p` falls in the 3D view, in image pixels (as the 2D image is measured). */
    project(p) {
      stage.camera.updateMatrixWorld();
      const v = new THREE.Vector3(...p).project(stage.camera);
      const [w, h] = stage.imageSize();
      return [((v.x + 1) / 2) * w, ((1 - v.y) / 2) * h];
    },
    clientOf,
    /** Client coordinates of light `index`'s handle ("position", or a spot's "target"). */
    handleClient(index, part = "position") {
      const h = stage.gizmos.handles.find((x) => x.userData.light === index && x.userData.part === part);
      return h ? clientOf(h.getWorldPosition(new THREE.Vector3()).toArray()) : null;
    },
    /** What is under client point (x, y): { object, point } or { light, part }, or null. */
    pick(x, y) {
      const hit = stage.pointer.pick(x, y);
      if (!hit) return null;
      return hit.handle ? { ...hit.handle.userData } : { object: hit.object.index, point: hit.point.toArray() };
    },
    viewFromCamera: () => stage.viewFromCamera(),
    orbitView: () => stage.orbitView(),
    lookFrom: (eye, target) => stage.lookFrom(eye, target, stage.state?.camera?.up),
    lastClick: () => stage.actions.lastClick,
    /** The pins' vectors as drawn: { pin, kind: camera|n|ld|dr|shadow, light, from, to, case, dashed }. */
    vectors: () => stage.vectors.drawn,
    /** Object indices highlighted as occluders. */
    occluders: () => [...stage.geometry.occluders],
    /** Renders now and reads the drawing buffer: painted (non-background) pixels and colours. */
    stats() {
      stage.renderNow();
      const gl = stage.renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      const bg = new THREE.Color(stage.scene.background).getRGB(new THREE.Color(), THREE.SRGBColorSpace);
      const back = [bg.r, bg.g, bg.b].map((c) => Math.round(c * 255));
      let painted = 0;
      const colours = new Set();
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - back[0]) + Math.abs(px[i + 1] - back[1]) + Math.abs(px[i + 2] - back[2]) > 6) painted++;
        colours.add((px[i] >> 3) << 10 | (px[i + 1] >> 3) << 5 | (px[i + 2] >> 3));
      }
      return { width: w, height: h, painted, colours: colours.size, background: back };
    },
    /** The drawing buffer's RGBA at image pixel (x, y)'s centre. */
    pixel(x, y) {
      stage.renderNow();
      const gl = stage.renderer.getContext();
      const [w, h] = stage.imageSize();
      const bx = Math.floor(((x + 0.5) * gl.drawingBufferWidth) / w);
      const by = gl.drawingBufferHeight - 1 - Math.floor(((y + 0.5) * gl.drawingBufferHeight) / h);
      const out = new Uint8Array(4);
      gl.readPixels(bx, by, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return Array.from(out);
    },
  };
}
