// The mouse in the 3D view: hover names the object (and its material) or light under the
// cursor; a click on a surface asks the view to pin the pixel that sees that point; a drag of
// a point or spot light's ball moves the light in the plane facing the view, a drag of a
// spot's target handle turns its axis, each sent as one edit when the button is let go.
// Orbit, pan and zoom are OrbitControls', switched off while a handle is held.
import * as THREE from "three";

const CLICK_SLOP = 4; // CSS px a press may travel and still be a click

export class Pointer {
  /** `view`: the Stage (canvas, camera, controls, geometry, gizmos); `actions`: what a hover, click or drag does. */
  constructor(view, actions) {
    this.view = view;
    this.actions = actions;
    this.raycaster = new THREE.Raycaster();
    this.drag = null; // { handle, plane, offset, moved, position }
    this.press = null; // { x, y } of a press that may become a click
    const c = view.canvas;
    // Registered before OrbitControls' own listener, so a grab can switch orbiting off first.
    c.addEventListener("pointerdown", (e) => this.down(e));
    c.addEventListener("pointermove", (e) => this.move(e));
    c.addEventListener("pointerup", (e) => this.up(e));
    c.addEventListener("pointerleave", () => { if (!this.drag) this.actions.hover(null); });
  }

  /** The ray under client point (x, y). */
  ray(x, y) {
    const r = this.view.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - r.left) / r.width) * 2 - 1, 1 - ((y - r.top) / r.height) * 2);
    // The camera may have moved since the last frame was drawn (which is when three.js
    // updates its matrices).
    this.view.camera.updateMatrixWorld();
    this.raycaster.setFromCamera(ndc, this.view.camera);
    return this.raycaster;
  }

  /** What is under client point (x, y): a light handle first (they are drawn on top), else a surface. */
  pick(x, y) {
    const rc = this.ray(x, y);
    const handle = rc.intersectObjects(this.view.gizmos.handles, false)[0];
    if (handle) return { handle: handle.object, point: handle.point };
    const hit = rc.intersectObjects(this.view.geometry.pickables(), false)[0];
    if (hit) return { object: this.view.geometry.objectOf(hit.object), point: hit.point };
    return null;
  }

  down(e) {
    if (e.button !== 0) return;
    const hit = this.pick(e.clientX, e.clientY);
    if (hit?.handle) {
      // Move in the plane through the handle that faces the view; keep where it was grabbed.
      const normal = this.view.camera.getWorldDirection(new THREE.Vector3());
      const centre = hit.handle.getWorldPosition(new THREE.Vector3());
      const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(normal, centre);
      const grab = this.ray(e.clientX, e.clientY).ray.intersectPlane(plane, new THREE.Vector3()) ?? centre.clone();
      this.drag = { handle: hit.handle, plane, offset: centre.clone().sub(grab), moved: false, position: centre };
      this.view.controls.enabled = false;
      this.view.canvas.setPointerCapture?.(e.pointerId);
      return;
    }
    this.press = { x: e.clientX, y: e.clientY };
  }

  move(e) {
    const d = this.drag;
    if (d) {
      const p = this.ray(e.clientX, e.clientY).ray.intersectPlane(d.plane, new THREE.Vector3());
      if (!p) return;
      d.position = p.add(d.offset);
      d.moved = true;
      this.actions.dragged(d.handle, d.position.toArray());
      return;
    }
    if (this.press && Math.hypot(e.clientX - this.press.x, e.clientY - this.press.y) > CLICK_SLOP) this.press = null;
    // One pick per frame at most: a pick tests every triangle, and moves come faster.
    this.hoverAt = [e.clientX, e.clientY];
    this.hoverFrame ||= requestAnimationFrame(() => {
      this.hoverFrame = 0;
      if (!this.drag) this.actions.hover(this.pick(...this.hoverAt));
    });
  }

  up(e) {
    const d = this.drag;
    if (d) {
      this.drag = null;
      this.view.controls.enabled = true;
      this.view.canvas.releasePointerCapture?.(e.pointerId);
      if (d.moved) this.actions.dropped(d.handle, d.position.toArray());
      return;
    }
    const press = this.press;
    this.press = null;
    if (!press || Math.hypot(e.clientX - press.x, e.clientY - press.y) > CLICK_SLOP) return;
    const hit = this.pick(e.clientX, e.clientY);
    if (hit?.object) this.actions.click(hit.object, hit.point.toArray());
  }
}
