// Picking a point on the surface under a page pixel, snapped to a corner of the hit triangle when one
// is within SNAP_PX on screen (so an edge or a face between corners measures exactly). The point is
// given in the world and in the model's own frame (the pivot's: relative to the scan's origin, before
// the "which way is up" turns).
import * as THREE from 'three';

export const SNAP_PX = 12;

export class SurfacePicker {
  /** `pickables()`: the meshes a pick may hit; `pivot`: the group holding the levels. */
  constructor(stage, pivot, pickables) {
    this.stage = stage;
    this.pivot = pivot;
    this.pickables = pickables;
    this.raycaster = new THREE.Raycaster();
  }

  /** The nearest hit (three's intersection) of the pickable meshes under page pixel (x, y), or null. */
  hit(x, y) {
    const rect = this.stage.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    this.stage.camera.updateMatrixWorld(); // the camera may have moved since the last frame
    this.raycaster.setFromCamera(ndc, this.stage.camera);
    return this.raycaster.intersectObjects(this.pickables(), false)[0] || null;
  }

  /** The mesh under page pixel (x, y), or null. */
  meshAt(x, y) {
    const hit = this.hit(x, y);
    return hit ? hit.object : null;
  }

  /** {world, model} (THREE.Vector3 each) of the surface point under page pixel (x, y), or null. */
  at(x, y) {
    const hit = this.hit(x, y);
    if (!hit) return null;
    const { point, face, object } = hit;
    const position = object.geometry.attributes.position;
    let best = point.clone();
    let bestPx = SNAP_PX;
    for (const index of [face.a, face.b, face.c]) {
      const corner = new THREE.Vector3().fromBufferAttribute(position, index).applyMatrix4(object.matrixWorld);
      const screen = this.stage.toScreen(corner.toArray());
      if (!screen) continue;
      const px = Math.hypot(screen[0] - x, screen[1] - y);
      if (px < bestPx) { bestPx = px; best = corner; }
    }
    this.pivot.updateMatrixWorld();
    const model = this.pivot.worldToLocal(best.clone());
    return { world: best, model };
  }

  /** The page pixel at the centre of the canvas (where keyboard picking puts a point). */
  centre() {
    const rect = this.stage.canvas.getBoundingClientRect();
    return [rect.left + rect.width / 2, rect.top + rect.height / 2];
  }

  /** The page's up axis (world) in the model's frame, (unit THREE.Vector3). */
  upInModel() {
    const turn = this.pivot.quaternion.clone().invert();
    return this.stage.camera.up.clone().applyQuaternion(turn).normalize();
  }
}
