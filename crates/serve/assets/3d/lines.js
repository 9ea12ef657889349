// Drawing pieces for the 3D view: wide segments and arrows (three's Line2, so a line is a few
// pixels wide in the software renderer too), dashed and faded as the 2D overlay draws a
// vector it cannot deliver; markers. Sizes are in world units given by the caller.
import * as THREE from "three";
import { LineSegments2 } from "three/addons/lines/LineSegments2.js";
import { LineSegmentsGeometry } from "three/addons/lines/LineSegmentsGeometry.js";
import { LineMaterial } from "three/addons/lines/LineMaterial.js";

/** The faded look of a blocked vector (the 2D overlay's 0.45 alpha and dash). */
export const FADED = 0.45;

/**
 * A polyline through `points` ([x, y, z] arrays, taken in pairs when `pairs`): { color, width
 * (CSS px), dashed, dash (world units), opacity, onTop (drawn over the scene) }.
 */
export function segments(points, { color, width = 2, dashed = false, dash = 0.05, opacity = 1, onTop = false, pairs = false }) {
  const flat = [];
  if (pairs) for (const p of points) flat.push(...p);
  else for (let k = 0; k + 1 < points.length; k++) flat.push(...points[k], ...points[k + 1]);
  const geometry = new LineSegmentsGeometry();
  geometry.setPositions(flat);
  const material = new LineMaterial({
    color, linewidth: width, dashed, dashSize: dash, gapSize: dash * 0.7,
    transparent: opacity < 1, opacity, depthTest: !onTop,
  });
  const line = new LineSegments2(geometry, material);
  if (dashed) line.computeLineDistances();
  if (onTop) line.renderOrder = 10;
  line.raycast = () => {}; // lines are never picked
  return line;
}

/** An arrow from `from` to `to` with a cone head of length `head` (world units). */
export function arrow(from, to, style) {
  const group = new THREE.Group();
  const a = new THREE.Vector3(...from), b = new THREE.Vector3(...to);
  const dir = b.clone().sub(a);
  const length = dir.length();
  if (!(length > 0)) return group;
  dir.divideScalar(length);
  const head = Math.min(style.head, length * 0.5);
  const neck = b.clone().addScaledVector(dir, -head);
  group.add(segments([from, neck.toArray()], style));
  const cone = new THREE.Mesh(
    new THREE.ConeGeometry(head * 0.38, head, 12),
    new THREE.MeshBasicMaterial({ color: style.color, transparent: (style.opacity ?? 1) < 1, opacity: style.opacity ?? 1, depthTest: !style.onTop }),
  );
  cone.position.copy(neck).addScaledVector(dir, head / 2);
  cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir);
  if (style.onTop) cone.renderOrder = 10;
  cone.raycast = () => {};
  group.add(cone);
  return group;
}

/** A small solid ball at `p` (a pin's hit point, a light's handle). */
export function ball(p, radius, color, { onTop = false, opacity = 1 } = {}) {
  const mesh = new THREE.Mesh(
    new THREE.SphereGeometry(radius, 16, 10),
    new THREE.MeshBasicMaterial({ color, depthTest: !onTop, transparent: opacity < 1, opacity }),
  );
  mesh.position.set(...p);
  if (onTop) mesh.renderOrder = 11;
  return mesh;
}

/** A cross of three short bars at `p` (where a shadow ray meets its occluder). */
export function cross(p, size, color) {
  const s = size / 2;
  const pts = [[s, s, s], [-s, -s, -s], [s, -s, s], [-s, s, -s], [-s, s, s], [s, -s, -s], [s, s, -s], [-s, -s, s]]
    .map((d) => [p[0] + d[0], p[1] + d[1], p[2] + d[2]]);
  return segments(pts, { color, width: 3, pairs: true, onTop: true });
}

/** Frees the GPU resources of everything under `root` and empties it. */
export function clear(root) {
  for (const child of [...root.children]) {
    child.traverse((o) => {
      o.geometry?.dispose();
      const m = o.material;
      if (m) for (const x of Array.isArray(m) ? m : [m]) { x.map?.dispose?.(); x.dispose(); }
    });
    root.remove(child);
  }
}
