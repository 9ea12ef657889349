// The render camera of the scene contract (shared/scene-format.md §2), in plain numbers:
// w = normalize(eye - look_at), u = normalize(up × w), v = w × u, h = tan(fov_y / 2); the ray of
// pixel (i, j) leaves eye along -w + (2 (i + 0.5) / W - 1) h aspect u + (1 - 2 (j + 0.5) / H) h v.
// `project` is its inverse: the pixel whose centre ray passes nearest a world point.

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => { const l = Math.hypot(...a); return [a[0] / l, a[1] / l, a[2] / l]; };

/** The camera's frame: { eye, u, v, w, h, aspect, width, height } from /api/state's camera and size. */
export function frame(camera, width, height) {
  const w = unit(sub(camera.eye, camera.look_at));
  const u = unit(cross(camera.up, w));
  const v = cross(w, u);
  return { eye: camera.eye, u, v, w, h: Math.tan((camera.fov_y * Math.PI) / 360), aspect: width / height, width, height };
}

/**
 * Where world point `p` falls on the image: { x, y } in image pixels (pixel (i, j) spans
 * [i, i + 1) x [j, j + 1), its centre at i + 0.5), `depth` along the view axis, and `pixel`,
 * the [i, j] that sees it, or null when it is behind the camera or outside the image.
 */
export function project(f, p) {
  const d = sub(p, f.eye);
  const depth = -dot(d, f.w);
  if (!(depth > 0)) return { x: NaN, y: NaN, depth, pixel: null };
  const sx = dot(d, f.u) / (depth * f.h * f.aspect);
  const sy = dot(d, f.v) / (depth * f.h);
  const x = ((sx + 1) / 2) * f.width;
  const y = ((1 - sy) / 2) * f.height;
  const i = Math.floor(x), j = Math.floor(y);
  const inside = i >= 0 && j >= 0 && i < f.width && j < f.height;
  return { x, y, depth, pixel: inside ? [i, j] : null };
}

/** The unit direction of the ray through pixel (i, j)'s centre. */
export function rayDirection(f, i, j) {
  const a = (2 * (i + 0.5) / f.width - 1) * f.h * f.aspect;
  const b = (1 - 2 * (j + 0.5) / f.height) * f.h;
  return unit([0, 1, 2].map((k) => -f.w[k] + a * f.u[k] + b * f.v[k]));
}

/** World size of one pixel at `depth` along the view axis (its height). */
export function pixelSize(f, depth) {
  return (2 * depth * f.h) / f.height;
}

export const vec = { sub, dot, cross, unit, add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]], scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s], dist: (a, b) => Math.hypot(...sub(a, b)) };
