// What the mouse does in the 3D view, once Pointer has told a hover, a click and a drag apart:
// the hover read-out, pinning the pixel that sees a clicked point (when the render camera
// sees it there), and moving a light or turning a spot's axis by one in-memory edit.
import * as cam from "./camera-model.js";

export class Actions {
  constructor(stage) {
    this.stage = stage;
    this.lastClick = null; // { point, object, pixel, pinned, reason } of the last click
  }

  hover(hit) {
    const out = this.stage.el.querySelector(".hover3d");
    this.stage.geometry.setHovered(hit?.object?.index ?? null);
    if (hit?.handle) {
      const l = this.stage.state.lights[hit.handle.userData.light];
      out.textContent = `light ${l.index} ${l.name ?? ""} (${l.kind})  ${hit.handle.userData.part === "target" ? "drag to turn its axis" : "drag to move it"}`;
    } else if (hit?.object) {
      const o = hit.object;
      const p = hit.point.toArray().map((x) => x.toFixed(3)).join(", ");
      out.textContent = `${o.name ?? `object ${o.index}`} (${o.kind ?? "?"}, #${o.index})  material ${o.material ?? "–"}   at ${p}`;
      out.dataset.object = String(o.index);
    } else {
      out.textContent = "drag to orbit, right-drag to pan, wheel to zoom; click a surface to pin its pixel";
      delete out.dataset.object;
    }
    this.stage.requestRender();
  }

  /**
   * A click on object `o` at world point `p`: the pixel whose centre ray sees that point is
   * pinned, if the render camera sees it there (the probe of that pixel hits the same object
   * at the same depth); otherwise the read-out says why not.
   */
  async click(o, p) {
    this.stage.geometry.setSelected(o.index);
    this.stage.requestRender();
    const s = this.stage.state;
    const f = cam.frame(s.camera, s.width, s.height);
    const at = cam.project(f, p);
    const click = (this.lastClick = { point: p, object: o.index, pixel: at.pixel, pinned: false, reason: null });
    const say = (reason) => { click.reason = reason; this.stage.page.setStatus(reason, true); };
    if (!at.pixel) return say(`${o.name ?? "that point"}: outside the render camera's image`);
    const [x, y] = at.pixel;
    let probe;
    try {
      probe = await this.stage.page.probe(x, y);
    } catch (e) {
      return say(`probe of ${x}, ${y} failed: ${e.message ?? e}`);
    }
    // The glTF's spheres are tessellated and the pixel is a footprint: allow a few pixels' size.
    const tolerance = 3 * cam.pixelSize(f, at.depth) + 1e-3 * this.stage.bounds.size;
    const depth = cam.vec.dist(p, s.camera.eye);
    if (!probe.hit || probe.hit.object_index !== o.index || Math.abs(probe.hit.t - depth) > Math.max(tolerance, 0.01 * depth)) {
      return say(`pixel ${x}, ${y} sees ${probe.hit ? probe.hit.object : "the background"} there, not this point of ${o.name ?? "the object"}`);
    }
    click.pinned = true;
    this.stage.page.setStatus(`pinned ${x}, ${y} from the 3D view`);
    await this.stage.page.addPin(x, y);
  }

  /** A handle dragged to `p` (not yet sent): move its gizmo to show where it goes. */
  dragged(handle, p) {
    if (handle.userData.part === "position") {
      // The whole light moves (a spot's cone and handle too): its gizmo is in world coordinates.
      handle.parent.position.set(...cam.vec.sub(p, handle.position.toArray()));
    } else {
      handle.position.set(...p);
    }
    this.stage.requestRender();
  }

  /** A handle let go at `p`: one edit, the position or (a spot's target) the axis. */
  async dropped(handle, p) {
    const { light, part } = handle.userData;
    const l = this.stage.state.lights[light];
    if (part === "target") {
      const axis = cam.vec.sub(p, l.position);
      if (Math.hypot(...axis) > 0) await this.stage.page.edit({ light, field: "direction", value: axis });
    } else {
      await this.stage.page.edit({ light, field: "position", value: p });
    }
    // Accepted or refused, the gizmos show the light as the server now has it.
    this.stage.onState(this.stage.page.state());
  }
}
