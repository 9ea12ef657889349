// The 3D view: a three.js renderer on the page's WebGL2 canvas, the scene's geometry, the
// gizmos and the pins' vectors, orbit/pan/zoom, and "view from the camera", which puts the 3D
// camera exactly on the render camera (eye, look_at, up, fov_y and the image's aspect: the
// canvas always has the image's aspect), so a pin's hit point falls on its pixel.
// Renders on demand only (a change, a move), never in a loop.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { SceneGeometry } from "./scene.js";
import { Gizmos } from "./gizmos.js";
import { Vectors } from "./vectors.js";
import { Pointer } from "./pointer.js";
import { Actions } from "./actions.js";
import * as cam from "./camera-model.js";
import { COLOURS, pinColour } from "../view.js";

const BACKGROUND = 0x141518;

export class Stage {
  /** `page`: what the view uses of the app (see main.js); `el`: the stage element holding the canvas. */
  constructor(page, el) {
    this.page = page;
    this.el = el;
    this.canvas = el.querySelector("canvas");
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.camera = new THREE.PerspectiveCamera(45, 16 / 9, 0.01, 1000);
    // Simple shading: sky and ground light, and a head light that follows the view.
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x303030, 1.6));
    const head = new THREE.DirectionalLight(0xffffff, 1.4);
    head.position.set(0.3, 0.6, 1);
    this.camera.add(head);
    this.scene.add(this.camera);
    this.geometry = new SceneGeometry(COLOURS.blocked);
    this.gizmos = new Gizmos();
    this.vectors = new Vectors(COLOURS, pinColour);
    this.scene.add(this.geometry.root, this.gizmos.root, this.vectors.root);
    this.actions = new Actions(this);
    this.pointer = new Pointer(this, this.actions); // before the controls: a grab switches them off first
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener("change", () => this.requestRender());
    this.controls.addEventListener("start", () => this.leaveCamera());
    this.state = null;
    this.geometryKey = null;
    this.bounds = { centre: [0, 0, 0], size: 1 };
    this.fromCamera = false;
    this.framed = false;
    this.loading = null;
    this.sizes = new ResizeObserver(() => this.resize());
    this.sizes.observe(el);
  }

  /** Frees the WebGL context and everything drawn; the stage is not used again. */
  dispose() {
    this.sizes.disconnect();
    this.controls.dispose();
    if (this.pending) cancelAnimationFrame(this.pending);
    this.renderer.dispose();
    this.renderer.forceContextLoss();
  }

  // ---- sizes and drawing ------------------------------------------------------------------

  /** The image's width and height (the aspect the view keeps). */
  imageSize() {
    return [this.state?.width ?? 16, this.state?.height ?? 9];
  }

  resize() {
    const [w, h] = this.imageSize();
    this.el.style.setProperty("--aspect", `${w} / ${h}`);
    const r = this.canvas.getBoundingClientRect();
    if (r.width > 0 && r.height > 0) this.renderer.setSize(r.width, r.height, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.renderNow();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = requestAnimationFrame(() => { this.pending = 0; this.renderNow(); });
  }

  renderNow() {
    this.renderer.render(this.scene, this.camera);
  }

  // ---- the page's state and pins ----------------------------------------------------------

  onState(s) {
    const first = !this.state;
    this.state = s;
    if (first) this.resize();
    const key = `${s.rebuilds?.geometry}/${(s.objects ?? []).length}`;
    if (key !== this.geometryKey) {
      this.geometryKey = key;
      this.loading = this.loadGeometry();
    }
    this.geometry.update(s);
    this.gizmos.update(s, this.bounds.centre, this.bounds.size, this.page.imageCanvas);
    this.gizmos.frustum.visible = !this.fromCamera;
    this.requestRender();
  }

  async loadGeometry() {
    const note = this.el.querySelector(".note");
    try {
      await this.geometry.load(await this.page.sceneGlb());
      note.hidden = true;
    } catch (e) {
      note.hidden = false;
      note.textContent = `no scene geometry: ${e.message ?? e}`;
    }
    this.geometry.update(this.state);
    this.fit();
    this.gizmos.update(this.state, this.bounds.centre, this.bounds.size, this.page.imageCanvas);
    this.gizmos.frustum.visible = !this.fromCamera;
    this.onPins(this.page.pins());
    if (!this.framed) { this.framed = true; this.orbitView(); }
    this.requestRender();
  }

  /** The scene's centre and radius: its bounded objects, its lights and the camera's target. */
  fit() {
    const box = this.geometry.bounds();
    for (const l of this.state.lights ?? []) if (l.position) box.expandByPoint(new THREE.Vector3(...l.position));
    if (this.state.camera) box.expandByPoint(new THREE.Vector3(...this.state.camera.look_at));
    const sphere = box.isEmpty() ? new THREE.Sphere(new THREE.Vector3(), 1) : box.getBoundingSphere(new THREE.Sphere());
    this.bounds = { centre: sphere.center.toArray(), size: Math.max(sphere.radius, 1e-3) };
  }

  onPins(pins) {
    const occluders = this.vectors.update(pins, this.bounds.size);
    this.geometry.setOccluders(occluders);
    this.requestRender();
  }

  onImage() {
    this.gizmos.imageChanged();
    this.requestRender();
  }

  // ---- the two views ----------------------------------------------------------------------

  setClip(near, far) {
    this.camera.near = near;
    this.camera.far = far;
    this.camera.updateProjectionMatrix();
  }

  /** A view from above and to the side of the render camera, the whole scene in it. */
  orbitView() {
    const c = this.state?.camera;
    const { centre, size } = this.bounds;
    const up = new THREE.Vector3(...(c?.up ?? [0, 1, 0])).normalize();
    const from = c ? new THREE.Vector3(...c.eye).sub(new THREE.Vector3(...centre)).normalize() : new THREE.Vector3(0, 0, 1);
    from.applyAxisAngle(up, 0.75).addScaledVector(up, 0.9).normalize();
    this.lookFrom(new THREE.Vector3(...centre).addScaledVector(from, size * 2.6).toArray(), centre, c?.up);
  }

  /** Puts the 3D camera at `eye` looking at `target` (orbiting around it). */
  lookFrom(eye, target, up = [0, 1, 0]) {
    this.leaveCamera();
    this.camera.up.set(...up);
    this.camera.fov = 45;
    this.setClip(this.bounds.size * 0.01, this.bounds.size * 400);
    this.camera.position.set(...eye);
    this.controls.target.set(...target);
    this.controls.update();
    // The matrices now, not at the next frame's render: a pick or projection may come first.
    this.camera.updateMatrixWorld();
    this.requestRender();
  }

  /** Exactly the render camera: eye, look_at, up, fov_y, the image's aspect. */
  viewFromCamera() {
    const c = this.state?.camera;
    if (!c) return;
    const [w, h] = this.imageSize();
    this.camera.up.set(...c.up);
    this.camera.fov = c.fov_y;
    this.camera.aspect = w / h;
    const d = cam.vec.dist(c.eye, c.look_at);
    this.setClip(Math.min(d, this.bounds.size) * 1e-3, (d + this.bounds.size) * 400);
    this.controls.target.set(...c.look_at);
    this.camera.position.set(...c.eye);
    this.controls.update();
    // The controls round-trip the position through spherical coordinates: set it again.
    this.camera.position.set(...c.eye);
    this.camera.lookAt(...c.look_at);
    this.camera.updateMatrixWorld();
    this.fromCamera = true;
    this.gizmos.frustum.visible = false;
    this.el.dataset.fromCamera = "true";
    this.renderNow();
  }

  leaveCamera() {
    if (!this.fromCamera) return;
    this.fromCamera = false;
    this.gizmos.frustum.visible = true;
    delete this.el.dataset.fromCamera;
  }
}
