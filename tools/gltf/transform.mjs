// glTF test files written by glTF-Transform (npm @gltf-transform/core and /extensions), and
// malformed files made from them for the bad-input tests.
//
// Rerun: (cd tools/gltf && npm ci) && node tools/gltf/transform.mjs tests/gltf
//
// transform-scene.glb   hierarchy (TRS and matrix nodes), one mesh placed three times,
//                       lists, strips, fans, indexed and not, a lines primitive, six materials
//                       (one textured, one unnamed, one repeated name), the three light kinds,
//                       two cameras
// transform-lit.gltf    + transform-lit.bin: a floor lit by a directional and a point light
// transform-lit-embedded.gltf: the same with its buffer as a data: URI
// transform-pad.gltf, transform-pad-sparse.gltf: a pad fanned around the origin, its POSITION
//                       and NORMAL dense, then sparse (over zeros): the two must read alike
// bad/*                 one defect each (see the table at the end)
import fs from 'node:fs';
import path from 'node:path';
import { Document, NodeIO, Primitive } from '@gltf-transform/core';
import {
  KHRLightsPunctual, Light, KHRMaterialsTransmission, KHRMaterialsUnlit, KHRMaterialsIOR,
  KHRMaterialsEmissiveStrength,
} from '@gltf-transform/extensions';

const out = process.argv[2] ?? '.';
fs.mkdirSync(path.join(out, 'bad'), { recursive: true });
const EXTENSIONS = [KHRLightsPunctual, KHRMaterialsTransmission, KHRMaterialsUnlit, KHRMaterialsIOR,
  KHRMaterialsEmissiveStrength];
const io = new NodeIO().registerExtensions(EXTENSIONS);
const deg = (d) => (d * Math.PI) / 180;
// A rotation of `angle` radians about a unit axis, as glTF's [x, y, z, w].
const quat = (axis, angle) => {
  const s = Math.sin(angle / 2);
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(angle / 2)];
};
// The rotation taking -Z to the unit vector `f` (about the axis -Z x f).
const aim = (f) => {
  const n = Math.hypot(...f);
  const d = f.map((c) => c / n);
  const axis = [d[1], -d[0], 0]; // (-Z) x d
  const len = Math.hypot(...axis);
  if (len < 1e-12) return d[2] < 0 ? [0, 0, 0, 1] : [1, 0, 0, 0];
  return quat(axis.map((c) => c / len), Math.acos(-d[2]));
};

function accessors(doc, buffer, positions, normals, indices) {
  const pos = doc.createAccessor().setType('VEC3').setArray(new Float32Array(positions)).setBuffer(buffer);
  const nor = normals && doc.createAccessor().setType('VEC3').setArray(new Float32Array(normals)).setBuffer(buffer);
  const idx = indices && doc.createAccessor().setType('SCALAR').setArray(indices).setBuffer(buffer);
  return { pos, nor, idx };
}

function primitive(doc, buffer, { positions, normals, indices, mode, material, uvs }) {
  const a = accessors(doc, buffer, positions, normals, indices);
  if (uvs) {
    a.uv = doc.createAccessor().setType('VEC2').setArray(new Float32Array(uvs)).setBuffer(buffer);
  }
  const p = doc.createPrimitive().setAttribute('POSITION', a.pos).setMode(mode ?? Primitive.Mode.TRIANGLES);
  if (a.nor) p.setAttribute('NORMAL', a.nor);
  if (a.uv) p.setAttribute('TEXCOORD_0', a.uv);
  if (a.idx) p.setIndices(a.idx);
  if (material) p.setMaterial(material);
  return p;
}

function material(doc, name, base, { metallic = 0, roughness = 1, doubleSided = true } = {}) {
  const m = doc.createMaterial(name).setBaseColorFactor([...base, 1]).setMetallicFactor(metallic)
    .setRoughnessFactor(roughness).setDoubleSided(doubleSided);
  return m;
}

// A tetrahedron as a non-indexed list, no normals (faces use their flat normal).
const TETRA = (() => {
  const v = [[0, 0.8, 0], [-0.5, 0, 0.4], [0.5, 0, 0.4], [0, 0, -0.5]];
  return [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]].flatMap((f) => f.flatMap((i) => v[i]));
})();

function sceneDocument() {
  const doc = new Document();
  doc.getRoot().getAsset().generator = 'glTF-Transform (lumen tools/gltf/transform.mjs)';
  const buffer = doc.createBuffer();
  const lights = doc.createExtension(KHRLightsPunctual);
  const transmission = doc.createExtension(KHRMaterialsTransmission);
  const unlit = doc.createExtension(KHRMaterialsUnlit);
  const ior = doc.createExtension(KHRMaterialsIOR);

  const matte = material(doc, 'Matte', [0.8, 0.2, 0.2]);
  const metal = material(doc, 'Metal', [0.9, 0.8, 0.5], { metallic: 1, roughness: 0.3 });
  const glass = material(doc, 'Glass', [0.9, 0.9, 1.0], { roughness: 0.1 })
    .setExtension('KHR_materials_transmission', transmission.createTransmission().setTransmissionFactor(0.6))
    .setExtension('KHR_materials_ior', ior.createIOR().setIOR(1.45));
  const lamp = material(doc, 'Lamp', [1.0, 0.9, 0.6]).setExtension('KHR_materials_unlit', unlit.createUnlit());
  // One report: a texture, alpha blending and one-sidedness.
  const png = Buffer.from('iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC', 'base64');
  const texture = doc.createTexture('dot').setImage(png).setMimeType('image/png');
  const textured = material(doc, 'Matte', [0.3, 0.7, 0.3], { doubleSided: false })
    .setBaseColorTexture(texture).setAlphaMode('BLEND');
  const plain = doc.createMaterial().setBaseColorFactor([0.5, 0.5, 0.9, 1]).setMetallicFactor(0).setDoubleSided(true);

  const floor = doc.createMesh('Quad').addPrimitive(primitive(doc, buffer, {
    positions: [-4, 0, -4, -4, 0, 4, 4, 0, 4, 4, 0, -4],
    normals: [0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0],
    indices: new Uint16Array([0, 1, 2, 0, 2, 3]),
    material: matte,
  }));
  const tetra = doc.createMesh('Tetra').addPrimitive(primitive(doc, buffer, { positions: TETRA, material: metal }));
  // A ribbon as a strip with byte indices, and a lines primitive beside it (skipped).
  const ribbon = doc.createMesh('Ribbon')
    .addPrimitive(primitive(doc, buffer, {
      positions: [0, 0, 0, 0, 0.6, 0, 0.5, 0.1, 0.2, 0.5, 0.7, 0.2, 1.0, 0, 0.1, 1.0, 0.6, 0.1],
      indices: new Uint8Array([0, 2, 1, 3, 5, 4].slice(0, 6)),
      mode: Primitive.Mode.TRIANGLE_STRIP,
      material: textured,
      uvs: [0, 0, 0, 1, 0.5, 0, 0.5, 1, 1, 0, 1, 1],
    }))
    .addPrimitive(primitive(doc, buffer, {
      positions: [0, 1, 0, 1, 1, 0], mode: Primitive.Mode.LINES, material: matte,
    }));
  // A hexagon as a fan with int indices and vertex normals.
  const ring = [0, 0, 0];
  for (let k = 0; k <= 6; k++) ring.push(0.6 * Math.cos((k * Math.PI) / 3), 0.6 * Math.sin((k * Math.PI) / 3), 0);
  const hex = doc.createMesh('Hex').addPrimitive(primitive(doc, buffer, {
    positions: ring,
    normals: ring.map((_, i) => (i % 3 === 2 ? 1 : 0)),
    indices: new Uint32Array([0, 1, 2, 3, 4, 5, 6, 7]),
    mode: Primitive.Mode.TRIANGLE_FAN,
    material: glass,
  }));
  const bulbMesh = doc.createMesh().addPrimitive(primitive(doc, buffer, {
    positions: TETRA.map((c) => c * 0.3), material: lamp,
  }));
  const blob = doc.createMesh('Blob').addPrimitive(primitive(doc, buffer, {
    positions: TETRA.map((c) => c * 0.5), material: plain,
  }));

  const scene = doc.createScene('Main');
  doc.getRoot().setDefaultScene(scene);
  scene.addChild(doc.createNode('Floor').setMesh(floor));
  const group = doc.createNode('Group').setTranslation([0, 0.5, 0]).setRotation(quat([0, 1, 0], deg(30))).setScale([1.5, 1.5, 1.5]);
  group.addChild(doc.createNode('TetraA').setMesh(tetra).setTranslation([-1, 0, 0]));
  group.addChild(doc.createNode('TetraB').setMesh(tetra).setTranslation([1, 0, 0]).setScale([0.5, 1, 0.5]));
  // A node given by a matrix (column-major), with the third instance under it.
  const sub = doc.createNode('Sub').setMatrix([0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, -1.5, 1]);
  sub.addChild(doc.createNode('TetraC').setMesh(tetra).setTranslation([0, 0, 0.5]));
  group.addChild(sub);
  scene.addChild(group);
  scene.addChild(doc.createNode('Ribbon').setMesh(ribbon).setTranslation([-2.5, 0, 1]));
  scene.addChild(doc.createNode('Hex').setMesh(hex).setTranslation([2.5, 0.8, 0.5]).setRotation(quat([0, 1, 0], deg(-20))));
  scene.addChild(doc.createNode('Blob').setMesh(blob).setTranslation([0, 0.2, 2]));

  const sun = lights.createLight('Sun').setType(Light.Type.DIRECTIONAL).setIntensity(2).setColor([1, 0.95, 0.9]);
  scene.addChild(doc.createNode('SunNode').setRotation(aim([-0.4, -1, -0.6])).setExtension('KHR_lights_punctual', sun));
  const bulb = lights.createLight('Bulb').setType(Light.Type.POINT).setIntensity(20).setColor([1, 0.8, 0.6]).setRange(10);
  // The bulb's mesh hangs on a child node above the light (a light inside or on a surface is
  // shadowed by it).
  const bulbNode = doc.createNode('BulbNode').setTranslation([0, 3, 1]).setExtension('KHR_lights_punctual', bulb);
  bulbNode.addChild(doc.createNode('BulbShade').setTranslation([0, 0.2, 0]).setMesh(bulbMesh));
  scene.addChild(bulbNode);
  const spot = lights.createLight('Spot').setType(Light.Type.SPOT).setIntensity(40).setColor([0.6, 0.8, 1])
    .setInnerConeAngle(deg(20)).setOuterConeAngle(deg(30));
  scene.addChild(doc.createNode('SpotNode').setTranslation([2, 4, 2]).setRotation(aim([-0.4, -1, -0.4])).setExtension('KHR_lights_punctual', spot));

  const cam = doc.createCamera('Main').setType('perspective').setYFov(deg(45)).setAspectRatio(4 / 3).setZNear(0.1);
  // Eye (0, 3, 8) looking down at the origin: a rotation about X.
  scene.addChild(doc.createNode('CamNode').setTranslation([0, 3, 8]).setRotation(quat([1, 0, 0], -Math.atan2(3, 8))).setCamera(cam));
  const top = doc.createCamera('Top').setType('perspective').setYFov(deg(60)).setAspectRatio(1).setZNear(0.1);
  scene.addChild(doc.createNode('TopNode').setTranslation([0, 9, 0]).setRotation(quat([1, 0, 0], deg(-90))).setCamera(top));
  return doc;
}

// The lit scene: a floor (y = 0, |x|, |z| <= 3, normals up) of one material, a directional and
// a point light, a camera. tests/gltf.rs restates these numbers for its hand computation.
function litDocument() {
  const doc = new Document();
  doc.getRoot().getAsset().generator = 'glTF-Transform (lumen tools/gltf/transform.mjs)';
  const buffer = doc.createBuffer('transform-lit');
  const lights = doc.createExtension(KHRLightsPunctual);
  const clay = material(doc, 'Clay', [0.8, 0.6, 0.4], { metallic: 0.25, roughness: 1 });
  const floor = doc.createMesh('Floor').addPrimitive(primitive(doc, buffer, {
    positions: [-3, 0, -3, -3, 0, 3, 3, 0, 3, 3, 0, -3],
    normals: [0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0],
    indices: new Uint16Array([0, 1, 2, 0, 2, 3]),
    material: clay,
  }));
  const scene = doc.createScene('Lit');
  doc.getRoot().setDefaultScene(scene);
  scene.addChild(doc.createNode('Floor').setMesh(floor));
  const sun = lights.createLight('Sun').setType(Light.Type.DIRECTIONAL).setIntensity(2).setColor([1, 0.9, 0.8]);
  // -Z turned 60 degrees about X towards -Y: the light falls along (0, -sin 60, -cos 60).
  scene.addChild(doc.createNode('SunNode').setRotation(quat([1, 0, 0], deg(-60))).setExtension('KHR_lights_punctual', sun));
  const bulb = lights.createLight('Bulb').setType(Light.Type.POINT).setIntensity(6).setColor([0.5, 0.7, 1]);
  scene.addChild(doc.createNode('BulbNode').setTranslation([1, 2, 0.5]).setExtension('KHR_lights_punctual', bulb));
  const cam = doc.createCamera('Cam').setType('perspective').setYFov(deg(50)).setAspectRatio(1.5).setZNear(0.1);
  scene.addChild(doc.createNode('CamNode').setTranslation([0, 4, 5]).setRotation(quat([1, 0, 0], -Math.atan2(4, 5))).setCamera(cam));
  return doc;
}

// A square pad (y = 0, |x|, |z| <= 2) fanned around its centre vertex at the origin, lit by a
// directional light: with `sparse`, its POSITION and NORMAL accessors are written sparse, which
// glTF-Transform does over a base of zeros (the centre vertex is never substituted).
function padDocument(sparse) {
  const doc = new Document();
  doc.getRoot().getAsset().generator = 'glTF-Transform (lumen tools/gltf/transform.mjs)';
  const buffer = doc.createBuffer('pad');
  const lights = doc.createExtension(KHRLightsPunctual);
  const p = primitive(doc, buffer, {
    positions: [0, 0, 0, -2, 0, -2, -2, 0, 2, 2, 0, 2, 2, 0, -2],
    normals: [0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0],
    indices: new Uint16Array([0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1]),
    material: material(doc, 'Pad', [0.7, 0.7, 0.6]),
  });
  p.getAttribute('POSITION').setSparse(sparse);
  p.getAttribute('NORMAL').setSparse(sparse);
  const scene = doc.createScene('Pad');
  doc.getRoot().setDefaultScene(scene);
  scene.addChild(doc.createNode('Pad').setMesh(doc.createMesh('Pad').addPrimitive(p)));
  const sun = lights.createLight('Sun').setType(Light.Type.DIRECTIONAL).setIntensity(3);
  scene.addChild(doc.createNode('SunNode').setRotation(quat([1, 0, 0], deg(-70))).setExtension('KHR_lights_punctual', sun));
  const cam = doc.createCamera('Cam').setType('perspective').setYFov(deg(50)).setAspectRatio(1).setZNear(0.1);
  scene.addChild(doc.createNode('CamNode').setTranslation([0, 3, 4]).setRotation(quat([1, 0, 0], -Math.atan2(3, 4))).setCamera(cam));
  return doc;
}

async function embedded(doc) {
  const { json, resources } = await io.writeJSON(doc);
  for (const b of json.buffers ?? []) {
    b.uri = `data:application/octet-stream;base64,${Buffer.from(resources[b.uri]).toString('base64')}`;
  }
  return json;
}

const write = (name, data) => fs.writeFileSync(path.join(out, name), data);
const writeJSON = (name, json) => write(name, JSON.stringify(json, null, 1));

await io.write(path.join(out, 'transform-scene.glb'), sceneDocument());
await io.write(path.join(out, 'transform-lit.gltf'), litDocument());
writeJSON('transform-lit-embedded.gltf', await embedded(litDocument()));
writeJSON('transform-pad.gltf', await embedded(padDocument(false)));
writeJSON('transform-pad-sparse.gltf', await embedded(padDocument(true)));

// --- bad inputs, each from a good file with one defect ---
const glb = Buffer.from(await io.writeBinary(litDocument()));
const lit = await embedded(litDocument());
const edit = (f) => { const j = structuredClone(lit); f(j); return j; };
const bad = (name, data) => write(path.join('bad', name), data);
const badJSON = (name, f) => bad(name, JSON.stringify(edit(f)));

bad('wrong-magic.glb', Buffer.concat([Buffer.from('glTX'), glb.subarray(4)]));
bad('truncated.glb', glb.subarray(0, Math.floor(glb.length * 0.6)));
{
  const b = Buffer.from(glb);
  b.writeUInt32LE(0x7fffffff, 12); // the JSON chunk claims 2 GiB
  bad('chunk-length.glb', b);
}
{
  // A position set to NaN inside the BIN chunk: the first float of the first accessor.
  const b = Buffer.from(glb);
  const jsonLen = b.readUInt32LE(12);
  const json = JSON.parse(b.subarray(20, 20 + jsonLen).toString());
  const view = json.bufferViews[json.accessors[json.meshes[0].primitives[0].attributes.POSITION].bufferView];
  b.writeFloatLE(NaN, 20 + jsonLen + 8 + (view.byteOffset ?? 0) + 4);
  bad('nan-position.glb', b);
}
badJSON('accessor-bounds.gltf', (j) => { j.accessors[0].byteOffset = 40; });
badJSON('huge-count.gltf', (j) => { j.accessors[0].count = 4000000000; });
badJSON('index-past-count.gltf', (j) => {
  // The index accessor is read as 32-bit: its first index becomes 0x00010000 + ... = past 4.
  const a = j.accessors[j.meshes[0].primitives[0].indices];
  a.componentType = 5125; a.count = 3;
});
badJSON('bad-data-uri.gltf', (j) => { j.buffers[0].uri = j.buffers[0].uri.replace(/^(data:[^,]*,....)/, '$1!'); });
badJSON('missing-bin.gltf', (j) => { j.buffers[0].uri = 'missing.bin'; });
badJSON('draco.gltf', (j) => {
  j.extensionsUsed = [...(j.extensionsUsed ?? []), 'KHR_draco_mesh_compression'];
  j.extensionsRequired = ['KHR_draco_mesh_compression'];
});
badJSON('meshopt.gltf', (j) => {
  j.extensionsUsed = [...(j.extensionsUsed ?? []), 'EXT_meshopt_compression'];
  j.extensionsRequired = ['EXT_meshopt_compression'];
});
badJSON('orthographic.gltf', (j) => {
  j.cameras[0] = { type: 'orthographic', orthographic: { xmag: 1, ymag: 1, znear: 0.1, zfar: 100 } };
});
badJSON('cycle.gltf', (j) => { j.nodes[0].children = [0]; });
// The gltf crate's validation indexed accessors with this unchecked (found by fuzz/gltf).
badJSON('position-index.gltf', (j) => { j.meshes[0].primitives[0].attributes.POSITION = 99; });
// Sparse accessors, from the sparse pad: its POSITION substitutes vertices 1..4 over zeros.
const pad = await embedded(padDocument(true));
const badPad = (name, f) => { const j = structuredClone(pad); f(j); bad(name, JSON.stringify(j)); };
const padPosition = (j) => j.accessors[j.meshes[0].primitives[0].attributes.POSITION];
badPad('sparse-past-count.gltf', (j) => { padPosition(j).count = 4; });
badPad('sparse-values-bounds.gltf', (j) => { padPosition(j).sparse.values.byteOffset = 1000; });
badPad('sparse-zero-base.gltf', (j) => { padPosition(j).count = 10000000; });
badPad('sparse-order.gltf', (j) => {
  // The first two sparse indices swapped inside the data: URI's bytes: 2, 1, 3, 4.
  const [head, data] = j.buffers[0].uri.split(',');
  const bytes = Buffer.from(data, 'base64');
  const s = padPosition(j).sparse.indices;
  const at = (j.bufferViews[s.bufferView].byteOffset ?? 0) + (s.byteOffset ?? 0);
  [bytes[at], bytes[at + 1]] = [bytes[at + 1], bytes[at]];
  j.buffers[0].uri = `${head},${bytes.toString('base64')}`;
});
bad('not-gltf.gltf', 'Scene(camera: (eye: (0, 0, 1)))\n');
console.log('wrote', out);
