// Draco geometry for the GLB reader (loader.js), decoded on the main thread: no Worker and no fetch (a
// file:// page may do neither, and the page's Content-Security-Policy forbids both). The decoder is
// Google's Emscripten build shipped by three.js (draco_wasm_wrapper.js + draco_decoder.wasm); the page
// carries both inline, and only when one of its levels is Draco-compressed:
//   single file: <script type="application/octet-stream" id="hp-draco-wrapper"> (the wrapper's code) and
//                id="hp-draco-wasm" (the wasm bytes), in the page's payload encoding (data-encoding);
//                the wrapper runs as a blob: script, or is already an inline script of the page;
//   folder:      the classic script draco_decoder.js beside the page (the wrapper, and the wasm as
//                text in window.HP_DRACO_WASM = {encoding, text}).
// The wasm is instantiated from those bytes (Module.wasmBinary), so the wrapper never looks for a file.
import * as THREE from 'three';
import { unpackText } from './payload.js';

let ready = null;
const stats = { initMs: null };

function runScript(code) {
  return new Promise((resolve, reject) => {
    const url = URL.createObjectURL(new Blob([code], { type: 'text/javascript' }));
    const script = document.createElement('script');
    script.onload = () => { URL.revokeObjectURL(url); resolve(); };
    script.onerror = () => reject(new Error('the Draco decoder script could not be run'));
    script.src = url;
    document.head.appendChild(script);
  });
}

/** The bytes of a non-executed block, in its data-encoding. */
function blockBytes(block) {
  return unpackText(block.textContent, block.dataset.encoding);
}

async function decoderFiles() {
  let wasm;
  const wasmBlock = document.getElementById('hp-draco-wasm');
  const folder = window.HP_DRACO_WASM; // {encoding, text} from draco_decoder.js
  if (wasmBlock) wasm = await blockBytes(wasmBlock);
  else if (folder && typeof folder.text === 'string') wasm = await unpackText(folder.text, folder.encoding);
  else throw new Error('the Draco decoder is missing from the page (draco_decoder.js not beside it?)');
  if (typeof window.DracoDecoderModule !== 'function') {
    const block = document.getElementById('hp-draco-wrapper');
    if (!block) throw new Error('the Draco decoder script is missing from the page');
    await runScript(new TextDecoder().decode(await blockBytes(block)));
  }
  return wasm;
}

/** The decoder module (instantiated once); resolves when it can decode. */
export function dracoReady() {
  if (!ready) {
    ready = (async () => {
      const wasm = await decoderFiles();
      const start = performance.now();
      const draco = await new Promise((resolve, reject) => {
        // the module object is thenable in some Emscripten versions: resolve with a plain wrapper
        window.DracoDecoderModule({
          wasmBinary: wasm,
          onModuleLoaded: (module) => resolve({ module }),
          onAbort: (what) => reject(new Error(`the Draco decoder stopped: ${what}`)),
        });
      });
      stats.initMs = performance.now() - start;
      return { module: draco.module, decoder: new draco.module.Decoder() };
    })();
  }
  return ready;
}

/** Milliseconds the decoder's instantiation took (null before it ran). */
export function dracoInitMs() {
  return stats.initMs;
}

const DATA_TYPES = {
  Float32Array: ['DT_FLOAT32', 'HEAPF32'], Int8Array: ['DT_INT8', 'HEAP8'], Uint8Array: ['DT_UINT8', 'HEAPU8'],
  Int16Array: ['DT_INT16', 'HEAP16'], Uint16Array: ['DT_UINT16', 'HEAPU16'], Int32Array: ['DT_INT32', 'HEAP32'],
  Uint32Array: ['DT_UINT32', 'HEAPU32'],
};

/** Copy `count` values of a typed-array kind out of the decoder's heap through a malloc'd buffer. */
function copyOut(draco, kind, count, fill) {
  const [, heap] = DATA_TYPES[kind];
  const Ctor = globalThis[kind];
  const bytes = count * Ctor.BYTES_PER_ELEMENT;
  const ptr = draco._malloc(bytes);
  try {
    fill(bytes, ptr);
    return new Ctor(draco[heap].buffer, ptr, count).slice();
  } finally {
    draco._free(ptr);
  }
}

/**
 * One Draco mesh (Uint8Array or ArrayBuffer) as a THREE.BufferGeometry. `attributes` maps three.js
 * attribute names to Draco unique ids, `types` maps them to typed-array names ("Float32Array", ...).
 * Without a normal attribute, the loader computes normals over the whole level (normals.js).
 */
export function decodeGeometry(state, data, attributes, types) {
  const { module: draco, decoder } = state;
  const bytes = data instanceof Uint8Array ? data : new Uint8Array(data);
  const mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(bytes, bytes.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error(`Draco decoding failed: ${status.error_msg()}`);
    const geometry = new THREE.BufferGeometry();
    const points = mesh.num_points();
    const corners = mesh.num_faces() * 3;
    const wide = points > 65535;
    const index = copyOut(draco, wide ? 'Uint32Array' : 'Uint16Array', corners, (n, ptr) => (wide
      ? decoder.GetTrianglesUInt32Array(mesh, n, ptr) : decoder.GetTrianglesUInt16Array(mesh, n, ptr)));
    geometry.setIndex(new THREE.BufferAttribute(index, 1));
    for (const [name, id] of Object.entries(attributes)) {
      const attribute = decoder.GetAttributeByUniqueId(mesh, id);
      const width = attribute.num_components();
      const kind = DATA_TYPES[types[name]] ? types[name] : 'Float32Array';
      const values = copyOut(draco, kind, points * width, (n, ptr) => decoder.GetAttributeDataArrayForAllPoints(
        mesh, attribute, draco[DATA_TYPES[kind][0]], n, ptr));
      geometry.setAttribute(name, new THREE.BufferAttribute(values, width));
    }
    return geometry;
  } finally {
    draco.destroy(mesh);
  }
}
