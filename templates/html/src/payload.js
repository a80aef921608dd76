// Model payloads carried by the page: gzip bytes almost as they are in a non-executed
// <script type="application/octet-stream"> block of the windows-1252 single file (decoded by the boot
// script's window.heritageOctets; publisher/builders/html/octets.py), base64 in such a block of a single
// file without compression, or base64 text in window.HP_MODELS set by the classic script model.js
// (folder). Nothing here makes a request: file:// pages may not fetch.

/** Bytes of a base64 string (Uint8Array.fromBase64 where the browser has it). */
export function fromBase64(text) {
  const clean = text.replace(/\s+/g, '');
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(clean);
  const binary = atob(clean);
  const out = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
  return out;
}

/** Gunzip bytes with the browser's DecompressionStream. */
export async function gunzip(bytes) {
  if (typeof DecompressionStream !== 'function') {
    throw new Error('this browser cannot unpack the model (no DecompressionStream): use a current browser');
  }
  const stream = new DecompressionStream('gzip');
  // the whole input in one write: a Blob's stream would hand it over in 64 kB chunks, a task each, and
  // every frame drawn meanwhile delays the next (the column's d30 on an idle page: 11-13 ms, not 15-34)
  const writer = stream.writable.getWriter();
  writer.write(bytes).catch(() => {}); // a failure also rejects the read below: reported there
  writer.close().catch(() => {});
  try {
    return new Uint8Array(await new Response(stream.readable).arrayBuffer());
  } catch (err) { // the browser says only "Failed to fetch"
    throw new Error(`the page's model data is damaged: it does not unpack (${err.message})`);
  }
}

/** The text of level `name`: from its octet-stream block, else from model.js. */
function payloadText(name) {
  const block = document.querySelector(`script[type="application/octet-stream"][data-lod="${CSS.escape(name)}"]`);
  if (block) return block.textContent;
  const models = window.HP_MODELS || {};
  if (typeof models[name] === 'string') return models[name];
  throw new Error(`the model data of level "${name}" is missing (model.js not beside the page?)`);
}

/** The bytes of a level's text in `encoding` ("gzip+raw" or "[gzip+]base64"). */
function textBytes(text, encoding) {
  if (encoding.endsWith('base64')) return fromBase64(text);
  if (!encoding.endsWith('raw')) throw new Error(`unknown payload encoding ${encoding}`);
  if (typeof window.heritageOctets !== 'function') throw new Error('the page lacks its raw block decoder');
  return window.heritageOctets(text);
}

/** The bytes (Uint8Array) of `text` in `encoding` ("gzip+raw" or "[gzip+]base64"). */
export async function unpackText(text, encoding) {
  const bytes = textBytes(text, encoding);
  return encoding.startsWith('gzip+') ? gunzip(bytes) : bytes;
}

/** The GLB bytes (ArrayBuffer) of a level, described by config.lods[i] ({name, encoding}). */
export async function loadPayload(level) {
  const glb = await unpackText(payloadText(level.name), level.encoding);
  return glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength);
}
