// One pane of the reassembly page (left, right or result): its camera and scene, the splats of
// each fragment it shows (per role: A's tint or B's), where each is placed, and the projections
// between its world and the page. The panes share one WebGL context (views.ts): each draws into
// the page's canvas within its `canvas` element's rectangle (that element, kept for the layout
// and for pictures of the pane, has no context of its own).
import * as THREE from 'three';
import { FOV_DEG, type CameraState } from '../../app/reassembly/camera';
import type { Anchor } from '../../app/reassembly/doc';
import type { Matrix, Vec3 } from '../../app/reassembly/math';
import type { PaneView } from '../../app/reassembly/state';
import { TINT } from './colors';
import type { FragmentData } from './fragments';
import { meshMaterial, splatMaterial } from './points-material';

export interface ScreenPoint {
  x: number;
  y: number;
}

/** A, the left pane's object (fixed in the result), B, the right pane's (moved onto A), or B's snap preview (Direct). */
export type Role = 'a' | 'b' | 'ghost';

/** How a pane draws a fragment: splats, or a mesh's triangles. */
export type Surface = THREE.Points | THREE.Mesh;

export interface Pane {
  name: PaneView;
  element: HTMLElement;
  /** Where the pane is drawn on the page (the shared canvas behind it shows through). */
  canvas: HTMLCanvasElement;
  /** The renderer every pane shares. */
  renderer: THREE.WebGLRenderer;
  camera: THREE.PerspectiveCamera;
  scene: THREE.Scene;
  /** Per fragment and role, its splats (or its mesh's triangles) in this view. */
  objects: Map<string, Surface>;
  shadows: Map<string, THREE.Points>;
  dirty: boolean;
  /** Only the marker overlay needs updating (the pairs changed, nothing drawn in WebGL did). */
  markersDirty: boolean;
  drawn: boolean;
  width: number;
  height: number;
  /** Where each shown fragment is drawn (its coordinates to the world). */
  placed: Map<string, Matrix>;
  /** Until when (performance.now() ms) the pane's camera counts as moving: its frames draw at
   * most MOVING_POINTS (motion.ts), the full budget once it stops. */
  movingUntil: number;
}

/** What a fragment's splats in a pane draw at rest: a prefix of the drawn points, and the
 * spacing and radius scale that go with it. */
export interface SplatRest {
  count: number;
  spacing: number;
  radiusScale: number;
}

/**
 * Points drawn per fragment in the result pane (the demo's points are in random order, and
 * imported fragments are drawn in random order, app/reassembly/decimate.ts, so a prefix is a
 * uniform subset): the result pane is redrawn at every alignment, so its cost is
 * on the latency path; splats grow to keep the surface closed.
 */
const RESULT_POINTS = 12000;

export function createPane(name: PaneView, element: HTMLElement, renderer: THREE.WebGLRenderer): Pane {
  const canvas = document.createElement('canvas');
  canvas.className = 'pane-canvas';
  canvas.setAttribute('aria-hidden', 'true');
  element.prepend(canvas);
  const camera = new THREE.PerspectiveCamera(FOV_DEG, 1, 0.01, 1000);
  camera.up.set(0, 0, 1);
  const scene = new THREE.Scene();
  return { name, element, canvas, renderer, camera, scene, objects: new Map(), shadows: new Map(), dirty: true, markersDirty: false, drawn: false, width: 1, height: 1, placed: new Map(), movingUntil: 0 };
}

export function setMatrix(o: THREE.Object3D, m: Matrix): void {
  o.matrixAutoUpdate = false;
  o.matrix.set(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14], m[15]);
  o.matrixWorldNeedsUpdate = true;
}

/** The splats of a fragment in a pane for a role, made on first use (a subset in the result
 * pane); each pane has its own geometry over the fragment's attributes, so each can draw its own
 * prefix. */
export function objectFor(view: Pane, data: FragmentData, role: Role): Surface {
  const fragment = data.id;
  const key = `${fragment}:${role}`;
  let o = view.objects.get(key);
  if (!o) {
    const geometry = new THREE.BufferGeometry();
    for (const [name, attribute] of Object.entries(data.geometry.attributes)) geometry.setAttribute(name, attribute);
    geometry.boundingSphere = data.geometry.boundingSphere;
    geometry.boundingBox = data.geometry.boundingBox;
    data.derived.push(geometry);
    if (data.index) {
      // a mesh: its triangles, every one in every pane
      geometry.setIndex(data.index);
      o = new THREE.Mesh(geometry, meshMaterial({ tint: TINT[role] }));
      o.userData.fragment = fragment;
      o.frustumCulled = false;
      view.objects.set(key, o);
      view.scene.add(o);
      return o;
    }
    const count = view.name === 'result' ? Math.min(data.drawnCount, RESULT_POINTS) : data.drawnCount;
    geometry.setDrawRange(0, count);
    // A uniform prefix of the drawn points: its spacing, and each point's, grow as √(n / m).
    const sparser = Math.sqrt(data.drawnCount / count);
    const rest: SplatRest = { count, spacing: data.spacing * sparser, radiusScale: sparser };
    o = new THREE.Points(geometry, splatMaterial({ tint: TINT[role], spacing: rest.spacing, radiusScale: rest.radiusScale }));
    o.userData.rest = rest;
    o.userData.fragment = fragment;
    o.frustumCulled = false;
    view.objects.set(key, o);
    view.scene.add(o);
  }
  return o;
}

/** Places the pane's camera on its orbit around the target, `radius` the shown object's. */
export function placeCamera(view: Pane, cam: CameraState, radius: number): void {
  const d = cam.distance * radius;
  const [tx, ty, tz] = cam.target;
  view.camera.position.set(tx + d * Math.cos(cam.pitch) * Math.cos(cam.yaw), ty + d * Math.cos(cam.pitch) * Math.sin(cam.yaw), tz + d * Math.sin(cam.pitch));
  view.camera.near = Math.max(d - 4 * radius, d / 200, 1e-4);
  view.camera.far = d + 6 * radius;
  view.camera.lookAt(tx, ty, tz);
  view.camera.updateProjectionMatrix();
  view.camera.updateMatrixWorld();
}

/** Follows the pane element's size. */
export function resize(view: Pane): void {
  const w = Math.max(1, view.element.clientWidth);
  const h = Math.max(1, view.element.clientHeight);
  if (w !== view.width || h !== view.height) {
    view.width = w;
    view.height = h;
    view.camera.aspect = w / h;
    view.camera.updateProjectionMatrix();
  }
}

/** Points the shared renderer at the pane's rectangle of the page canvas (which covers the
 * viewport), in whole CSS pixels; its size in device pixels, or null when the pane is not on
 * the page (nothing to draw). */
export function targetPane(view: Pane): { width: number; height: number } | null {
  const r = view.canvas.getBoundingClientRect();
  const left = Math.round(r.left);
  const top = Math.round(r.top);
  const width = Math.round(r.right) - left;
  const height = Math.round(r.bottom) - top;
  if (width < 1 || height < 1) return null;
  const bottom = window.innerHeight - top - height;
  view.renderer.setViewport(left, bottom, width, height);
  view.renderer.setScissor(left, bottom, width, height);
  view.renderer.setScissorTest(true);
  const ratio = view.renderer.getPixelRatio();
  return { width: Math.round(width * ratio), height: Math.round(height * ratio) };
}

/** The world position of a fragment's point as the pane places it (null when not shown). */
export function worldOf(view: Pane, data: FragmentData | undefined, anchor: Anchor): Vec3 | null {
  const pose = view.placed.get(anchor.fragment);
  if (!pose || !data || anchor.point < 0 || 3 * anchor.point + 2 >= data.positions.length) return null;
  const p = data.positions;
  const i = 3 * anchor.point;
  return [
    pose[0] * p[i] + pose[1] * p[i + 1] + pose[2] * p[i + 2] + pose[3],
    pose[4] * p[i] + pose[5] * p[i + 1] + pose[6] * p[i + 2] + pose[7],
    pose[8] * p[i] + pose[9] * p[i + 1] + pose[10] * p[i + 2] + pose[11],
  ];
}

const tmp = new THREE.Vector3();
/** Page position of a world point in a pane (null outside the view or behind the camera). */
export function project(view: Pane, w: Vec3): ScreenPoint | null {
  tmp.set(w[0], w[1], w[2]).project(view.camera);
  if (!(tmp.z > -1 && tmp.z < 1) || Math.abs(tmp.x) > 1 || Math.abs(tmp.y) > 1) return null;
  const rect = view.element.getBoundingClientRect();
  return { x: rect.left + ((tmp.x + 1) / 2) * rect.width, y: rect.top + ((1 - tmp.y) / 2) * rect.height };
}
