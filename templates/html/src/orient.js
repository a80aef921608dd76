// "Which way is up": turn the model by 90 degrees about the screen's horizontal or the view axis
// (each snapped to the nearest world axis, so every turn maps axes onto axes) and show the
// `up_axis = "..."` line that makes the published model stand the way it now stands.
import * as THREE from 'three';

const AXES = ['x', 'y', 'z', '-x', '-y', '-z'];
const UNIT = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0], [0, 0, -1]];

/** The signed axis name ("x", "-z", ...) nearest to `vector`, and its unit vector. */
export function nearestAxis(vector) {
  const v = vector.clone().normalize();
  let best = 0;
  for (let i = 1; i < 6; i += 1) if (v.dot(new THREE.Vector3(...UNIT[i])) > v.dot(new THREE.Vector3(...UNIT[best]))) best = i;
  return { name: AXES[best], vector: new THREE.Vector3(...UNIT[best]) };
}

export class Orientation {
  /** `pivot`: the group holding every level, turned about `centre`; `up`: the page's up vector. */
  constructor(stage, pivot, centre, { line, status }) {
    this.stage = stage;
    this.pivot = pivot;
    this.centre = centre.clone();
    this.up = stage.camera.up.clone();
    this.published = nearestAxis(this.up).name;
    this.line = line;
    this.status = status;
    this.turn = new THREE.Quaternion(); // the model's turn, world frame
    this.update();
  }

  /** Turn the model 90 degrees about `axis` ('horizontal': the screen's left-right, 'view': the line of sight). */
  rotate(axis) {
    const camera = this.stage.camera;
    camera.updateMatrixWorld();
    const screen = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, axis === 'view' ? 2 : 0);
    const about = nearestAxis(screen).vector;
    // tilting about the screen's horizontal brings the top towards the viewer; rolling turns clockwise
    const step = new THREE.Quaternion().setFromAxisAngle(about, axis === 'view' ? -Math.PI / 2 : Math.PI / 2);
    this.turn.premultiply(step);
    this.update();
  }

  reset() {
    this.turn.identity();
    this.update();
  }

  /** The scan axis that is now up on screen: the page's up carried back through the turn. */
  upAxis() {
    const back = this.up.clone().applyQuaternion(this.turn.clone().invert());
    return nearestAxis(back).name;
  }

  update() {
    // about the centre: p -> c + q (p - c)
    this.pivot.quaternion.copy(this.turn);
    this.pivot.position.copy(this.centre).sub(this.centre.clone().applyQuaternion(this.turn));
    this.pivot.updateMatrixWorld(true);
    const axis = this.upAxis();
    this.line.textContent = `up_axis = "${axis}"`;
    this.status.textContent = axis === this.published
      ? 'As published. If the model is on its side or upside down, turn it until it stands upright.'
      : `Turned: the model's ${axis} axis is now up. Put this line in publisher.toml and build again.`;
    this.stage.changed();
  }
}
