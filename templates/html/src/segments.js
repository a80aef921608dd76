// Segment layers: visible / hidden (or ghosted) per segment, isolate, colour by segment or by evidence,
// and the render mode a view asks for (solid, transparent, wireframe, solid with wireframe). The state
// lives here once and is applied to every loaded level, so switching level keeps what the user chose.
import * as THREE from 'three';
import { evidenceMaterials } from './evidence.js';

export class Segments {
  /** `segments`: [{id, name, colour: [r, g, b]}] from the page's config; `evidence`: its evidence
   * ({kinds, segments}, or null: no evidence mode), drawn with strokes `pixelRatio` pixels wide. */
  constructor(segments, onChange, { evidence = null, pixelRatio = 1 } = {}) {
    this.list = segments;
    this.visible = new Map(segments.map((s) => [s.id, true]));
    this.ghost = false;
    this.viewGhosts = new Set(); // segments a view draws see-through (without the "ghost" option)
    this.renderMode = 'solid';
    this.variants = new WeakMap(); // material -> {mode: its variant for that render mode}
    this.colourBy = false;
    this.byEvidence = false; // over colourBy while on; colourBy is kept for when it goes off
    this.evidenceMaterials = evidence ? evidenceMaterials(evidence, pixelRatio) : new Map();
    this.levels = [];
    this.onChange = onChange;
    this.ghostMaterial = new THREE.MeshStandardMaterial({
      color: 0x9aa0a6, transparent: true, opacity: 0.15, depthWrite: false, metalness: 0, roughness: 1,
    });
    this.colourMaterials = new Map(segments.map((s) => [s.id, new THREE.MeshStandardMaterial({
      color: new THREE.Color(s.colour[0] / 255, s.colour[1] / 255, s.colour[2] / 255),
      metalness: 0, roughness: 0.9, side: THREE.DoubleSide,
    })]));
    this.wireMaterial = new THREE.MeshBasicMaterial({
      color: 0x111111, wireframe: true, transparent: true, opacity: 0.45, depthWrite: false,
    });
  }

  /** Take a view's segments ({visible: ids or null for all, ghosted: ids}) and render mode. */
  applyView(view) {
    const ghosted = new Set(view.ghosted || []);
    for (const key of this.visible.keys()) {
      this.visible.set(key, !ghosted.has(key) && (!view.visible || view.visible.includes(key)));
    }
    this.viewGhosts = ghosted;
    this.renderMode = view.renderMode || 'solid';
    this.apply();
  }

  /** How a segment is drawn: "solid", "ghost" or "hidden". */
  drawn(id) {
    if (this.visible.get(id) !== false) return 'solid';
    return this.ghost || this.viewGhosts.has(id) ? 'ghost' : 'hidden';
  }

  /** `material` as the render mode draws it (variants made once per material). */
  variant(material) {
    const mode = this.renderMode;
    if (mode === 'solid') return material;
    let made = this.variants.get(material);
    if (!made) this.variants.set(material, made = {});
    if (!made[mode]) {
      const copy = material.clone();
      // clone() keeps neither the shader change nor its defines (an evidence pattern's)
      Object.assign(copy, { defines: { ...material.defines }, onBeforeCompile: material.onBeforeCompile });
      if (mode === 'transparent') Object.assign(copy, { transparent: true, opacity: 0.45, depthWrite: false });
      if (mode === 'wireframe') copy.wireframe = true;
      // the solid under its wireframe is pushed back a little so the lines are not lost in it
      if (mode === 'solid-wireframe') Object.assign(copy, { polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 });
      made[mode] = copy;
    }
    return made[mode];
  }

  /** The wireframe drawn over `mesh` in the solid-wireframe mode (made when first needed). */
  wire(mesh, on) {
    if (!on && !mesh.userData.wire) return;
    if (!mesh.userData.wire) {
      mesh.userData.wire = new THREE.Mesh(mesh.geometry, this.wireMaterial);
      mesh.userData.wire.raycast = () => {}; // never picked: the surface under it is
      mesh.add(mesh.userData.wire);
    }
    mesh.userData.wire.visible = on;
  }

  /** Take a parsed level ({meshes}) under this state. */
  attach(level) {
    this.levels.push(level);
    this.apply();
  }

  setVisible(id, on) {
    this.visible.set(id, !!on);
    if (!on) this.viewGhosts.delete(id); // hidden, as asked, even where a view ghosted it
    this.apply();
  }

  /** Only `id` visible (the others hidden, or ghosted when ghosting is on). */
  isolate(id) {
    for (const key of this.visible.keys()) this.visible.set(key, key === id);
    this.viewGhosts.clear();
    this.apply();
  }

  showAll() {
    for (const key of this.visible.keys()) this.visible.set(key, true);
    this.viewGhosts.clear();
    this.apply();
  }

  setGhost(on) {
    this.ghost = !!on;
    this.apply();
  }

  setColourBy(on) {
    this.colourBy = !!on;
    this.apply();
  }

  /** Colour by evidence on or off (off: the colours before it, by part or the surface's own). */
  setEvidence(on) {
    this.byEvidence = !!on && this.evidenceMaterials.size > 0;
    this.apply();
  }

  /** What colours the solid parts: "evidence", "part" or "surface". */
  colours() {
    if (this.byEvidence) return 'evidence';
    return this.colourBy ? 'part' : 'surface';
  }

  /** Ids of the segments drawn solid. */
  shown() {
    return this.list.filter((s) => this.visible.get(s.id)).map((s) => s.id);
  }

  /** Meshes a pick may hit: those drawn solid in `level`. */
  pickable(level) {
    return this.shown().map((id) => level.meshes.get(id)).filter(Boolean);
  }

  apply() {
    for (const level of this.levels) {
      for (const [id, mesh] of level.meshes) {
        const drawn = this.drawn(id);
        const on = drawn === 'solid';
        mesh.visible = drawn !== 'hidden';
        if (!on) mesh.material = this.ghostMaterial;
        else if (this.byEvidence && this.evidenceMaterials.has(id)) mesh.material = this.variant(this.evidenceMaterials.get(id));
        else if (this.colourBy) mesh.material = this.variant(this.colourMaterials.get(id) || mesh.userData.surface);
        else mesh.material = this.variant(mesh.userData.surface);
        this.wire(mesh, on && this.renderMode === 'solid-wireframe');
        mesh.renderOrder = on && this.renderMode !== 'transparent' ? 0 : 1; // see-through parts after the solid ones
      }
    }
    if (this.onChange) this.onChange();
  }
}
