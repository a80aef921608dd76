// Vertex normals of a level whose GLB carries none (html.normals = "computed"): the formula of the
// builder's geometry.vertex_normals (each face's cross product, whose length is twice its area, summed
// at its corners, then normalised; (0, 0, 1) where the sum is zero), over the whole level at once.
//
// The builder splits a level's vertices into one part per segment and, when textured, one vertex per
// (vertex, UV) pair; all parts share one integer position grid, so the copies sit on the same grid
// point. Summing over each part alone (as three's computeVertexNormals does, per geometry) would leave a
// shading seam along every segment border and UV seam. Here the copies are welded by grid point: every
// copy gets the sum of all of them. Only a vertex on the open edge of its part can have copies (a border
// or seam cuts its ring of faces open), so only those are looked up in a hash table: a vertex's ring is
// closed when each neighbour comes twice around it, which shows as a zero XOR of the neighbours' hashes
// (an open ring whose hashes cancel by chance, odds about 2^-32, keeps its own normal).
//
// The loops run as WebAssembly (normals.wat, assembled by the build): compiled before they run, they
// take the same time on a level's first call as on later ones, where JavaScript would spend most of a
// large level in its unoptimised tiers. This file lays out the module's memory and copies in and out.
import * as THREE from 'three';
import WASM from './normals.wat';

const PAGE = 65536;
const OPEN_ENTRY = 16; // bytes per open vertex: number, grid x, y, z
const SLOT = 12; // bytes per hash slot: x | y << 16, z + 1, weld number
const WELDED = 24; // bytes per weld sum: f64 x3

let compiled = null;

/** The compiled module (once per page; synchronous: it is a few hundred bytes). */
function module() {
  if (!compiled) compiled = new WebAssembly.Module(WASM);
  return compiled;
}

/** The typed array, stride and offset (in elements) behind a (possibly interleaved) attribute. */
function layout(attribute) {
  if (attribute.isInterleavedBufferAttribute) {
    return [attribute.data.array, attribute.data.stride, attribute.offset];
  }
  return [attribute.array, attribute.itemSize, 0];
}

/** Byte addresses of a level's arrays in the module's memory: {parts: [{pos, idx, end, n, base,
 * stride, source, index}], sums, ring, out, open, top} (top: the first free byte). */
function plan(geometries) {
  let at = 0;
  let base = 0;
  const parts = geometries.map((g) => {
    const [array, stride, offset] = layout(g.attributes.position);
    const n = g.attributes.position.count;
    const values = Math.min(array.length - offset, n * stride);
    const index = g.index.array;
    const part = { n, base, stride, pos: at, source: array.subarray(offset, offset + values), index };
    at += (values * 2 + 3) & ~3;
    part.idx = at;
    at += index.length * 4;
    part.end = at;
    base += n;
    return part;
  });
  const sums = at;
  const ring = sums + base * 12;
  const out = ring + base * 4;
  const open = out + base * 12;
  return { parts, vertices: base, sums, ring, out, open, top: open + base * OPEN_ENTRY };
}

/** Grow `memory` to at least `bytes`. */
function reserve(memory, bytes) {
  const pages = Math.ceil(bytes / PAGE) - memory.buffer.byteLength / PAGE;
  if (pages > 0) memory.grow(pages);
}

/**
 * Set a 'normal' attribute (Float32, unit length) on every geometry of `geometries` (BufferGeometry,
 * indexed triangles, positions on one integer grid: uint16 for meshopt levels, integral floats for
 * Draco's), computed over all of them together.
 */
export function computeLevelNormals(geometries) {
  const { exports: wasm } = new WebAssembly.Instance(module(), {});
  const { memory } = wasm;
  const layoutOf = plan(geometries);
  const { parts, sums, ring, out, open } = layoutOf;
  reserve(memory, layoutOf.top);
  for (const p of parts) { // Uint16Array.set and Uint32Array.set convert whatever type was decoded
    new Uint16Array(memory.buffer, p.pos, p.source.length).set(p.source);
    new Uint32Array(memory.buffer, p.idx, p.index.length).set(p.index);
    wasm.faceSums(p.pos, p.stride, p.idx, p.end, p.base, sums, ring);
  }
  let end = open;
  for (const p of parts) end = wasm.closeRings(p.pos, p.stride, p.base, p.n, sums, ring, out, end);
  const count = (end - open) / OPEN_ENTRY;
  if (count) {
    let slots = 1;
    while (slots < count * 2) slots <<= 1;
    const table = end;
    const welded = table + slots * SLOT;
    reserve(memory, welded + count * WELDED);
    wasm.weldOpen(open, end, table, slots - 1, welded, sums, out);
  }
  parts.forEach((p, k) => {
    const normals = new Float32Array(memory.buffer, out + p.base * 12, p.n * 3).slice();
    geometries[k].setAttribute('normal', new THREE.BufferAttribute(normals, 3));
  });
}
