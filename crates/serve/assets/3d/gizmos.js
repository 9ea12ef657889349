// The lights and the render camera as gizmos, from /api/state: a point light is a small ball,
// a spot a ball with the cone of its cutoff angle along its axis and a target handle on the
// axis, a directional light parallel arrows; each in its own colour (grey when muted). The
// camera is its frustum out to its image plane, the image on it.
import * as THREE from "three";
import { arrow, ball, clear, segments } from "./lines.js";
import * as cam from "./camera-model.js";

const { add, scale, sub, unit, cross, dist } = cam.vec;

/** A light's colour for its gizmo: its own, brightest channel at 1 (grey when muted). */
export function lightColour(light) {
  if (light.muted || !light.color) return new THREE.Color(0x777777);
  const peak = Math.max(...light.color, 1e-9);
  return new THREE.Color().setRGB(...light.color.map((c) => c / peak), THREE.SRGBColorSpace);
}

/** Where a spot's target handle sits: on its axis, `reach` from the light. */
export function spotTarget(light, reach) {
  return add(light.position, scale(unit(light.direction), reach));
}

export class Gizmos {
  constructor() {
    this.root = new THREE.Group();
    this.root.name = "gizmos";
    this.handles = []; // meshes a drag may grab: userData { light, part: "position" | "target" }
    this.frustum = new THREE.Group();
    this.imageTexture = null;
  }

  /** Rebuilds every gizmo around the scene's `centre` and radius `size`; `imageCanvas` is the 2D image. */
  update(state, centre, size, imageCanvas) {
    clear(this.root);
    this.centre = centre;
    this.size = size;
    this.handles = [];
    for (const light of state.lights ?? []) this.root.add(this.light(light, size));
    this.frustum = this.camera(state, imageCanvas);
    this.root.add(this.frustum);
  }

  light(light, size) {
    const group = new THREE.Group();
    group.name = `light ${light.index}`;
    const colour = lightColour(light);
    const r = size * 0.035;
    if (light.kind === "directional") {
      const d = unit(light.direction);
      // Five parallel arrows falling along the direction, over the middle of the scene.
      const side = unit(Math.abs(d[1]) < 0.9 ? cross(d, [0, 1, 0]) : cross(d, [1, 0, 0]));
      const other = cross(d, side);
      const start = add(this.centre ?? [0, 0, 0], scale(d, -size * 1.3));
      for (const [a, b] of [[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]]) {
        const o = add(start, add(scale(side, a * size * 0.22), scale(other, b * size * 0.22)));
        group.add(arrow(o, add(o, scale(d, size * 0.55)), { color: colour, width: 2.5, head: size * 0.08 }));
      }
      return group;
    }
    const handle = ball(light.position, r, colour, { onTop: true });
    handle.userData = { light: light.index, part: "position" };
    this.handles.push(handle);
    group.add(handle);
    if (light.kind === "spot") {
      const reach = size * 0.45;
      const axis = unit(light.direction);
      const cutoff = ((light.cutoff ?? 30) * Math.PI) / 180;
      const radius = reach * Math.tan(Math.min(cutoff, (89 * Math.PI) / 180));
      const cone = new THREE.Mesh(
        new THREE.ConeGeometry(radius, reach, 32, 1, true),
        new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.16, side: THREE.DoubleSide, depthWrite: false }),
      );
      // ConeGeometry's apex is at +height/2 on +Y: turn +Y to -axis, then centre it on the axis.
      cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3(...axis).negate());
      cone.position.set(...add(light.position, scale(axis, reach / 2)));
      cone.raycast = () => {};
      group.add(cone);
      const rim = new THREE.LineSegments(new THREE.EdgesGeometry(cone.geometry, 1), new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.7 }));
      rim.quaternion.copy(cone.quaternion);
      rim.position.copy(cone.position);
      rim.raycast = () => {};
      group.add(rim);
      const target = spotTarget(light, reach);
      group.add(segments([light.position, target], { color: colour, width: 1.5, dashed: true, dash: size * 0.03 }));
      const t = ball(target, r * 0.7, colour, { onTop: true, opacity: 0.85 });
      t.userData = { light: light.index, part: "target", reach };
      this.handles.push(t);
      group.add(t);
    }
    return group;
  }

  /** The render camera: eye, the four corners of the image at the look-at distance, the image. */
  camera(state, imageCanvas) {
    const group = new THREE.Group();
    group.name = "render camera";
    const c = state.camera;
    if (!c) return group;
    const f = cam.frame(c, state.width, state.height);
    // The image plane at the look-at distance, or nearer when that would fill the scene.
    const d = Math.min(dist(c.eye, c.look_at), (this.size ?? 1) * 0.45);
    const centre = add(c.eye, scale(f.w, -d));
    const hx = scale(f.u, d * f.h * f.aspect), hy = scale(f.v, d * f.h);
    const corners = [add(add(centre, hx), hy), add(sub(centre, hx), hy), sub(sub(centre, hx), hy), sub(add(centre, hx), hy)];
    const white = new THREE.Color(0xd8d8d8);
    const pts = [];
    for (let k = 0; k < 4; k++) pts.push(c.eye, corners[k], corners[k], corners[(k + 1) % 4]);
    // The "up" notch over the top edge, as camera gizmos draw it.
    const top = add(centre, scale(hy, 1.18));
    pts.push(corners[0], top, top, corners[1]);
    group.add(segments(pts, { color: white, width: 1.5, pairs: true }));
    if (imageCanvas) {
      if (!this.imageTexture || this.imageTexture.image !== imageCanvas) {
        this.imageTexture = new THREE.CanvasTexture(imageCanvas);
        this.imageTexture.colorSpace = THREE.SRGBColorSpace;
      }
      this.imageTexture.needsUpdate = true;
      const plane = new THREE.Mesh(
        new THREE.PlaneGeometry(2 * d * f.h * f.aspect, 2 * d * f.h),
        new THREE.MeshBasicMaterial({ map: this.imageTexture, transparent: true, opacity: 0.8, side: THREE.DoubleSide, depthWrite: false }),
      );
      plane.position.set(...centre);
      // The plane's +X along u, +Y along v, facing back along w (towards the eye).
      plane.quaternion.setFromRotationMatrix(new THREE.Matrix4().makeBasis(new THREE.Vector3(...f.u), new THREE.Vector3(...f.v), new THREE.Vector3(...f.w)));
      plane.raycast = () => {};
      group.add(plane);
    }
    return group;
  }

  /** Marks the image on the image plane as changed. */
  imageChanged() {
    if (this.imageTexture) this.imageTexture.needsUpdate = true;
  }
}
