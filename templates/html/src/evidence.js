// "Colour by evidence": one material per evidence kind (surveyed, restored, reconstructed, hypothesis),
// its colour from the page's config and its own pattern drawn over the surface in screen space (none,
// dots, diagonal lines, cross-hatching; the legend's swatches repeat them), so the kind reads without
// its colour. The pattern darkens the albedo and keeps its hue: "flat" light shows the colour as it is
// between the strokes.
import * as THREE from 'three';

/** Pattern numbers, as publisher/builders/html/evidence.py's PATTERNS. */
export const PATTERNS = ['solid', 'dots', 'lines', 'hatch'];
const STROKE = '0.45'; // the strokes' share of the colour

const PATTERN_GLSL = `
float hpPattern(vec2 p) {
#if HP_PATTERN == 1
  return length(mod(p, 7.0) - 3.5) < 1.7 ? ${STROKE} : 1.0;
#elif HP_PATTERN == 2
  return mod(p.x + p.y, 9.0) < 2.5 ? ${STROKE} : 1.0;
#elif HP_PATTERN == 3
  return (mod(p.x + p.y, 10.0) < 2.0 || mod(p.x - p.y, 10.0) < 2.0) ? ${STROKE} : 1.0;
#else
  return 1.0;
#endif
}
`;

/** The shader change, shared by every patterned material (its defines tell the pattern). */
function addPattern(shader) {
  shader.fragmentShader = shader.fragmentShader
    .replace('#include <common>', `#include <common>\n${PATTERN_GLSL}`)
    .replace('#include <color_fragment>', '#include <color_fragment>\n\tdiffuseColor.rgb *= hpPattern(gl_FragCoord.xy / HP_PX);');
}

/** A surface material of `colour` ([r, g, b] 0-255) with pattern `pattern` (an index of PATTERNS),
 * its strokes `pixelRatio` device pixels per CSS pixel wide. */
export function evidenceMaterial(colour, pattern, pixelRatio) {
  const material = new THREE.MeshStandardMaterial({
    color: new THREE.Color(colour[0] / 255, colour[1] / 255, colour[2] / 255),
    metalness: 0, roughness: 0.9, side: THREE.DoubleSide,
  });
  material.defines = { ...material.defines, HP_PATTERN: pattern, HP_PX: Number(pixelRatio || 1).toFixed(3) };
  material.onBeforeCompile = addPattern;
  return material;
}

/** {segment id: material} for the config's `evidence` ({kinds: {kind: {colour, pattern}}, segments:
 * {id: kind}}), one material per kind. */
export function evidenceMaterials(evidence, pixelRatio) {
  const byKind = new Map(Object.entries(evidence.kinds)
    .map(([kind, k]) => [kind, evidenceMaterial(k.colour, k.pattern, pixelRatio)]));
  return new Map(Object.entries(evidence.segments).map(([id, kind]) => [id, byKind.get(kind)]));
}
