// The orbit camera of the views, placed from the view state.
import type * as THREE from 'three';
import { orbitFrame } from '../../app/analysis/geometry';
import type { Vec3, ViewState } from '../../app/analysis/state';

export const FOV_Y_DEGREES = 45;

/** How much farther the camera stands on a canvas narrower than tall, so that the same
 * `distance` frames the same width. */
export function fitFactor(aspect: number): number {
  return aspect > 0 && aspect < 1 ? 1 / aspect : 1;
}

/** The camera's distance to the orbit centre. */
export function cameraDistance(view: ViewState, radius: number, aspect: number): number {
  return view.distance * radius * fitFactor(aspect);
}

/** Puts `camera` at `distance × radius` (× fitFactor) from the target (or `center`), looking at it. */
export function orbitCamera(camera: THREE.PerspectiveCamera, view: ViewState, center: Vec3, radius: number): void {
  const target = view.target ?? center;
  const d = cameraDistance(view, radius, camera.aspect);
  const { back } = orbitFrame(view.yaw, view.pitch);
  camera.position.set(target[0] + d * back[0], target[1] + d * back[1], target[2] + d * back[2]);
  camera.near = Math.max(d / 200, radius * 1e-4);
  camera.far = d + 4 * radius;
  camera.lookAt(target[0], target[1], target[2]);
  camera.updateProjectionMatrix();
  camera.updateMatrixWorld();
}
