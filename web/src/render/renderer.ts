// The three.js view: one WebGL canvas showing the scene's point clouds, drawn on demand
// (when the state or the canvas size changes), never in a busy loop. Reads app state;
// never dispatches anything except `render/frame`.
import * as THREE from 'three';
import type { Scene } from '../app/scene';
import type { AppState } from '../app/state';
import type { Store } from '../app/store';
import { BACKGROUND, POINT_BASE } from './colors';

export interface View {
  /** Resolves after the first frame has been drawn. */
  readonly firstFrame: Promise<void>;
  dispose(): void;
}

export function createView(canvas: HTMLCanvasElement, store: Store, scene: Scene): View {
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, powerPreference: 'high-performance' });
  renderer.setClearColor(BACKGROUND, 1);
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
  const root = new THREE.Scene();
  const shown = new Map<string, THREE.Points>();
  const target = new THREE.Vector3();
  let radius = 1;

  function syncClouds(state: AppState): void {
    for (const info of state.clouds) {
      if (shown.has(info.id)) continue;
      const cloud = scene.get(info.id);
      if (!cloud || info.dim !== 3) continue;
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(cloud.positions, 3));
      geometry.setAttribute('color', new THREE.BufferAttribute(shade(cloud.normals), 3));
      geometry.computeBoundingSphere();
      const points = new THREE.Points(
        geometry,
        new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: true }),
      );
      shown.set(info.id, points);
      root.add(points);
      const sphere = geometry.boundingSphere;
      if (sphere) {
        target.copy(sphere.center);
        radius = Math.max(sphere.radius, 1e-9);
      }
    }
  }

  function placeCamera(state: AppState): void {
    const { yaw, pitch, distance } = state.view;
    const d = distance * radius;
    camera.position.set(
      target.x + d * Math.cos(pitch) * Math.sin(yaw),
      target.y + d * Math.sin(pitch),
      target.z + d * Math.cos(pitch) * Math.cos(yaw),
    );
    camera.near = d / 100;
    camera.far = d * 10;
    camera.lookAt(target);
  }

  function resize(): void {
    const w = Math.max(1, canvas.clientWidth);
    const h = Math.max(1, canvas.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }

  let scheduled = false;
  let resolveFirst!: () => void;
  const firstFrame = new Promise<void>((r) => (resolveFirst = r));

  function frame(): void {
    scheduled = false;
    const state = store.getState();
    syncClouds(state);
    resize();
    placeCamera(state);
    renderer.render(root, camera);
    if (state.frames === 0) resolveFirst();
    store.dispatch({ type: 'render/frame' });
  }

  function request(): void {
    if (!scheduled) {
      scheduled = true;
      requestAnimationFrame(frame);
    }
  }

  const unsubscribe = store.subscribe((s, prev) => {
    // A frame counter change alone needs no new frame.
    if (s.clouds !== prev.clouds || s.view !== prev.view) request();
  });
  const observer = new ResizeObserver(request);
  observer.observe(canvas);
  request();

  return {
    firstFrame,
    dispose() {
      unsubscribe();
      observer.disconnect();
      renderer.dispose();
    },
  };
}

/** Per-point colours from normals: a fixed head light, so the shape reads without lighting. */
function shade(normals: Float32Array): Float32Array {
  const out = new Float32Array(normals.length);
  const l = [0.4, 0.6, 0.7];
  for (let i = 0; i < normals.length; i += 3) {
    const k = 0.35 + 0.65 * Math.abs(normals[i] * l[0] + normals[i + 1] * l[1] + normals[i + 2] * l[2]);
    out[i] = POINT_BASE[0] * k;
    out[i + 1] = POINT_BASE[1] * k;
    out[i + 2] = POINT_BASE[2] * k;
  }
  return out;
}
