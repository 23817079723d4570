// The reassembly workflow's three.js views: the left and right manipulation panes (each its
// own WebGL canvas, camera and scene, showing the pane's fragment or group at its current
// poses, with numbered markers as an HTML overlay that stays readable at any zoom) and the
// result pane between them (A fixed, B at the computed pose, the contact surface highlighted,
// a ground plane with the points' drop shadows as the depth cue, optional semi-transparency).
// Drawn on demand, per view, when what the view shows changes. Reads the store; dispatches
// nothing. Picking (the point under a finger) and the test interface's screen positions are
// answered here because they need the cameras.
import * as THREE from 'three';
import { FOV_DEG, viewRadius, type CameraState } from '../../app/reassembly/camera';
import { membersOf, type Anchor } from '../../app/reassembly/doc';
import { resultPoses } from '../../app/reassembly/result';
import type { PaneView, ReassemblyState, Side } from '../../app/reassembly/state';
import type { ReassemblyStore } from '../../app/reassembly/commands';
import type { Matrix, Vec3 } from '../../app/reassembly/math';
import { pixelScale, setOpacity, shadowMaterial, splatMaterial } from './points-material';
import { MARKER_RADIUS_PX, markerColor, REASSEMBLY_BACKGROUND, TINT } from './colors';

export interface FragmentBuffers {
  id: string;
  /** Flat xyz and unit normals in the fragment's own frame. */
  positions: Float32Array;
  normals: Float32Array;
}

export interface ScreenPoint {
  x: number;
  y: number;
}

export interface ReassemblyViews {
  /** Resolves once each view has drawn a frame. */
  readonly firstFrame: Promise<void>;
  addFragment(b: FragmentBuffers): void;
  /** The contact surface of the result for input `input`: flat xyz in A's frame. */
  setContact(input: number, contactA: Float32Array, contactB: Float32Array): void;
  /** The front-most point of the pane's object under a page position, or null (background). */
  pick(side: Side, clientX: number, clientY: number): Anchor | null;
  /** The world position of a fragment's point as `view` shows it (null when not shown). */
  worldPoint(view: PaneView, anchor: Anchor): Vec3 | null;
  /** The marker of the pane nearest a page position, within its touch radius. */
  markerAt(side: Side, clientX: number, clientY: number): { pair: number } | null;
  /** Page (CSS pixel) position of a point in a view; null when off-view or hidden behind the surface. */
  screenPosition(view: PaneView, fragment: string, point: number): ScreenPoint | null;
  /** Called after the result view has drawn the result of `input`. */
  onResultDrawn(listener: (input: number) => void): void;
  /** Typical distance between neighbouring points of a fragment. */
  spacing(fragment: string): number;
  /** The GLS aid: per point κ·t of a fragment (NaN where undefined), or null to drop it. */
  setCurvature(fragment: string, values: Float32Array | null): void;
  /** The similarity query: 1 per highlighted point of a fragment, or null to clear. */
  setSimilar(fragment: string, mask: Uint8Array | null): void;
  dispose(): void;
}

interface FragmentData {
  id: string;
  geometry: THREE.BufferGeometry;
  /** Geometries sharing this fragment's attributes (the result pane's subset). */
  derived: THREE.BufferGeometry[];
  /** κ·t is attached (the curvature colouring can show). */
  hasKt: boolean;
  positions: Float32Array;
  spacing: number;
}

type Role = 'a' | 'b';

interface View {
  name: PaneView;
  element: HTMLElement;
  canvas: HTMLCanvasElement;
  renderer: THREE.WebGLRenderer;
  camera: THREE.PerspectiveCamera;
  scene: THREE.Scene;
  /** Per fragment and role, the splats of it in this view. */
  objects: Map<string, THREE.Points>;
  shadows: Map<string, THREE.Points>;
  dirty: boolean;
  /** Only the marker overlay needs updating (the pairs changed, nothing drawn in WebGL did). */
  markersDirty: boolean;
  drawn: boolean;
  width: number;
  height: number;
  /** Where each shown fragment is drawn (its coordinates to the world). */
  placed: Map<string, Matrix>;
}

const SHADOW_POINTS = 4000;
/**
 * Points drawn per fragment in the result pane (the demo's points are in random order, so a
 * prefix is a uniform subset): the result pane is redrawn at every alignment, so its cost is
 * on the latency path; splats grow to keep the surface closed.
 */
const RESULT_POINTS = 12000;

function setMatrix(o: THREE.Object3D, m: Matrix): void {
  o.matrixAutoUpdate = false;
  o.matrix.set(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14], m[15]);
  o.matrixWorldNeedsUpdate = true;
}

/** 2 × the median distance from 128 spread points to their nearest neighbour. */
function estimateSpacing(p: Float32Array): number {
  const n = p.length / 3;
  if (n < 2) return 1;
  const step = Math.max(1, Math.floor(n / 128));
  const d: number[] = [];
  for (let i = 0; i < n; i += step) {
    let best = Infinity;
    const x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    for (let j = 0; j < n; j++) {
      if (j === i) continue;
      const dx = p[3 * j] - x, dy = p[3 * j + 1] - y, dz = p[3 * j + 2] - z;
      const q = dx * dx + dy * dy + dz * dz;
      if (q < best && q > 0) best = q;
    }
    if (Number.isFinite(best)) d.push(Math.sqrt(best));
  }
  d.sort((a, b) => a - b);
  return 2 * (d[Math.floor(d.length / 2)] ?? 1);
}

export function createReassemblyViews(elements: Record<PaneView, HTMLElement>, store: ReassemblyStore): ReassemblyViews {
  const fragments = new Map<string, FragmentData>();
  const resultListeners: ((input: number) => void)[] = [];
  const pixelRatio = Math.min(window.devicePixelRatio || 1, 1.5);

  const views = {} as Record<PaneView, View>;
  for (const name of ['left', 'result', 'right'] as PaneView[]) {
    const element = elements[name];
    const canvas = document.createElement('canvas');
    canvas.className = 'pane-canvas';
    canvas.setAttribute('aria-hidden', 'true');
    element.prepend(canvas);
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance' });
    renderer.setPixelRatio(pixelRatio);
    renderer.setClearColor(REASSEMBLY_BACKGROUND, 1);
    const camera = new THREE.PerspectiveCamera(FOV_DEG, 1, 0.01, 1000);
    camera.up.set(0, 0, 1);
    const scene = new THREE.Scene();
    views[name] = { name, element, canvas, renderer, camera, scene, objects: new Map(), shadows: new Map(), dirty: true, markersDirty: false, drawn: false, width: 1, height: 1, placed: new Map() };
  }

  // result pane extras: ground, contact surface
  const ground = new THREE.Mesh(new THREE.CircleGeometry(1, 96), new THREE.MeshBasicMaterial({ color: TINT.ground }));
  ground.renderOrder = -2;
  views.result.scene.add(ground);
  const contactGeometry = new THREE.BufferGeometry();
  contactGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(0), 3));
  const contactMaterial = new THREE.PointsMaterial({ color: TINT.contact, size: 4, sizeAttenuation: false, depthTest: false, transparent: true, opacity: 0.9 });
  const contact = new THREE.Points(contactGeometry, contactMaterial);
  contact.renderOrder = 5;
  contact.frustumCulled = false;
  views.result.scene.add(contact);
  let contactInput = -1;

  // marker overlays
  const overlays = {} as Record<Side, HTMLElement>;
  const markerPositions: Record<Side, Map<number, ScreenPoint>> = { left: new Map(), right: new Map() };
  for (const side of ['left', 'right'] as Side[]) {
    const o = document.createElement('div');
    o.className = 'markers';
    views[side].element.append(o);
    overlays[side] = o;
  }

  function objectFor(view: View, fragment: string, role: Role): THREE.Points | null {
    const data = fragments.get(fragment);
    if (!data) return null;
    const key = `${fragment}:${role}`;
    let o = view.objects.get(key);
    if (!o) {
      let geometry = data.geometry;
      let spacing = data.spacing;
      const count = data.positions.length / 3;
      if (view.name === 'result' && count > RESULT_POINTS) {
        geometry = new THREE.BufferGeometry();
        geometry.setAttribute('position', data.geometry.getAttribute('position'));
        geometry.setAttribute('normal', data.geometry.getAttribute('normal'));
        const kt = data.geometry.getAttribute('kt');
        if (kt) geometry.setAttribute('kt', kt);
        const hl = data.geometry.getAttribute('hl');
        if (hl) geometry.setAttribute('hl', hl);
        geometry.setDrawRange(0, RESULT_POINTS);
        spacing *= Math.sqrt(count / RESULT_POINTS);
        data.derived.push(geometry);
      }
      o = new THREE.Points(geometry, splatMaterial({ tint: role === 'a' ? TINT.a : TINT.b, spacing }));
      o.userData.fragment = fragment;
      o.frustumCulled = false;
      view.objects.set(key, o);
      view.scene.add(o);
    }
    return o;
  }

  function shadowFor(view: View, fragment: string): THREE.Points | null {
    const data = fragments.get(fragment);
    if (!data) return null;
    let o = view.shadows.get(fragment);
    if (!o) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', data.geometry.getAttribute('position'));
      g.setDrawRange(0, SHADOW_POINTS);
      o = new THREE.Points(g, shadowMaterial());
      o.frustumCulled = false;
      o.renderOrder = -1;
      view.shadows.set(fragment, o);
      view.scene.add(o);
    }
    return o;
  }

  function placeCamera(view: View, cam: CameraState, radius: number): void {
    const d = cam.distance * radius;
    const [tx, ty, tz] = cam.target;
    view.camera.position.set(tx + d * Math.cos(cam.pitch) * Math.cos(cam.yaw), ty + d * Math.cos(cam.pitch) * Math.sin(cam.yaw), tz + d * Math.sin(cam.pitch));
    view.camera.near = Math.max(d - 4 * radius, d / 200, 1e-4);
    view.camera.far = d + 6 * radius;
    view.camera.lookAt(tx, ty, tz);
    view.camera.updateProjectionMatrix();
    view.camera.updateMatrixWorld();
  }

  function resize(view: View): void {
    const w = Math.max(1, view.element.clientWidth);
    const h = Math.max(1, view.element.clientHeight);
    if (w !== view.width || h !== view.height) {
      view.width = w;
      view.height = h;
      view.renderer.setSize(w, h, false);
      view.camera.aspect = w / h;
      view.camera.updateProjectionMatrix();
    }
  }

  /** Brings a view's scene and camera up to the state (without drawing). */
  function sync(view: View, s: ReassemblyState): void {
    resize(view);
    for (const o of view.objects.values()) o.visible = false;
    for (const o of view.shadows.values()) o.visible = false;
    view.placed.clear();
    const px = pixelScale(view.height * pixelRatio, FOV_DEG);
    const show = (fragment: string, role: Role, pose: Matrix, opacity: number) => {
      const o = objectFor(view, fragment, role);
      if (!o) return;
      o.visible = true;
      setMatrix(o, pose);
      const m = o.material as THREE.ShaderMaterial;
      m.uniforms.pxScale.value = px;
      m.uniforms.useKt.value = s.curvature.on && fragments.get(fragment)?.hasKt ? 1 : 0;
      setOpacity(m, opacity);
      view.placed.set(fragment, pose);
    };
    if (view.name === 'left' || view.name === 'right') {
      const f = s.doc.panes[view.name];
      if (f !== null) for (const m of membersOf(s.doc, f)) show(m, view.name === 'left' ? 'a' : 'b', s.doc.poses[m], 1);
    } else {
      const opacity = s.transparent ? 0.45 : 1;
      const a = s.doc.panes.left;
      if (a !== null) for (const m of membersOf(s.doc, a)) show(m, 'a', s.doc.poses[m], opacity);
      const posed = resultPoses(s);
      if (posed) for (const [m, pose] of Object.entries(posed)) show(m, 'b', pose, opacity);
      syncGround(view, s);
      contact.visible = posed !== null && contactInput >= 0 && a !== null;
      if (contact.visible && a !== null) setMatrix(contact, s.doc.poses[a]);
    }
    placeCamera(view, s.cameras[view.name], viewRadius(s, view.name));
    view.scene.updateMatrixWorld();
  }

  const corner = new THREE.Vector3();
  function syncGround(view: View, s: ReassemblyState): void {
    let low = Infinity;
    let cx = 0, cy = 0, r = 0;
    const boxes: THREE.Box3[] = [];
    for (const [fragment, pose] of view.placed) {
      const g = fragments.get(fragment)?.geometry;
      if (!g) continue;
      if (!g.boundingBox) g.computeBoundingBox();
      const m = new THREE.Matrix4().set(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5], pose[6], pose[7], pose[8], pose[9], pose[10], pose[11], 0, 0, 0, 1);
      boxes.push((g.boundingBox as THREE.Box3).clone().applyMatrix4(m));
    }
    if (boxes.length === 0) {
      ground.visible = false;
      return;
    }
    const all = boxes.reduce((a, b) => a.union(b), boxes[0].clone());
    low = all.min.z;
    all.getCenter(corner);
    cx = corner.x;
    cy = corner.y;
    r = Math.hypot(all.max.x - all.min.x, all.max.y - all.min.y);
    const gap = 0.02 * r;
    ground.visible = true;
    ground.position.set(cx, cy, low - gap);
    ground.scale.setScalar(Math.max(r, 1e-3) * 1.6);
    ground.updateMatrix();
    for (const [fragment, pose] of view.placed) {
      const sh = shadowFor(view, fragment);
      if (!sh) continue;
      sh.visible = true;
      setMatrix(sh, pose);
      const m = sh.material as THREE.ShaderMaterial;
      m.uniforms.ground.value = low - gap * 0.5;
      m.uniforms.size.value = 4 * pixelRatio;
    }
    void s;
  }

  function syncMarkers(side: Side, s: ReassemblyState): void {
    const view = views[side];
    const overlay = overlays[side];
    const seen = new Set<string>();
    markerPositions[side].clear();
    const rect = view.element.getBoundingClientRect();
    for (const p of s.doc.pairs) {
      const anchor = p[side];
      if (!anchor) continue;
      const w = worldOf(view, anchor);
      if (!w) continue;
      const sp = project(view, w);
      const key = String(p.id);
      seen.add(key);
      let el = overlay.querySelector<HTMLElement>(`[data-pair="${key}"]`);
      if (!el) {
        el = document.createElement('div');
        el.className = 'marker';
        el.dataset.pair = key;
        el.dataset.side = side;
        el.textContent = key;
        overlay.append(el);
      }
      const complete = p.left !== null && p.right !== null;
      el.style.setProperty('--marker-color', markerColor(p.id));
      el.classList.toggle('incomplete', !complete);
      el.classList.toggle('selected', s.selectedPair === p.id);
      el.setAttribute('aria-label', `pair ${p.id}${complete ? '' : ' (incomplete)'}`);
      if (sp) {
        el.hidden = false;
        el.style.transform = `translate(${sp.x - rect.left}px, ${sp.y - rect.top}px)`;
        markerPositions[side].set(p.id, sp);
      } else {
        el.hidden = true;
      }
    }
    for (const el of [...overlay.children] as HTMLElement[]) if (!seen.has(el.dataset.pair ?? '')) el.remove();
  }

  function worldOf(view: View, anchor: Anchor): Vec3 | null {
    const pose = view.placed.get(anchor.fragment);
    const data = fragments.get(anchor.fragment);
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
  /** Page position of a world point in a view (null outside the view or behind the camera). */
  function project(view: View, w: Vec3): ScreenPoint | null {
    tmp.set(w[0], w[1], w[2]).project(view.camera);
    if (!(tmp.z > -1 && tmp.z < 1) || Math.abs(tmp.x) > 1 || Math.abs(tmp.y) > 1) return null;
    const rect = view.element.getBoundingClientRect();
    return { x: rect.left + ((tmp.x + 1) / 2) * rect.width, y: rect.top + ((1 - tmp.y) / 2) * rect.height };
  }

  const raycaster = new THREE.Raycaster();
  const ndc = new THREE.Vector2();
  /** The first splat along the ray through a page position, among the view's shown objects. */
  function rayHit(view: View, s: ReassemblyState, clientX: number, clientY: number): THREE.Intersection | null {
    const rect = view.element.getBoundingClientRect();
    if (clientX < rect.left || clientX > rect.right || clientY < rect.top || clientY > rect.bottom) return null;
    ndc.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(ndc, view.camera);
    const cam = s.cameras[view.name];
    const worldPerPx = (2 * cam.distance * viewRadius(s, view.name) * Math.tan((FOV_DEG * Math.PI) / 360)) / Math.max(rect.height, 1);
    const shown = [...view.objects.values()].filter((o) => o.visible);
    let best: THREE.Intersection | null = null;
    for (const o of shown) {
      const spacing = fragments.get(o.userData.fragment as string)?.spacing ?? 0;
      raycaster.params.Points = { threshold: Math.max(3 * worldPerPx, 0.75 * spacing) };
      const hits = raycaster.intersectObject(o, false);
      if (hits.length > 0 && (!best || hits[0].distance < best.distance)) best = hits[0];
    }
    return best;
  }

  let frameScheduled = false;
  let resolveFirst!: () => void;
  const firstFrame = new Promise<void>((r) => (resolveFirst = r));

  function frame(): void {
    frameScheduled = false;
    const s = store.getState();
    // The result first: it is what the latency is measured to.
    for (const view of [views.result, views.left, views.right]) {
      if (!view.dirty && !view.markersDirty) continue;
      const draw = view.dirty;
      view.dirty = false;
      view.markersDirty = false;
      sync(view, s);
      if (draw) {
        view.renderer.render(view.scene, view.camera);
        view.drawn = true;
      }
      if (view.name !== 'result') syncMarkers(view.name, s);
      else if (draw && s.result && s.result.latencyMs === null) for (const l of resultListeners) l(s.result.input);
    }
    if (Object.values(views).every((v) => v.drawn)) resolveFirst();
  }

  function request(...names: PaneView[]): void {
    for (const n of names) views[n].dirty = true;
    schedule();
  }

  function requestMarkers(...names: Side[]): void {
    for (const n of names) views[n].markersDirty = true;
    schedule();
  }

  function schedule(): void {
    if (!frameScheduled) {
      frameScheduled = true;
      requestAnimationFrame(frame);
    }
  }

  const unsubscribe = store.subscribe((s, prev) => {
    const shared = s.doc.poses !== prev.doc.poses || s.doc.groups !== prev.doc.groups || s.fragments !== prev.fragments;
    const pairs = s.doc.pairs !== prev.doc.pairs || s.selectedPair !== prev.selectedPair;
    if (shared || s.doc.panes.left !== prev.doc.panes.left || s.cameras.left !== prev.cameras.left) request('left');
    else if (pairs) requestMarkers('left');
    if (shared || s.doc.panes.right !== prev.doc.panes.right || s.cameras.right !== prev.cameras.right) request('right');
    else if (pairs) requestMarkers('right');
    // (recording a result's latency changes nothing drawn)
    const resultChanged = s.result !== prev.result && !(s.result && prev.result && s.result.input === prev.result.input && s.result.transform === prev.result.transform);
    if (shared || s.doc.panes !== prev.doc.panes || resultChanged || s.cameras.result !== prev.cameras.result || s.transparent !== prev.transparent) request('result');
    if (s.curvature.on !== prev.curvature.on) request('left', 'right', 'result');
  });
  const observer = new ResizeObserver(() => request('left', 'right', 'result'));
  for (const v of Object.values(views)) observer.observe(v.element);
  request('left', 'right', 'result');

  return {
    firstFrame,
    addFragment(b) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(b.positions, 3));
      geometry.setAttribute('normal', new THREE.BufferAttribute(b.normals, 3));
      geometry.computeBoundingSphere();
      geometry.computeBoundingBox();
      fragments.set(b.id, { id: b.id, geometry, derived: [], hasKt: false, positions: b.positions, spacing: estimateSpacing(b.positions) });
      request('left', 'right', 'result');
    },
    setContact(input, a, b) {
      const all = new Float32Array(a.length + b.length);
      all.set(a, 0);
      all.set(b, a.length);
      contactGeometry.setAttribute('position', new THREE.BufferAttribute(all, 3));
      contactGeometry.computeBoundingSphere();
      contactInput = input;
      request('result');
    },
    pick(side, clientX, clientY) {
      const s = store.getState();
      const view = views[side];
      sync(view, s);
      const hit = rayHit(view, s, clientX, clientY);
      if (!hit || hit.index === undefined) return null;
      return { fragment: hit.object.userData.fragment as string, point: hit.index };
    },
    worldPoint(view, anchor) {
      const v = views[view];
      sync(v, store.getState());
      return worldOf(v, anchor);
    },
    markerAt(side, clientX, clientY) {
      let best: { pair: number } | null = null;
      let bestD = MARKER_RADIUS_PX * 1.6;
      for (const [pair, p] of markerPositions[side]) {
        const d = Math.hypot(p.x - clientX, p.y - clientY);
        if (d < bestD) {
          bestD = d;
          best = { pair };
        }
      }
      return best;
    },
    screenPosition(viewName, fragment, point) {
      const view = views[viewName];
      if (!view) return null;
      const s = store.getState();
      sync(view, s);
      const w = worldOf(view, { fragment, point });
      if (!w) return null;
      const sp = project(view, w);
      if (!sp) return null;
      // Hidden when the surface seen at that pixel is clearly in front of the point.
      const hit = rayHit(view, s, sp.x, sp.y);
      const dist = view.camera.position.distanceTo(tmp.set(w[0], w[1], w[2]));
      const spacing = fragments.get(fragment)?.spacing ?? 0;
      if (hit && hit.distance < dist - Math.max(3 * spacing, 0.01 * viewRadius(s, viewName))) return null;
      return sp;
    },
    onResultDrawn(listener) {
      resultListeners.push(listener);
    },
    spacing: (fragment) => fragments.get(fragment)?.spacing ?? 1,
    setCurvature(fragment, values) {
      const data = fragments.get(fragment);
      if (!data) return;
      if (values === null) {
        data.hasKt = false;
      } else {
        // NaN (no fit at that scale) travels as a large sentinel: the shader greys it
        const kt = new Float32Array(values.length);
        for (let i = 0; i < values.length; i++) kt[i] = Number.isFinite(values[i]) ? values[i] : 1e9;
        const attr = new THREE.BufferAttribute(kt, 1);
        for (const g of [data.geometry, ...data.derived]) g.setAttribute('kt', attr);
        data.hasKt = true;
      }
      request('left', 'right', 'result');
    },
    setSimilar(fragment, mask) {
      const data = fragments.get(fragment);
      if (!data) return;
      const have = data.geometry.getAttribute('hl') as THREE.BufferAttribute | undefined;
      if (mask === null) {
        if (!have) return;
        (have.array as Float32Array).fill(0);
        have.needsUpdate = true;
      } else {
        const attr = new THREE.BufferAttribute(Float32Array.from(mask), 1);
        for (const g of [data.geometry, ...data.derived]) g.setAttribute('hl', attr);
      }
      request('left', 'right', 'result');
    },
    dispose() {
      unsubscribe();
      observer.disconnect();
      for (const v of Object.values(views)) v.renderer.dispose();
    },
  };
}
