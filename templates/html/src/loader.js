// One level of detail from GLB bytes to three.js objects: a root group with one mesh per segment,
// each mesh named by its segment id (the glTF node names).
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import { dracoLoader, dracoReady } from './draco.js';
import { computeLevelNormals } from './normals.js';

const DRACO = 'KHR_draco_mesh_compression';

let loader = null;

function gltfLoader() {
  if (!loader) {
    loader = new GLTFLoader();
    loader.setMeshoptDecoder(MeshoptDecoder);
    loader.setDRACOLoader(dracoLoader); // asked for only by GLBs that use Draco
  }
  return loader;
}

/** The extensions a GLB (ArrayBuffer) declares, read from its JSON chunk (glTF 2.0 section 4.4). */
export function glbExtensions(buffer) {
  const view = new DataView(buffer);
  if (view.byteLength < 20 || view.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB file');
  const length = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 20, length)));
  return json.extensionsUsed || [];
}

/**
 * Parse a GLB (ArrayBuffer). Resolves to {root, meshes: Map(segment id -> THREE.Mesh), faces, ms,
 * readyMs, codec}: ms is the time spent decoding and building the geometry, normals computed when the
 * GLB carries none included (performance.now()),
 * readyMs the wait for the decoder before (Draco's module is unpacked and instantiated on the first
 * Draco level only), codec "meshopt" or "draco" (from the GLB's extensionsUsed).
 */
export async function parseLevel(buffer) {
  const codec = glbExtensions(buffer).includes(DRACO) ? 'draco' : 'meshopt';
  const waited = performance.now();
  await (codec === 'draco' ? dracoReady() : MeshoptDecoder.ready);
  const start = performance.now();
  const readyMs = start - waited;
  const gltf = await new Promise((resolve, reject) => gltfLoader().parse(buffer, '', resolve, reject));
  const root = gltf.scene;
  const parts = [];
  root.traverse((object) => { if (object.isMesh) parts.push(object); });
  const bare = parts.filter((object) => !object.geometry.getAttribute('normal'));
  if (bare.length) computeLevelNormals(bare.map((object) => object.geometry));
  const ms = performance.now() - start;
  const meshes = new Map();
  let faces = 0;
  parts.forEach((object) => {
    const id = object.userData.segment || object.name;
    const material = object.material.clone(); // per segment: ghosting changes one part only
    material.flatShading = false; // GLTFLoader's choice for a GLB without normals: they are computed
    if (material.map) {
      material.map.colorSpace = THREE.NoColorSpace; // drawn as stored, like the vertex colours
      material.map.anisotropy = 4;
    }
    object.material = material;
    object.userData.surface = material;
    object.userData.segment = id;
    meshes.set(id, object);
    faces += object.geometry.index ? object.geometry.index.count / 3 : 0;
  });
  root.updateMatrixWorld(true);
  return { root, meshes, faces, ms, readyMs, codec };
}
