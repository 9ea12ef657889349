// The scene's geometry in the 3D view: the transport's scene.glb (the current scene with the page's
// edits, as `lumen convert -o scene.glb` writes it: one node per object in scene order, named
// after it), shaded simply (Lambert in the material's diffuse colour under a head light), each
// object pickable by its index; hover and occluder highlights.
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

const HOVER = new THREE.Color(0x333333);
const OCCLUDER = new THREE.Color(0x5a0a0a);
const SELECTED = new THREE.Color(0x1c3a5a);

export class SceneGeometry {
  /** `blockedColour`: the colour of a blocked shadow ray (the occluder's cage). */
  constructor(blockedColour) {
    this.blockedColour = blockedColour;
    this.root = new THREE.Group();
    this.root.name = "scene geometry";
    this.objects = []; // { index, mesh, name, material, kind } by object index
    this.hovered = null;
    this.selected = null;
    this.occluders = new Set();
  }

  /** Loads a glTF binary (an ArrayBuffer); the objects are then numbered in node order. */
  async load(glb) {
    const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(glb, "", resolve, reject));
    for (const o of this.objects.filter(Boolean)) {
      o.mesh.geometry.dispose();
      o.mesh.material.dispose();
      o.cage?.geometry.dispose();
    }
    this.root.clear();
    this.objects = [];
    const json = gltf.parser.json;
    // The rank of a node among the nodes with a mesh is the lumen object index.
    const rank = new Map();
    (json.nodes ?? []).forEach((n, i) => { if (n.mesh !== undefined) rank.set(i, rank.size); });
    const meshes = [];
    gltf.scene.updateMatrixWorld(true);
    gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
    for (const mesh of meshes) {
      const node = gltf.parser.associations.get(mesh)?.nodes ?? gltf.parser.associations.get(mesh.parent)?.nodes;
      const index = rank.get(node);
      if (index === undefined) continue;
      // Without normals a glTF primitive is flat shaded (as GLTFLoader's own materials do).
      const flatShading = !mesh.geometry.attributes.normal;
      const placed = new THREE.Mesh(mesh.geometry, new THREE.MeshLambertMaterial({ side: THREE.DoubleSide, flatShading }));
      placed.matrixAutoUpdate = false;
      placed.matrix.copy(mesh.matrixWorld);
      placed.matrixWorldNeedsUpdate = true;
      placed.userData.object = index;
      const def = json.nodes[node];
      this.objects[index] = { index, mesh: placed, name: def.name, material: mesh.material?.name ?? null, kind: null };
      this.root.add(placed);
    }
    // (The glTF's own lights and camera are not used: the gizmos come from /api/state.)
    return this.objects.length;
  }

  /** Names, materials and colours from /api/state (the authority; the glTF is geometry). */
  update(state) {
    const materials = new Map((state.materials ?? []).map((m) => [m.name, m]));
    for (const info of state.objects ?? []) {
      const o = this.objects[info.index];
      if (!o) continue;
      Object.assign(o, { name: info.name ?? o.name, material: info.material, kind: info.kind });
      const m = materials.get(info.material);
      const mat = o.mesh.material;
      if (m) {
        mat.color.setRGB(...m.diffuse.map((x) => Math.min(Math.max(x, 0.04), 1)), THREE.SRGBColorSpace);
        mat.userData.emissive = new THREE.Color().setRGB(...m.emission.map((x) => Math.min(x, 1)), THREE.SRGBColorSpace);
        mat.transparent = m.k_trans > 0;
        mat.opacity = m.k_trans > 0 ? 1 - 0.6 * m.k_trans : 1;
      }
    }
    this.tint();
  }

  /** The object of a raycast hit, or null. */
  objectOf(mesh) {
    const i = mesh?.userData?.object;
    return i === undefined ? null : this.objects[i];
  }

  /** Everything a pick may hit. */
  pickables() {
    return this.objects.filter(Boolean).map((o) => o.mesh);
  }

  /** Bounds of the objects without an infinite extent (planes are written as huge squares). */
  bounds() {
    const box = new THREE.Box3();
    for (const o of this.objects) {
      if (!o || o.kind === "plane") continue;
      o.mesh.geometry.computeBoundingBox();
      box.union(o.mesh.geometry.boundingBox.clone().applyMatrix4(o.mesh.matrix));
    }
    return box;
  }

  setHovered(index) { this.hovered = index; this.tint(); }
  setSelected(index) { this.selected = index; this.tint(); }
  setOccluders(indices) { this.occluders = new Set(indices); this.tint(); }

  /**
   * Highlights: an occluder of a pin's shadow ray gets a wire cage in the blocked colour and a
   * red glow; the hovered and the selected object glow a little.
   */
  tint() {
    for (const o of this.objects) {
      if (!o) continue;
      const mat = o.mesh.material;
      const e = mat.userData.emissive?.clone() ?? new THREE.Color(0, 0, 0);
      const occluder = this.occluders.has(o.index);
      if (occluder) e.add(OCCLUDER);
      if (this.selected === o.index) e.add(SELECTED);
      if (this.hovered === o.index) e.add(HOVER);
      mat.emissive.copy(e);
      if (occluder && !o.cage) {
        o.cage = new THREE.LineSegments(new THREE.WireframeGeometry(o.mesh.geometry),
          new THREE.LineBasicMaterial({ color: this.blockedColour, transparent: true, opacity: 0.25 }));
        o.cage.raycast = () => {};
        o.mesh.add(o.cage);
      }
      if (o.cage) o.cage.visible = occluder;
    }
  }
}
