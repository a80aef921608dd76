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
import * as THREE from 'three';

/** The typed array, stride and offset (in elements) behind a (possibly interleaved) attribute. */
function layout(attribute) {
  if (attribute.isInterleavedBufferAttribute) {
    return [attribute.data.array, attribute.data.stride, attribute.offset];
  }
  return [attribute.array, attribute.itemSize, 0];
}

const mix = (i) => Math.imul(i + 1, 0x9e3779b1);

/** Sum each face's cross product into `sums` at its corners, and XOR the hashes of each corner's two
 * neighbours into `ring` (zero where the ring of faces closes). */
function faceSums(array, stride, offset, index, sums, ring) {
  for (let f = 0; f < index.length; f += 3) {
    const ia = index[f] | 0, ib = index[f + 1] | 0, ic = index[f + 2] | 0;
    const a = offset + ia * stride, b = offset + ib * stride, c = offset + ic * stride;
    const ax = array[a], ay = array[a + 1], az = array[a + 2];
    const ux = array[b] - ax, uy = array[b + 1] - ay, uz = array[b + 2] - az;
    const vx = array[c] - ax, vy = array[c + 1] - ay, vz = array[c + 2] - az;
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const ha = mix(ia), hb = mix(ib), hc = mix(ic);
    let s = ia * 3;
    sums[s] += nx; sums[s + 1] += ny; sums[s + 2] += nz;
    ring[ia] ^= hb ^ hc;
    s = ib * 3;
    sums[s] += nx; sums[s + 1] += ny; sums[s + 2] += nz;
    ring[ib] ^= hc ^ ha;
    s = ic * 3;
    sums[s] += nx; sums[s + 1] += ny; sums[s + 2] += nz;
    ring[ic] ^= ha ^ hb;
  }
}

function normalise(sums, s) {
  const x = sums[s], y = sums[s + 1], z = sums[s + 2];
  const length = Math.sqrt(x * x + y * y + z * z);
  if (length > 0) {
    sums[s] = x / length;
    sums[s + 1] = y / length;
    sums[s + 2] = z / length;
  } else {
    sums[s] = 0;
    sums[s + 1] = 0;
    sums[s + 2] = 1;
  }
}

/** Normalise the sums of closed vertices in place; return the open ones (vertex numbers). */
function closeRings(sums, ring) {
  const open = [];
  for (let i = 0; i < ring.length; i += 1) {
    if (ring[i] === 0) normalise(sums, 3 * i);
    else open.push(i);
  }
  return open;
}

/** Weld the open vertices of all parts by grid point: each gets the sum over its copies, normalised. */
function weldOpen(parts) {
  let total = 0;
  for (const p of parts) total += p.open.length;
  if (!total) return;
  let size = 1;
  while (size < total * 2) size <<= 1;
  const mask = size - 1;
  const keys = new Int32Array(size * 2); // per slot: x | y << 16, z + 1 (0: empty)
  const slotId = new Int32Array(size);
  const welded = new Float64Array(total * 3);
  const ids = [];
  let count = 0;
  for (const { array, stride, offset, open, sums } of parts) {
    const id = new Int32Array(open.length);
    for (let k = 0; k < open.length; k += 1) {
      const i = open[k];
      const q = offset + i * stride;
      const x = array[q] | 0, y = array[q + 1] | 0, z = array[q + 2] | 0;
      const xy = x | (y << 16);
      let slot = (Math.imul(x, 0x9e3779b1) ^ Math.imul(y, 0x85ebca77) ^ Math.imul(z, 0xc2b2ae3d)) & mask;
      while (keys[2 * slot + 1] !== 0 && (keys[2 * slot] !== xy || keys[2 * slot + 1] !== z + 1)) {
        slot = (slot + 1) & mask;
      }
      if (keys[2 * slot + 1] === 0) {
        keys[2 * slot] = xy;
        keys[2 * slot + 1] = z + 1;
        slotId[slot] = count;
        count += 1;
      }
      const w = 3 * slotId[slot];
      id[k] = w;
      welded[w] += sums[3 * i];
      welded[w + 1] += sums[3 * i + 1];
      welded[w + 2] += sums[3 * i + 2];
    }
    ids.push(id);
  }
  parts.forEach(({ open, sums }, p) => {
    const id = ids[p];
    for (let k = 0; k < open.length; k += 1) {
      const s = 3 * open[k];
      sums[s] = welded[id[k]];
      sums[s + 1] = welded[id[k] + 1];
      sums[s + 2] = welded[id[k] + 2];
      normalise(sums, s);
    }
  });
}

/**
 * Set a 'normal' attribute (Float32, unit length) on every geometry of `geometries` (BufferGeometry,
 * indexed triangles, positions on one integer grid: uint16 for meshopt levels, integral floats for
 * Draco's), computed over all of them together.
 */
export function computeLevelNormals(geometries) {
  const parts = geometries.map((g) => {
    const [array, stride, offset] = layout(g.attributes.position);
    const n = g.attributes.position.count;
    const part = { array, stride, offset, n, sums: new Float32Array(n * 3), ring: new Int32Array(n) };
    // one index type for every level, so the code the small levels warm up is the code the large ones run
    // (a Uint16 index first and a Uint32 one later makes V8 throw the optimised code away: 25 % slower)
    const index = g.index.array instanceof Uint32Array ? g.index.array : Uint32Array.from(g.index.array);
    faceSums(array, stride, offset, index, part.sums, part.ring);
    part.open = closeRings(part.sums, part.ring);
    return part;
  });
  weldOpen(parts);
  geometries.forEach((g, k) => g.setAttribute('normal', new THREE.BufferAttribute(parts[k].sums, 3)));
}
