// The viewer's entry point: reads the page's config, starts the stage, loads the levels of detail and
// wires the controls the page template laid out. Bundled by esbuild into one classic script.
import * as THREE from 'three';
import { $, $$, showMessage } from './dom.js';
import { Stage, LIGHTING, webglAvailable } from './stage.js';
import { loadPayload } from './payload.js';
import { parseLevel } from './loader.js';
import { Segments } from './segments.js';
import { Measure } from './measure.js';
import { KINDS } from './measures.js';
import { SurfacePicker } from './pick.js';
import { PlaneHandle, SectionPlane, ThreePointPick } from './section.js';
import { ScaleBar } from './scalebar.js';
import { chooseLevel, demandedFaces, spherePixels } from './lod.js';
import { saveScreenshot } from './screenshot.js';
import { bindEscape, bindKeys } from './keys.js';
import { Orientation } from './orient.js';
import { Pins } from './pins.js';
import { Flight } from './fly.js';
import { Notes } from './notes.js';
import { CopyTool } from './copytool.js';
// report: the Report panel and the guided tours
import { Report } from './report.js';
import { Tours } from './tour.js';

const started = performance.now();

class Viewer {
  constructor(config) {
    this.config = config;
    this.centre = new THREE.Vector3(...config.centre);
    this.radius = config.radius;
    this.stage = new Stage($('#hp-stage'), { up: config.up });
    this.stage.canvas.setAttribute('aria-label', `3D view of ${config.title}`);
    this.pivot = new THREE.Group(); // every level, turned by the orientation controls
    this.stage.scene.add(this.pivot);
    this.orientation = new Orientation(this.stage, this.pivot, this.centre,
      { line: $('#hp-up-line'), status: $('#hp-orient-status') });
    this.levels = config.lods.map(() => null); // parsed levels, by index of config.lods
    this.loading = new Map();
    this.current = -1;
    this.mode = 'auto';
    this.timings = { levels: {}, firstFrame: null, started };
    this.segments = new Segments(config.segments, () => {
      this.stage.changed();
      if (this.section) this.section.changed(); // the outline follows the parts drawn
    }, { evidence: config.evidence || null, pixelRatio: this.stage.renderer.getPixelRatio() });
    this.picker = new SurfacePicker(this.stage, this.pivot, () => this.pickables());
    this.measure = new Measure(this.stage, this.pivot, {
      units: config.units, radius: this.radius, origin: config.origin || [0, 0, 0], picker: this.picker,
      readout: $('#hp-readout'), list: $('#hp-measure-list'), finish: $('#hp-measure-finish'),
      tags: $('#hp-measure-tags'), name: config.id,
    });
    this.section = new SectionPlane(this.stage, this.pivot, {
      meshes: () => this.pickables(), centre: this.centre, radius: this.radius, origin: config.origin || [0, 0, 0],
      onChange: () => this.sectionPanel && this.sectionPanel(),
    });
    this.section.setAxis(nearestScanAxis(config.up));
    this.planeHandle = new PlaneHandle(this.stage, this.pivot, this.section, { radius: this.radius });
    this.sectionPick = new ThreePointPick(this.stage, this.pivot, this.section, this.picker, {
      radius: this.radius, status: $('#hp-section-status'),
    });
    this.scaleBar = new ScaleBar(this.stage, { bar: $('#hp-scale-bar'), label: $('#hp-scale-label'), units: config.units });
    const t0 = performance.now();
    this.pins = new Pins(this.stage, this.pivot, config.annotations || [], {
      drawn: (id) => this.segments.drawn(id), pickables: () => this.pickables(),
      busy: () => [...this.loading.keys()].some((i) => !this.levels[i]),
      cut: (point) => !!this.section && this.section.cuts(point),
    });
    this.timings.pinsMs = performance.now() - t0;
    this.flight = new Flight(this.stage);
    this.stage.controls.addEventListener('start', () => this.flight.cancel()); // the reader takes over
    this.copyTool = new CopyTool(this.stage, this.pivot, {
      pickables: () => this.pickables(), partOf: (mesh) => this.partOf(mesh), origin: config.origin || [0, 0, 0],
      radius: this.radius, box: $('#hp-note-copy'), text: $('#hp-note-toml'), hint: $('#hp-note-copy-hint'),
      button: $('#hp-note-copy-button'), status: $('#hp-note-copy-status'),
    });
    this.bindClicks();
    this.stage.onFrame(() => {
      if (this.timings.firstFrame === null && this.current >= 0) {
        this.timings.firstFrame = performance.now(); // since navigation start
      }
      if (this.mode === 'auto') this.autoLevel();
    });
  }

  /** Meshes a click may hit: the current level's solid segments. */
  pickables() {
    return this.current >= 0 && this.levels[this.current] ? this.segments.pickable(this.levels[this.current]) : [];
  }

  /** The id of the segment `mesh` draws (in any level), or null. */
  segmentOf(mesh) {
    for (const level of this.levels) {
      if (!level) continue;
      for (const [id, m] of level.meshes) if (m === mesh) return id;
    }
    return null;
  }

  /** The name of the segment `mesh` draws (in any level). */
  partOf(mesh) {
    const id = this.segmentOf(mesh);
    return id === null ? '' : (this.config.segments.find((s) => s.id === id) || { name: id }).name;
  }

  /** Colouring by evidence, a click (or Space) on a part opens its Info (kind, basis, sources, who
   * decided); true when one was hit at page pixel (x, y). */
  pickPart(x, y) {
    const id = this.segmentOf(this.picker.meshAt(x, y));
    if (id === null) return false;
    showInfo(id, false);
    const info = $(`#hp-info [data-segment-info="${id}"]`);
    const status = $('#hp-evidence-status');
    if (info && status) { // the kind and its basis, read out where the focus stays
      const words = (selector) => { const el = info.querySelector(selector); return el ? el.textContent.trim() : ''; };
      status.textContent = [words('h3'), words('.evidence-kind'), words('.evidence-basis')].filter(Boolean).join(': ');
    }
    return true;
  }

  /** A click (no drag) on the canvas: the copy tool's point, else a pin (the measure tool has its own). */
  bindClicks() {
    const canvas = this.stage.canvas;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    canvas.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) >= 5) return;
      down = null;
      if (this.copyTool.active) this.copyTool.pick(e.clientX, e.clientY);
      else if (this.sectionPick.active) this.sectionPick.pick(e.clientX, e.clientY);
      else if (!this.measure.active) {
        const note = this.pins.pick(e.clientX, e.clientY);
        if (note) this.notes.open(note.id);
        else if (this.segments.byEvidence) this.pickPart(e.clientX, e.clientY);
      }
    });
  }

  /** Parse level `index` once (resolves to the parsed level). */
  load(index) {
    if (this.levels[index]) return Promise.resolve(this.levels[index]);
    if (!this.loading.has(index)) {
      const info = this.config.lods[index];
      const promise = (async () => {
        const t0 = performance.now();
        const buffer = await loadPayload(info);
        const unpacked = performance.now() - t0;
        const level = await parseLevel(buffer);
        level.root.visible = false;
        this.pivot.add(level.root);
        this.segments.attach(level);
        this.levels[index] = level;
        this.timings.levels[info.name] = {
          unpackMs: unpacked, readyMs: level.readyMs, decodeMs: level.ms, normalsMs: level.normalsMs,
          faces: level.faces, codec: level.codec,
        };
        return level;
      })();
      this.loading.set(index, promise);
    }
    return this.loading.get(index);
  }

  /** Show level `index` (loading it first); the previous one stays on screen until it is ready. */
  async show(index) {
    const level = await this.load(index);
    this.levels.forEach((other, i) => { if (other) other.root.visible = i === index; });
    this.current = index;
    level.root.visible = true;
    this.pins.group.visible = true;
    this.section.changed(); // the outline of this level
    const info = this.config.lods[index];
    $('#hp-lod-status').textContent = `${info.label} · ${info.faces.toLocaleString('en')} faces`;
    this.stage.changed();
    document.dispatchEvent(new CustomEvent('hp-level', { detail: info.name }));
    return level;
  }

  /** Automatic level: by the model's screen size, with hysteresis; one load at a time. */
  autoLevel() {
    if (this.loading.size && [...this.loading.keys()].some((i) => !this.levels[i])) return;
    const pixels = spherePixels(this.stage.camera, this.centre, this.radius, this.stage.canvas.clientHeight);
    const next = chooseLevel(this.config.lods, this.current, demandedFaces(pixels));
    if (next !== this.current && next >= 0) this.show(next);
  }

  setMode(value) {
    this.mode = value;
    if (value === 'auto') this.autoLevel();
    else return this.show(this.config.lods.findIndex((l) => l.name === value));
    return Promise.resolve();
  }

  /** The view `id` of the config (the default when there is none). */
  view(id) {
    return this.config.views.find((v) => v.id === id) || this.config.views[0];
  }

  /** Go to view `id` at once: its camera, projection, segments and render mode (a view is a preset:
   * "Reset" shows every part again). */
  setView(id) {
    const view = this.view(id);
    this.flight.cancel();
    this.stage.setView(view, this.radius);
    this.segments.applyView(view);
    this.applySection(view);
    this.showViewName(view);
  }

  /** A view with a section plane sets it (and cuts); a plane set by a view goes with the next view. */
  applySection(view) {
    const section = this.section;
    if (view.section) {
      section.invert = false;
      section.setPlane(view.section.point, view.section.normal, { view: view.id });
      section.setOn(true);
    } else if (section.view) {
      section.view = null;
      section.setOn(false);
    }
  }

  /** Fly to view `id` (short, or instant with reduced motion); resolves when the camera is there. */
  flyTo(id) {
    const view = this.view(id);
    this.segments.applyView(view);
    this.applySection(view);
    this.showViewName(view);
    return this.flight.to(view, this.radius);
  }

  showViewName(view) {
    const menu = $('#hp-view');
    if (view.menu !== false) menu.value = view.id;
    else menu.value = ''; // a view fitted around an annotation is not in the menu: "Annotation's view"
  }

  /** Each annotation pin's page pixel (of its surface point), whether it is drawn and whether the
   * model is in front of it. */
  pinStates() {
    return this.pins.states();
  }

  /** Page pixel of a point given in scan units (relative to the model's origin). */
  toScreen(point) {
    return this.stage.toScreen(point);
  }

  state() {
    return {
      level: this.current >= 0 ? this.config.lods[this.current].name : null,
      loaded: this.config.lods.filter((_, i) => this.levels[i]).map((l) => l.name),
      shown: this.segments.shown(),
      distance: this.measure.distance,
      measurements: this.measure.records(),
      measuring: this.measure.active ? this.measure.kind : null,
      section: this.section.state(),
      scaleBar: this.scaleBar.state(),
      upAxis: this.orientation.upAxis(),
      camera: this.stage.cameraState(),
      ghosted: this.config.segments.filter((s) => this.segments.drawn(s.id) === 'ghost').map((s) => s.id),
      renderMode: this.segments.renderMode,
      colours: this.segments.colours(),
      note: this.notes ? this.notes.openId : null,
      frames: this.stage.frames,
      timings: this.timings,
    };
  }
}

/** 'x', 'y' or 'z': the scan axis nearest to `up` ((3,)). */
function nearestScanAxis(up) {
  const k = up.map(Math.abs).indexOf(Math.max(...up.map(Math.abs)));
  return 'xyz'[k];
}

function rightsLines(config) {
  return config.rights.filter(Boolean);
}

function wire(viewer) {
  const { config, segments, measure } = viewer;
  $('#hp-reset').addEventListener('click', () => viewer.setView('default'));
  $('#hp-view').addEventListener('change', (e) => viewer.setView(e.target.value));
  $('#hp-lod').addEventListener('change', (e) => viewer.setMode(e.target.value));
  const light = $('#hp-light');
  for (const [key, [label]] of Object.entries(LIGHTING)) light.add(new Option(label, key));
  light.addEventListener('change', (e) => viewer.stage.setLighting(e.target.value));
  // the tools that take clicks on the surface: one at a time (pressing one releases the others)
  const tools = [[$('#hp-measure'), measure], [$('#hp-note-tool'), viewer.copyTool],
    [$('#hp-section-pick'), viewer.sectionPick]];
  const stageBox = $('#hp-stage');
  const setTool = (button, on) => {
    for (const [other, otherTool] of tools) {
      if (other !== button && on && other.getAttribute('aria-pressed') === 'true') {
        other.setAttribute('aria-pressed', 'false');
        otherTool.setActive(false);
      }
    }
    const self = tools.find(([b]) => b === button)[1];
    button.setAttribute('aria-pressed', String(on));
    self.setActive(on);
    stageBox.classList.toggle('picking', tools.some(([b]) => b.getAttribute('aria-pressed') === 'true'));
  };
  for (const [button] of tools) {
    button.addEventListener('click', () => setTool(button, button.getAttribute('aria-pressed') !== 'true'));
  }
  /** End whichever surface tool is on (Escape); true when one was. */
  viewer.endTool = () => {
    const on = tools.find(([b]) => b.getAttribute('aria-pressed') === 'true');
    if (on) setTool(on[0], false);
    return !!on;
  };
  viewer.activeTool = () => (tools.find(([b]) => b.getAttribute('aria-pressed') === 'true') || [null, null])[1];
  wireMeasures(viewer, (on) => setTool($('#hp-measure'), on));
  wireSection(viewer);
  const projection = $('#hp-projection');
  projection.addEventListener('click', () => {
    viewer.stage.setProjection(viewer.stage.camera.isOrthographicCamera ? 'perspective' : 'orthographic');
  });
  viewer.stage.onFrame(() => {
    const ortho = String(!!viewer.stage.camera.isOrthographicCamera);
    if (projection.getAttribute('aria-pressed') !== ortho) projection.setAttribute('aria-pressed', ortho);
  });
  viewer.notes = new Notes(config.annotations || [], {
    onOpen: (note) => viewer.flyTo(note.view), onFilter: (category) => viewer.pins.setFilter(category),
  });
  $('#hp-tilt').addEventListener('click', () => viewer.orientation.rotate('horizontal'));
  $('#hp-roll').addEventListener('click', () => viewer.orientation.rotate('view'));
  $('#hp-orient-reset').addEventListener('click', () => viewer.orientation.reset());
  $('#hp-shot').addEventListener('click', () => saveScreenshot(viewer.stage,
    [viewer.evidenceKey(), ...rightsLines(config)].filter(Boolean), config.watermark, `${config.id}-view`));

  for (const item of $$('#hp-parts [data-segment]')) {
    const id = item.dataset.segment;
    item.querySelector('.hp-seg-visible').addEventListener('change', (e) => segments.setVisible(id, e.target.checked));
    item.querySelector('.hp-seg-only').addEventListener('click', () => segments.isolate(id));
    item.querySelector('.hp-seg-about').addEventListener('click', () => showInfo(id));
  }
  $('#hp-show-all').addEventListener('click', () => segments.showAll());
  $('#hp-ghost').addEventListener('change', (e) => segments.setGhost(e.target.checked));
  $('#hp-colour').addEventListener('change', (e) => {
    segments.setColourBy(e.target.checked);
    if (e.target.checked && segments.byEvidence) viewer.setEvidence(false); // the part colours, as asked
  });
  wireEvidence(viewer);
  const sync = () => {
    for (const item of $$('#hp-parts [data-segment]')) {
      item.querySelector('.hp-seg-visible').checked = segments.visible.get(item.dataset.segment);
    }
  };
  const apply = segments.onChange;
  segments.onChange = () => { sync(); apply(); };

  for (const button of $$('[data-panel]')) {
    button.addEventListener('click', () => togglePanel(button));
  }
  bindKeys(viewer);
  bindEscape(viewer);

  // report: the Report panel and the guided tours (report.js, tour.js)
  viewer.tours = new Tours(viewer, config.tours || []);
  viewer.report = new Report(viewer);
}

/** Colour by evidence: the Parts panel's checkbox (and E on the view) shows the evidence colours and
 * the legend; off, the colours before it come back. */
function wireEvidence(viewer) {
  const box = $('#hp-evidence');
  const legend = $('#hp-evidence-legend');
  const status = $('#hp-evidence-status');
  viewer.setEvidence = (on) => {
    if (!box) return;
    viewer.segments.setEvidence(on);
    box.checked = viewer.segments.byEvidence;
    legend.hidden = !viewer.segments.byEvidence;
    status.textContent = viewer.segments.byEvidence
      ? `Coloured by evidence: ${[...legend.querySelectorAll('li')].map((li) => li.textContent.replace(/\s+/g, ' ').trim()).join(' ')}`
      : 'Coloured as before.';
  };
  viewer.toggleEvidence = () => viewer.setEvidence(!viewer.segments.byEvidence);
  /** The legend as one line for a screenshot in the mode (the picture's key), else null. */
  viewer.evidenceKey = () => {
    if (!viewer.segments.byEvidence) return null;
    const patterns = { solid: 'plain', dots: 'dotted', lines: 'striped', hatch: 'cross-hatched' };
    const kinds = [...legend.querySelectorAll('li')].map((li) => {
      const pattern = Object.keys(patterns).find((p) => li.querySelector(`.pattern-${p}`));
      const parts = [...li.querySelectorAll('.evidence-parts bdi')].map((b) => b.textContent).join(', ');
      return `${li.querySelector('strong').textContent} (${patterns[pattern]}): ${parts}`;
    });
    return `Coloured by evidence. ${kinds.join('; ')}`;
  };
  if (box) box.addEventListener('change', () => viewer.setEvidence(box.checked));
}

/** The measurement panel: the kind, Finish, the exports and Delete all. */
function wireMeasures(viewer, setOn) {
  const { measure } = viewer;
  const kind = $('#hp-measure-kind');
  for (const [key, spec] of Object.entries(KINDS)) kind.add(new Option(spec.label, key));
  kind.addEventListener('change', () => {
    measure.setKind(kind.value);
    if (!measure.active) setOn(true);
  });
  $('#hp-measure-finish').addEventListener('click', () => measure.finish());
  $('#hp-measure-csv').addEventListener('click', () => measure.exportCsv());
  $('#hp-measure-geojson').addEventListener('click', () => measure.exportGeoJson());
  $('#hp-measure-clear').addEventListener('click', () => measure.removeAll());
  measure.renderList();
}

/** The section panel: on/off, the plane (an axis, or the custom one), its position, the side kept. */
function wireSection(viewer) {
  const { section } = viewer;
  const on = $('#hp-section-on');
  const plane = $('#hp-section-plane');
  const slider = $('#hp-section-offset');
  const value = $('#hp-section-value');
  const flip = $('#hp-section-flip');
  const status = $('#hp-section-status');
  const up = nearestScanAxis(viewer.config.up);
  for (const option of plane.options) {
    if (option.value === up) option.textContent += ' (horizontal)';
  }
  const units = viewer.config.units && viewer.config.units !== 'unknown' ? ` ${viewer.config.units}` : '';
  const unitsText = units ? units.trim() : 'scan units';
  const valueLabel = $('label[for="hp-section-value"]');
  const sync = () => {
    on.checked = section.on;
    plane.value = section.mode;
    plane.querySelector('option[value="custom"]').hidden = section.mode !== 'custom';
    const [low, high] = section.range();
    const position = section.position();
    const step = (high - low) / 1000;
    Object.assign(slider, { min: String(Math.min(low, position)), max: String(Math.max(high, position)), step: String(step) });
    slider.value = String(position);
    if (document.activeElement !== value) value.value = position.toFixed(4);
    flip.checked = section.invert;
    valueLabel.textContent = section.mode === 'custom'
      ? `Offset of the plane along its normal from where it was picked or set, in ${unitsText}`
      : `Position of the plane: the ${section.mode} coordinate (file coordinates), in ${unitsText}`;
    if (!section.on) { status.textContent = 'No section: the whole model is shown.'; return; }
    const axis = section.mode === 'custom' ? '' : section.mode;
    const shown = (Math.abs(position) < 5e-4 ? 0 : position).toFixed(3);
    const where = axis ? `${axis} = ${shown}${units}` : `${shown}${units} along its normal from where it was set`;
    const kept = axis ? `the part where ${axis} ${section.invert ? '>' : '<'} ${shown}`
      : `the part ${section.invert ? 'in front of' : 'behind'} the plane (seen from its normal)`;
    const from = section.view ? ` (from the view "${viewer.view(section.view).title}")` : '';
    status.textContent = `Cut at ${where}${from}; showing ${kept}. The cut is filled pink and outlined in white; drag the white handle to move it.`;
  };
  viewer.sectionPanel = sync;
  on.addEventListener('change', () => section.setOn(on.checked));
  plane.addEventListener('change', () => {
    if (plane.value !== 'custom') section.setAxis(plane.value);
    section.setOn(true);
  });
  slider.addEventListener('input', () => { section.setPosition(Number(slider.value)); section.setOn(true); });
  value.addEventListener('change', () => { section.setPosition(Number(value.value)); section.setOn(true); });
  flip.addEventListener('change', () => section.setInvert(flip.checked));
  sync();
}

/** Open the Info panel on segment `id`; `focus` moves the focus there (a pick on the view keeps it on
 * the view, so the keys go on working; the panel is announced). */
function showInfo(id, focus = true) {
  for (const section of $$('#hp-info [data-segment-info]')) section.hidden = section.dataset.segmentInfo !== id;
  const button = $('[data-panel="hp-info"]');
  const panel = $('#hp-info');
  panel.classList.add('open');
  if (button) button.setAttribute('aria-expanded', 'true');
  if (focus) panel.focus();
  else {
    const shown = $(`#hp-info [data-segment-info="${id}"]`);
    if (shown) shown.scrollIntoView({ block: 'nearest' });
  }
}

function togglePanel(button) {
  const panel = document.getElementById(button.dataset.panel);
  const open = !panel.classList.contains('open');
  panel.classList.toggle('open', open);
  button.setAttribute('aria-expanded', String(open));
}

async function start() {
  document.documentElement.classList.add('js');
  const config = JSON.parse($('#hp-config').textContent);
  if (!webglAvailable()) {
    showMessage('This browser cannot show 3D graphics (WebGL is unavailable or switched off). ' +
      'The object\'s description and licence are in the panels; try another browser or turn on ' +
      'hardware acceleration.');
    document.documentElement.classList.add('no-webgl');
    return;
  }
  const viewer = new Viewer(config);
  window.heritageViewer = viewer;
  wire(viewer);
  viewer.stage.setLighting('studio');
  viewer.setView('default');
  // first the smallest level (fast first frame), then whatever the screen size asks for
  await viewer.show(config.lods.length - 1);
  viewer.autoLevel();
  document.documentElement.classList.add('ready');
  viewer.timings.readyMs = performance.now(); // since navigation start
  viewer.ready = true;
}

start().catch((err) => {
  showMessage(`The 3D model could not be shown: ${err && err.message ? err.message : err}`);
  console.error(err);
});
