// Keyboard access to the 3D view (when the canvas has focus): arrows orbit, Shift+arrows pan,
// + and - zoom, 0 or Home resets, M toggles measuring, O the orthographic camera, E colour by evidence;
// while a tool that takes surface points is on, Space puts a point at the centre of the view (pan it
// there with Shift+arrows) and Enter finishes a polyline or an area; colouring by evidence with no such
// tool on, Space opens the Info of the part at the centre. Escape ends the tool that is on (from anywhere
// in the page, unless a dialog or menu has it).

export function bindKeys(viewer) {
  const { stage } = viewer;
  const controls = stage.controls;
  const step = Math.PI / 36;
  stage.canvas.addEventListener('keydown', (e) => {
    const pan = stage.canvas.clientHeight / 20;
    let handled = true;
    switch (e.key) {
      case 'ArrowLeft': if (e.shiftKey) controls.pan(pan, 0); else controls.rotateLeft(step); break;
      case 'ArrowRight': if (e.shiftKey) controls.pan(-pan, 0); else controls.rotateLeft(-step); break;
      case 'ArrowUp': if (e.shiftKey) controls.pan(0, pan); else controls.rotateUp(step); break;
      case 'ArrowDown': if (e.shiftKey) controls.pan(0, -pan); else controls.rotateUp(-step); break;
      // three's dollyOut divides the camera distance (closer), dollyIn multiplies it (farther)
      case '+': case '=': controls.dollyOut(1.15); break;
      case '-': case '_': controls.dollyIn(1.15); break;
      case '0': case 'Home': viewer.setView('default'); break;
      case 'm': case 'M': document.getElementById('hp-measure').click(); break;
      case 'o': case 'O': document.getElementById('hp-projection').click(); break;
      case 'e': case 'E': if (viewer.config.evidence) viewer.toggleEvidence(); else handled = false; break;
      case ' ': {
        const tool = viewer.activeTool();
        if (tool) tool.pick(...viewer.picker.centre()); // every tool's pick(x, y)
        else if (viewer.segments.byEvidence) viewer.pickPart(...viewer.picker.centre());
        else handled = false;
        break;
      }
      case 'Enter':
        if (viewer.measure.active) viewer.measure.finish(); else handled = false;
        break;
      default: handled = false;
    }
    if (handled) {
      e.preventDefault();
      controls.update();
      stage.changed();
    }
  });
}

/** Escape anywhere ends the surface tool that is on (the annotation dialog handles its own first). */
export function bindEscape(viewer) {
  document.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape' || e.defaultPrevented) return;
    if (viewer.endTool()) e.preventDefault();
  });
}
