// One level of detail from GLB bytes to three.js objects: a root group with one mesh per segment, each
// mesh named by its segment id (the glTF node names).
//
// Our own reader of exactly the GLBs the builder writes (publisher/builders/html/glb.py and draco.py):
// glTF 2.0 binary (section 4.4), one JSON and one BIN chunk; bufferViews plain or compressed with
// EXT_/KHR_meshopt_compression (decoded by meshoptimizer's MeshoptDecoder, filters as declared);
// KHR_mesh_quantization (integer and normalised integer attributes), or KHR_draco_mesh_compression
// primitives (draco.js); indexed triangles with POSITION, NORMAL, COLOR_0, TEXCOORD_0; nodes with
// translation / rotation / scale; one material (base colour factor, vertex colours or an embedded JPEG or
// PNG with KHR_texture_transform; metallic, roughness, double-sided). Anything else is refused with an
// error naming it, rather than drawn wrong.
import * as THREE from 'three';
import { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';
import { decodeGeometry, dracoReady } from './draco.js';
import { computeLevelNormals } from './normals.js';

const MESHOPT = ['KHR_meshopt_compression', 'EXT_meshopt_compression'];
const DRACO = 'KHR_draco_mesh_compression';
const TRANSFORM = 'KHR_texture_transform';
const KNOWN = new Set([...MESHOPT, DRACO, 'KHR_mesh_quantization', TRANSFORM]);
const MAGIC = 0x46546c67; // "glTF"
const JSON_CHUNK = 0x4e4f534a; // "JSON"
const BIN_CHUNK = 0x004e4942; // "BIN\0"
const COMPONENTS = {
  5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array,
};
const WIDTHS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
const ATTRIBUTES = { POSITION: 'position', NORMAL: 'normal', COLOR_0: 'color', TEXCOORD_0: 'uv' };
const MODES = new Set(['ATTRIBUTES', 'TRIANGLES', 'INDICES']);
const FILTERS = new Set(['NONE', 'OCTAHEDRAL', 'QUATERNION', 'EXPONENTIAL', 'COLOR']);
const FILTERING = {
  9728: THREE.NearestFilter, 9729: THREE.LinearFilter, 9984: THREE.NearestMipmapNearestFilter,
  9985: THREE.LinearMipmapNearestFilter, 9986: THREE.NearestMipmapLinearFilter, 9987: THREE.LinearMipmapLinearFilter,
};
const WRAPPING = { 33071: THREE.ClampToEdgeWrapping, 33648: THREE.MirroredRepeatWrapping, 10497: THREE.RepeatWrapping };
const IMAGE_TYPES = new Set(['image/jpeg', 'image/png']);

function refuse(what) {
  throw new Error(`this viewer reads only the GLBs heritage-publisher writes: ${what}`);
}

/** The JSON document and the BIN chunk (Uint8Array, or null) of a GLB (ArrayBuffer). */
export function readGlb(buffer) {
  const view = new DataView(buffer);
  if (view.byteLength < 20 || view.getUint32(0, true) !== MAGIC) throw new Error('not a GLB file');
  if (view.getUint32(4, true) !== 2) refuse(`glTF binary version ${view.getUint32(4, true)}, not 2`);
  const total = view.getUint32(8, true);
  if (total > view.byteLength) throw new Error(`the GLB is truncated (${view.byteLength} of ${total} bytes)`);
  let json = null;
  let bin = null;
  for (let offset = 12; offset + 8 <= total;) {
    const length = view.getUint32(offset, true);
    const type = view.getUint32(offset + 4, true);
    if (offset + 8 + length > total) throw new Error(`the GLB's chunk at byte ${offset} runs past its end`);
    const body = new Uint8Array(buffer, offset + 8, length);
    if (offset === 12 && type !== JSON_CHUNK) throw new Error('the GLB does not start with a JSON chunk');
    if (type === JSON_CHUNK && offset === 12) json = JSON.parse(new TextDecoder().decode(body));
    else if (type === BIN_CHUNK && bin === null) bin = body;
    offset += 8 + length + ((4 - (length % 4)) % 4);
  }
  if (!json) throw new Error('the GLB has no JSON chunk');
  return { json, bin };
}

function meshoptOf(def) {
  const ext = def.extensions || {};
  return MESHOPT.map((name) => ext[name]).find(Boolean);
}

/** Everything the JSON asks for that this reader does not draw: refused before any decoding. */
function check(json) {
  if (!json.asset || json.asset.version !== '2.0') refuse(`asset version ${json.asset && json.asset.version}`);
  for (const name of [...(json.extensionsUsed || []), ...(json.extensionsRequired || [])]) {
    if (!KNOWN.has(name)) refuse(`extension ${name}`);
  }
  (json.buffers || []).forEach((buffer, i) => {
    if (buffer.uri !== undefined) refuse(`buffer ${i} is an external file or data URI`);
    if (i > 0 && !(meshoptOf(buffer) || {}).fallback) refuse(`buffer ${i} besides the GLB's own`);
  });
  (json.images || []).forEach((image, i) => {
    if (image.uri !== undefined || image.bufferView === undefined) refuse(`image ${i} is not embedded`);
    if (!IMAGE_TYPES.has(image.mimeType)) refuse(`image ${i} of type ${image.mimeType}`);
  });
  for (const key of ['skins', 'animations', 'cameras']) if ((json[key] || []).length) refuse(`${key}`);
  (json.nodes || []).forEach((node, i) => {
    for (const key of ['matrix', 'skin', 'camera', 'weights']) {
      if (node[key] !== undefined) refuse(`node ${i} has a ${key}`);
    }
  });
  (json.meshes || []).forEach((mesh, i) => {
    if (mesh.primitives.length !== 1) refuse(`mesh ${i} has ${mesh.primitives.length} primitives, not one`);
    const primitive = mesh.primitives[0];
    if ((primitive.mode ?? 4) !== 4) refuse(`mesh ${i} is not made of triangles (mode ${primitive.mode})`);
    if (primitive.indices === undefined) refuse(`mesh ${i} has no indices`);
    if (primitive.targets) refuse(`mesh ${i} has morph targets`);
    if (primitive.attributes.POSITION === undefined) refuse(`mesh ${i} has no positions`);
    for (const name of Object.keys(primitive.attributes)) {
      if (!ATTRIBUTES[name]) refuse(`mesh ${i}'s attribute ${name}`);
    }
    for (const name of Object.keys(primitive.extensions || {})) {
      if (name !== DRACO) refuse(`mesh ${i}'s extension ${name}`);
    }
  });
  (json.materials || []).forEach((material, i) => {
    for (const key of ['normalTexture', 'occlusionTexture', 'emissiveTexture', 'extensions']) {
      if (material[key] !== undefined) refuse(`material ${i} has ${key}`);
    }
    if ((material.alphaMode || 'OPAQUE') !== 'OPAQUE') refuse(`material ${i} is ${material.alphaMode}`);
    const pbr = material.pbrMetallicRoughness || {};
    if (pbr.metallicRoughnessTexture) refuse(`material ${i} has a metallicRoughnessTexture`);
    const texture = pbr.baseColorTexture;
    if (texture && (texture.texCoord || 0) !== 0) {
      refuse(`material ${i} reads texture coordinates ${texture.texCoord}`);
    }
    for (const name of Object.keys((texture && texture.extensions) || {})) {
      if (name !== TRANSFORM) refuse(`material ${i}'s texture extension ${name}`);
    }
  });
  (json.accessors || []).forEach((accessor, i) => {
    if (accessor.sparse) refuse(`accessor ${i} is sparse`);
    if (!COMPONENTS[accessor.componentType] || !WIDTHS[accessor.type]) {
      refuse(`accessor ${i} of ${accessor.type} ${accessor.componentType}`);
    }
  });
}

/** Reads a GLB's bufferViews and accessors, decoding each compressed view once. */
class Views {
  constructor(json, bin) {
    this.json = json;
    this.bin = bin;
    this.decoded = new Map();
  }

  /** (Uint8Array of the view's bytes, byteStride or 0). */
  bytes(index) {
    const def = this.json.bufferViews[index];
    if (!def) refuse(`bufferView ${index} does not exist`);
    if (this.decoded.has(index)) return [this.decoded.get(index), def.byteStride || 0];
    const ext = meshoptOf(def);
    let out;
    if (ext) {
      if (!MODES.has(ext.mode)) refuse(`bufferView ${index}: meshopt mode ${ext.mode}`);
      const filter = ext.filter || 'NONE';
      if (!FILTERS.has(filter)) refuse(`bufferView ${index}: meshopt filter ${filter}`);
      const source = this.slice(ext.buffer, ext.byteOffset || 0, ext.byteLength, index);
      if (ext.count * ext.byteStride > def.byteLength) {
        refuse(`bufferView ${index}: decoded data larger than the view`);
      }
      out = new Uint8Array(ext.count * ext.byteStride);
      MeshoptDecoder.decodeGltfBuffer(out, ext.count, ext.byteStride, source, ext.mode, filter);
    } else {
      out = this.slice(def.buffer, def.byteOffset || 0, def.byteLength, index);
    }
    this.decoded.set(index, out);
    return [out, def.byteStride || 0];
  }

  slice(buffer, offset, length, index) {
    if (buffer !== 0 || !this.bin) refuse(`bufferView ${index} reads buffer ${buffer}, not the GLB's own`);
    if (offset + length > this.bin.byteLength) refuse(`bufferView ${index} runs past the binary chunk`);
    return new Uint8Array(this.bin.buffer, this.bin.byteOffset + offset, length);
  }

  /** Accessor `index` as a (possibly interleaved) three.js attribute. */
  attribute(index) {
    const def = this.json.accessors[index];
    if (!def) refuse(`accessor ${index} does not exist`);
    if (def.bufferView === undefined) refuse(`accessor ${index} has no bufferView`);
    const Ctor = COMPONENTS[def.componentType];
    const width = WIDTHS[def.type];
    const size = Ctor.BYTES_PER_ELEMENT;
    const [bytes, byteStride] = this.bytes(def.bufferView);
    const start = def.byteOffset || 0;
    const stride = byteStride || size * width;
    if (stride % size || start % size || (bytes.byteOffset % size)) refuse(`accessor ${index} is misaligned`);
    if (def.count && start + (def.count - 1) * stride + size * width > bytes.byteLength) {
      refuse(`accessor ${index} runs past its bufferView`);
    }
    const normalized = def.normalized === true;
    if (stride === size * width) {
      const array = new Ctor(bytes.buffer, bytes.byteOffset + start, def.count * width);
      return new THREE.BufferAttribute(array, width, normalized);
    }
    const array = new Ctor(bytes.buffer, bytes.byteOffset, Math.floor(bytes.byteLength / size));
    const interleaved = new THREE.InterleavedBuffer(array, stride / size);
    return new THREE.InterleavedBufferAttribute(interleaved, width, start / size, normalized);
  }
}

/** Bounds from the POSITION accessor's min/max (what the writer records), for culling and picking. */
function setBounds(geometry, accessor) {
  if (!accessor.min || !accessor.max) return;
  const box = new THREE.Box3(new THREE.Vector3(...accessor.min), new THREE.Vector3(...accessor.max));
  if (accessor.normalized) return; // quantised to [0, 1] or [-1, 1]: let three measure instead
  geometry.boundingBox = box;
  geometry.boundingSphere = box.getBoundingSphere(new THREE.Sphere());
}

function meshoptGeometry(views, primitive) {
  const geometry = new THREE.BufferGeometry();
  for (const [name, index] of Object.entries(primitive.attributes)) {
    geometry.setAttribute(ATTRIBUTES[name], views.attribute(index));
  }
  const index = views.attribute(primitive.indices);
  if (index.isInterleavedBufferAttribute || !(index.array instanceof Uint16Array || index.array instanceof Uint32Array
    || index.array instanceof Uint8Array)) refuse(`accessor ${primitive.indices}: indices not unsigned integers`);
  geometry.setIndex(index);
  setBounds(geometry, views.json.accessors[primitive.attributes.POSITION]);
  return geometry;
}

function dracoGeometry(draco, views, primitive) {
  const ext = primitive.extensions[DRACO];
  const ids = {};
  const types = {};
  for (const [name, id] of Object.entries(ext.attributes)) {
    if (!ATTRIBUTES[name]) refuse(`Draco attribute ${name}`);
    const accessor = views.json.accessors[primitive.attributes[name]];
    if (!accessor) refuse(`Draco attribute ${name} has no accessor`);
    ids[ATTRIBUTES[name]] = id;
    types[ATTRIBUTES[name]] = COMPONENTS[accessor.componentType].name;
  }
  const [bytes] = views.bytes(ext.bufferView);
  const geometry = decodeGeometry(draco, bytes, ids, types);
  for (const [name, index] of Object.entries(primitive.attributes)) {
    const attribute = geometry.getAttribute(ATTRIBUTES[name]);
    if (!attribute) refuse(`Draco data without its ${name}`);
    attribute.normalized = views.json.accessors[index].normalized === true;
  }
  setBounds(geometry, views.json.accessors[primitive.attributes.POSITION]);
  return geometry;
}

/** The embedded image of texture `index` as a three.js texture (decoded off the main thread where it can). */
async function loadTexture(views, index, info) {
  const json = views.json;
  const def = json.textures[index];
  if (!def) refuse(`texture ${index} does not exist`);
  const image = json.images[def.source];
  if (!image) refuse(`texture ${index} has no image`);
  const [bytes] = views.bytes(image.bufferView);
  const blob = new Blob([bytes], { type: image.mimeType });
  let picture;
  if (typeof createImageBitmap === 'function') {
    picture = await createImageBitmap(blob, { premultiplyAlpha: 'none', colorSpaceConversion: 'none' });
  } else { // a blob: URL, which the page's Content-Security-Policy allows for images
    const url = URL.createObjectURL(blob);
    try {
      picture = new Image();
      picture.src = url;
      await picture.decode();
    } finally {
      URL.revokeObjectURL(url);
    }
  }
  const texture = new THREE.Texture(picture);
  texture.flipY = false; // glTF's UVs start at the image's top left
  const sampler = (json.samplers || [])[def.sampler] || {};
  texture.magFilter = FILTERING[sampler.magFilter] || THREE.LinearFilter;
  texture.minFilter = FILTERING[sampler.minFilter] || THREE.LinearMipmapLinearFilter;
  texture.wrapS = WRAPPING[sampler.wrapS] || THREE.RepeatWrapping;
  texture.wrapT = WRAPPING[sampler.wrapT] || THREE.RepeatWrapping;
  texture.colorSpace = THREE.NoColorSpace; // drawn as stored, like the vertex colours
  texture.anisotropy = 4;
  const transform = (info.extensions || {})[TRANSFORM];
  if (transform) {
    if (transform.texCoord !== undefined && transform.texCoord !== 0) {
      refuse(`texture transform to texCoord ${transform.texCoord}`);
    }
    if (transform.offset) texture.offset.fromArray(transform.offset);
    if (transform.rotation) texture.rotation = transform.rotation;
    if (transform.scale) texture.repeat.fromArray(transform.scale);
  }
  texture.needsUpdate = true;
  return texture;
}

/** Material `index` for a primitive (with vertex colours when it has COLOR_0). */
async function makeMaterial(views, index, vertexColours, textures) {
  const def = (views.json.materials || [])[index] || {};
  const pbr = def.pbrMetallicRoughness || {};
  const [r, g, b] = pbr.baseColorFactor || [1, 1, 1, 1];
  const material = new THREE.MeshStandardMaterial({
    color: new THREE.Color(r, g, b), metalness: pbr.metallicFactor ?? 1, roughness: pbr.roughnessFactor ?? 1,
    side: def.doubleSided ? THREE.DoubleSide : THREE.FrontSide, vertexColors: vertexColours,
  });
  material.name = def.name || '';
  const info = pbr.baseColorTexture;
  if (info) {
    if (!textures.has(info.index)) textures.set(info.index, loadTexture(views, info.index, info));
    material.map = await textures.get(info.index);
  }
  return material;
}

function nodeTransform(object, node) {
  if (node.translation) object.position.fromArray(node.translation);
  if (node.rotation) object.quaternion.fromArray(node.rotation);
  if (node.scale) object.scale.fromArray(node.scale);
}

/**
 * Parse a GLB (ArrayBuffer). Resolves to {root, meshes: Map(segment id -> THREE.Mesh), faces, ms,
 * normalsMs, readyMs, codec}: ms is the time spent decoding and building the geometry and texture,
 * normalsMs the part of it spent computing the normals the GLB does not carry (performance.now()),
 * readyMs the wait for the decoder before (Draco's module is unpacked and instantiated on the first
 * Draco level only), codec "meshopt" or "draco" (from the GLB's extensionsUsed).
 */
export async function parseLevel(buffer) {
  const { json, bin } = readGlb(buffer);
  check(json);
  const codec = (json.extensionsUsed || []).includes(DRACO) ? 'draco' : 'meshopt';
  const waited = performance.now();
  const draco = codec === 'draco' ? await dracoReady() : (await MeshoptDecoder.ready, null);
  const start = performance.now();
  const readyMs = start - waited;
  const views = new Views(json, bin);
  const textures = new Map();
  const meshes = new Map();
  const parts = [];
  let faces = 0;

  const build = async (index, depth) => {
    const node = json.nodes[index];
    if (!node || depth > 32) refuse(`node ${index} does not exist or nests too deep`);
    let object;
    if (node.mesh !== undefined) {
      const def = json.meshes[node.mesh];
      if (!def) refuse(`node ${index}'s mesh ${node.mesh} does not exist`);
      const primitive = def.primitives[0];
      const geometry = (primitive.extensions || {})[DRACO] ? dracoGeometry(draco, views, primitive)
        : meshoptGeometry(views, primitive);
      const material = await makeMaterial(views, primitive.material, !!geometry.getAttribute('color'), textures);
      object = new THREE.Mesh(geometry, material);
      const id = (node.extras && node.extras.segment) || node.name || `mesh ${node.mesh}`;
      object.userData = { ...(node.extras || {}), segment: id, surface: material };
      meshes.set(id, object);
      parts.push(object);
      faces += geometry.index.count / 3;
    } else {
      object = new THREE.Group();
    }
    object.name = node.name || '';
    nodeTransform(object, node);
    for (const child of node.children || []) object.add(await build(child, depth + 1));
    return object;
  };

  const root = new THREE.Group();
  const scene = (json.scenes || [])[json.scene || 0];
  if (!scene) refuse('no scene');
  for (const index of scene.nodes || []) root.add(await build(index, 0));
  if (!parts.length) refuse('no mesh in the scene');
  const built = performance.now();
  const bare = parts.filter((object) => !object.geometry.getAttribute('normal'));
  if (bare.length) computeLevelNormals(bare.map((object) => object.geometry));
  const ms = performance.now() - start;
  root.updateMatrixWorld(true);
  return { root, meshes, faces, ms, normalsMs: start + ms - built, readyMs, codec };
}
