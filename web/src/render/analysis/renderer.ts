// The three.js view of the analysis: one WebGL canvas showing the current fragment's points with
// per-point colours, the picked point, its fitted sphere and neighbourhood at the current scale,
// and the highlight of a similarity query. Drawn on demand (when the state or the canvas size
// changes), never in a busy loop. Reads app state and scene buffers; never dispatches anything
// except `render/frame`. Also answers picking (screen → point) and projection (point → screen).
import * as THREE from 'three';
import { colorOf, HIGHLIGHT_RGB, type Rgb } from '../../app/colormap';
import { fieldKey, fieldSpec } from '../../app/analysis/fields';
import { fittedSphere } from '../../app/analysis/geometry';
import type { PickHit, Picker } from '../../app/analysis/ports';
import type { Fragment, Scene } from '../../app/analysis/scene';
import type { AppState, Vec3 } from '../../app/analysis/state';
import { currentFragment } from '../../app/analysis/state';
import type { AnalysisStore } from '../../app/analysis/commands';
import { BACKGROUND, MARKER_PICKED, MARKER_QUERY, NEIGHBOURHOOD, POINT_BASE, SPHERE } from './colors';
import { cameraDistance, orbitCamera, FOV_Y_DEGREES } from './camera';
import { analysisPointsMaterial, HEAD_LIGHT } from './points-material';
import { drawShaded, RadiancePass } from '../radiance-pass';
import { estimateSpacing } from '../spacing';

export interface View extends Picker {
  /** Resolves after the first frame has been drawn. */
  readonly firstFrame: Promise<void>;
  /** Where point `index` of fragment `fragmentId` is drawn, in CSS pixels of the viewport, or null
   * when it is not on the canvas (off-screen, behind the camera, or hidden behind other points). */
  screenPosition(fragmentId: string, index: number): { x: number; y: number } | null;
  /** Recomputes the point colours now (the draw follows on the next frame). */
  recolor(): void;
  /** Resolves after the next frame has been drawn (requesting one). */
  nextFrame(): Promise<void>;
  dispose(): void;
}

/** Picking radius in CSS pixels. */
const PICK_RADIUS = 8;
/** Points whose depth is within this fraction of the fragment radius of the nearest count as the front. */
const FRONT_TOLERANCE = 0.02;

interface Shown {
  fragment: Fragment;
  points: THREE.Points;
  colors: Float32Array;
  /** The state objects the colours were computed from (identity comparison). */
  colouredFrom: unknown[];
  /** The κ·t values attached for object-space Radiance Scaling (scene.radiance's), or null. */
  kt: Float32Array | null;
}

export function createView(canvas: HTMLCanvasElement, store: AnalysisStore, scene: Scene): View {
  // Colours are display (sRGB) values end to end: the colour maps, the legend's CSS gradient and
  // the pixels the tests read agree only if three.js passes them through unconverted.
  THREE.ColorManagement.enabled = false;
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance', preserveDrawingBuffer: true });
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.setClearColor(BACKGROUND, 1);
  const pixelRatio = Math.min(window.devicePixelRatio || 1, 2);
  renderer.setPixelRatio(pixelRatio);
  const camera = new THREE.PerspectiveCamera(FOV_Y_DEGREES, 1, 0.01, 100);
  const root = new THREE.Scene();
  let shown: Shown | null = null;

  // Markers: the picked point and the query point, drawn over everything.
  const marker = (color: number) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
    const m = new THREE.Points(g, new THREE.PointsMaterial({ color, size: 11 * pixelRatio, sizeAttenuation: false, depthTest: false }));
    m.renderOrder = 10;
    m.visible = false;
    m.frustumCulled = false;
    root.add(m);
    return m;
  };
  const pickedMarker = marker(MARKER_PICKED);
  const queryMarker = marker(MARKER_QUERY);
  const overlay = new THREE.Group();
  root.add(overlay);
  let overlayFrom: unknown[] = [];

  function syncFragment(state: AppState): void {
    const info = currentFragment(state);
    if (shown && (!info || shown.fragment.info.id !== info.id)) {
      root.remove(shown.points);
      shown.points.geometry.dispose();
      (shown.points.material as THREE.Material).dispose();
      shown = null;
    }
    if (!info || shown) return;
    const fragment = scene.get(info.id);
    if (!fragment) return;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(fragment.positions, 3));
    const colors = new Float32Array(fragment.positions.length);
    geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
    geometry.setAttribute('normal', new THREE.BufferAttribute(fragment.normals, 3));
    geometry.boundingSphere = new THREE.Sphere(new THREE.Vector3(...info.center), info.radius);
    const size = (info.count > 100_000 ? 2 : info.count > 20_000 ? 3 : 4) * pixelRatio;
    const points = new THREE.Points(geometry, analysisPointsMaterial(size, estimateSpacing(fragment.positions)));
    root.add(points);
    shown = { fragment, points, colors, colouredFrom: [], kt: null };
  }

  /** The colours of the current state, written into the shown geometry (when anything changed). */
  function colour(state: AppState, force = false): void {
    if (!shown) return;
    const from = [state.view.colorBy, state.view.scaleIndex, state.legend, state.query, scene.field, scene.query];
    const before = shown.colouredFrom;
    if (!force && from.every((v, i) => v === before[i])) return;
    shown.colouredFrom = from;
    const { fragment, colors } = shown;
    const n = fragment.info.count;
    const spec = fieldSpec(state.view.colorBy);
    const legend = state.legend;
    const field = scene.field;
    const usable =
      spec.palette !== 'none' &&
      legend !== null &&
      legend.colorBy === state.view.colorBy &&
      field !== null &&
      field.fragmentId === fragment.info.id &&
      field.key === fieldKey(state.view.colorBy, state.view.scaleIndex) &&
      (!spec.perScale || legend.scaleIndex === state.view.scaleIndex);
    const rgb: Rgb = [0, 0, 0];
    if (usable && spec.palette !== 'none') {
      const v = field.values;
      for (let i = 0; i < n; i++) {
        colorOf(v[i], legend.min, legend.max, spec.palette, rgb);
        colors[3 * i] = rgb[0];
        colors[3 * i + 1] = rgb[1];
        colors[3 * i + 2] = rgb[2];
      }
    } else if (state.view.colorBy === 'scan' && fragment.colors) {
      const c = fragment.colors;
      for (let i = 0; i < 3 * n; i++) colors[i] = c[i] / 255;
    } else {
      shade(fragment.normals, colors);
    }
    const q = state.query;
    const d = scene.query;
    if (q && d && d.fragmentId === fragment.info.id && d.seq === q.seq && q.status === 'ready') {
      const thr = q.threshold;
      const dv = d.values;
      for (let i = 0; i < n; i++) {
        if (dv[i] <= thr) {
          colors[3 * i] = HIGHLIGHT_RGB[0];
          colors[3 * i + 1] = HIGHLIGHT_RGB[1];
          colors[3 * i + 2] = HIGHLIGHT_RGB[2];
        } else {
          colors[3 * i] = 0.1 + 0.3 * colors[3 * i];
          colors[3 * i + 1] = 0.1 + 0.3 * colors[3 * i + 1];
          colors[3 * i + 2] = 0.12 + 0.3 * colors[3 * i + 2];
        }
      }
    }
    const attr = shown.points.geometry.getAttribute('color') as THREE.BufferAttribute;
    attr.needsUpdate = true;
  }

  /** Radiance Scaling's uniforms, and κ·t attached when object space has it for this scale. */
  function syncRadiance(state: AppState): void {
    if (!shown) return;
    const rs = state.radianceScaling;
    const m = shown.points.material as THREE.ShaderMaterial;
    const r = scene.radiance;
    const usable = rs.on && rs.mode === 'object' && r !== null && r.fragmentId === shown.fragment.info.id && r.key === fieldKey('kappa_t', state.view.scaleIndex);
    if (usable && shown.kt !== r.values) {
      // undefined κ (no fit at that scale) travels as a large sentinel: no scaling there
      const kt = Float32Array.from(r.values, (v) => (Number.isFinite(v) ? v : 1e9));
      shown.points.geometry.setAttribute('kt', new THREE.BufferAttribute(kt, 1));
      shown.kt = r.values;
    }
    m.uniforms.rsMode.value = usable ? 1 : 0;
    m.uniforms.rsGamma.value = rs.strength;
    // pixels per world unit at distance 1
    m.uniforms.pxScale.value = (canvas.clientHeight * pixelRatio) / (2 * Math.tan((FOV_Y_DEGREES * Math.PI) / 360));
  }

  let radiance: RadiancePass | null = null;
  function draw(state: AppState): void {
    drawShaded(renderer, () => (radiance ??= new RadiancePass(renderer)), root, camera, { radiance: state.radianceScaling, eyeDome: state.eyeDome });
  }

  function syncOverlay(state: AppState): void {
    const p = state.picked;
    const from = [p, state.view.scaleIndex, state.view.showSphere, state.query?.position];
    if (from.every((v, i) => v === overlayFrom[i])) return;
    overlayFrom = from;
    setMarker(pickedMarker, p?.position ?? null);
    setMarker(queryMarker, state.query && (!p || state.query.index !== p.index) ? state.query.position : null);
    for (const c of [...overlay.children]) {
      overlay.remove(c);
      disposeObject(c);
    }
    if (p?.status !== 'ready' || !state.view.showSphere) return;
    const row = p.profile[state.view.scaleIndex];
    const sphere = row ? fittedSphere(p.position, row) : null;
    if (!row || !sphere) return;
    overlay.add(capObject(sphere.foot, sphere.normal, sphere.radius, sphere.sign, sphere.t));
    overlay.add(ballObject(p.position, row.eta ?? [0, 0, 1], row.t));
  }

  function resize(): void {
    const w = Math.max(1, canvas.clientWidth);
    const h = Math.max(1, canvas.clientHeight);
    const size = renderer.getSize(new THREE.Vector2());
    if (size.x !== w || size.y !== h) renderer.setSize(w, h, false);
    camera.aspect = w / h;
  }

  function placeCamera(state: AppState): void {
    const f = currentFragment(state);
    orbitCamera(camera, state.view, f?.center ?? [0, 0, 0], f?.radius ?? 1);
  }

  let scheduled = false;
  let afterFrame: (() => void)[] = [];
  let resolveFirst!: () => void;
  let drawnOnce = false;
  const firstFrame = new Promise<void>((r) => (resolveFirst = r));

  function frame(): void {
    scheduled = false;
    const state = store.getState();
    syncFragment(state);
    colour(state);
    syncRadiance(state);
    syncOverlay(state);
    resize();
    placeCamera(state);
    draw(state);
    if (!drawnOnce) {
      drawnOnce = true;
      resolveFirst();
    }
    store.dispatch({ type: 'render/frame' });
    const waiting = afterFrame;
    afterFrame = [];
    for (const f of waiting) f();
  }

  function request(): void {
    if (!scheduled) {
      scheduled = true;
      requestAnimationFrame(frame);
    }
  }

  const unsubscribe = store.subscribe((s, prev) => {
    // A frame counter change alone needs no new frame.
    if (s.fragments !== prev.fragments || s.view !== prev.view || s.legend !== prev.legend || s.picked !== prev.picked || s.query !== prev.query || s.radianceScaling !== prev.radianceScaling || s.eyeDome !== prev.eyeDome) {
      request();
    }
  });
  const observer = new ResizeObserver(request);
  observer.observe(canvas);
  request();

  /** viewProjection of the current state, and the canvas rectangle. */
  function projector(): { m: ArrayLike<number>; rect: DOMRect } {
    const state = store.getState();
    resize();
    placeCamera(state);
    const m = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse).elements;
    return { m, rect: canvas.getBoundingClientRect() };
  }

  /** Screen position (client px) and depth (clip w) of point i, or null when outside the view. */
  function project(pos: Float32Array, i: number, m: ArrayLike<number>, rect: DOMRect): { x: number; y: number; w: number } | null {
    const x = pos[3 * i];
    const y = pos[3 * i + 1];
    const z = pos[3 * i + 2];
    const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (!(cw > 0)) return null;
    const nx = (m[0] * x + m[4] * y + m[8] * z + m[12]) / cw;
    const ny = (m[1] * x + m[5] * y + m[9] * z + m[13]) / cw;
    const nz = (m[2] * x + m[6] * y + m[10] * z + m[14]) / cw;
    if (nx < -1 || nx > 1 || ny < -1 || ny > 1 || nz < -1 || nz > 1) return null;
    return { x: rect.left + ((nx + 1) / 2) * rect.width, y: rect.top + ((1 - ny) / 2) * rect.height, w: cw };
  }

  /** Points within `radius` px of (cx, cy): [index, squared px distance, depth]. */
  function near(cx: number, cy: number, radius: number): { f: Fragment; hits: [number, number, number][] } | null {
    if (!shown) return null;
    const f = shown.fragment;
    const { m, rect } = projector();
    const pos = f.positions;
    const n = f.info.count;
    const hits: [number, number, number][] = [];
    const r2 = radius * radius;
    for (let i = 0; i < n; i++) {
      const x = pos[3 * i];
      const y = pos[3 * i + 1];
      const z = pos[3 * i + 2];
      const cw = m[3] * x + m[7] * y + m[11] * z + m[15];
      if (!(cw > 0)) continue;
      const sx = rect.left + ((m[0] * x + m[4] * y + m[8] * z + m[12]) / cw + 1) * 0.5 * rect.width;
      const sy = rect.top + (1 - (m[1] * x + m[5] * y + m[9] * z + m[13]) / cw) * 0.5 * rect.height;
      const d2 = (sx - cx) ** 2 + (sy - cy) ** 2;
      if (d2 <= r2) hits.push([i, d2, cw]);
    }
    return { f, hits };
  }

  function pick(clientX: number, clientY: number): PickHit | null {
    const found = near(clientX, clientY, PICK_RADIUS);
    if (!found || found.hits.length === 0) return null;
    const { f, hits } = found;
    let nearest = Infinity;
    for (const h of hits) nearest = Math.min(nearest, h[2]);
    const front = nearest + FRONT_TOLERANCE * f.info.radius;
    let best = -1;
    let bestD2 = Infinity;
    for (const [i, d2, w] of hits) {
      if (w <= front && d2 < bestD2) {
        best = i;
        bestD2 = d2;
      }
    }
    const p = f.positions;
    return { fragmentId: f.info.id, index: best, position: [p[3 * best], p[3 * best + 1], p[3 * best + 2]] as Vec3 };
  }

  function screenPosition(fragmentId: string, index: number): { x: number; y: number } | null {
    if (!shown || shown.fragment.info.id !== fragmentId || !(index >= 0 && index < shown.fragment.info.count)) return null;
    const { m, rect } = projector();
    const s = project(shown.fragment.positions, index, m, rect);
    if (!s) return null;
    // Hidden when some point drawn at the same place is clearly nearer the camera.
    const found = near(s.x, s.y, 2);
    const radius = shown.fragment.info.radius;
    if (found?.hits.some((h) => h[2] < s.w - FRONT_TOLERANCE * radius)) return null;
    return { x: s.x, y: s.y };
  }

  return {
    firstFrame,
    worldPerPixel() {
      const s = store.getState();
      resize();
      const d = cameraDistance(s.view, currentFragment(s)?.radius ?? 1, camera.aspect);
      return (2 * d * Math.tan((FOV_Y_DEGREES * Math.PI) / 360)) / Math.max(1, canvas.clientHeight);
    },
    pick,
    screenPosition,
    recolor() {
      syncFragment(store.getState());
      colour(store.getState(), true);
      request();
    },
    nextFrame() {
      return new Promise<void>((resolve) => {
        afterFrame.push(resolve);
        request();
      });
    },
    dispose() {
      unsubscribe();
      observer.disconnect();
      radiance?.dispose();
      renderer.dispose();
    },
  };
}

function setMarker(m: THREE.Points, p: Vec3 | null): void {
  m.visible = p !== null;
  if (!p) return;
  const a = m.geometry.getAttribute('position') as THREE.BufferAttribute;
  a.setXYZ(0, p[0], p[1], p[2]);
  a.needsUpdate = true;
}

function disposeObject(o: THREE.Object3D): void {
  o.traverse((c) => {
    const mesh = c as THREE.Mesh;
    mesh.geometry?.dispose();
    const mat = mesh.material as THREE.Material | THREE.Material[] | undefined;
    if (Array.isArray(mat)) for (const x of mat) x.dispose();
    else mat?.dispose();
  });
}

/** An orthonormal tangent pair of unit vector n. */
function tangents(n: Vec3): [THREE.Vector3, THREE.Vector3, THREE.Vector3] {
  const nn = new THREE.Vector3(...n).normalize();
  const a = Math.abs(nn.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
  const u = new THREE.Vector3().crossVectors(nn, a).normalize();
  const w = new THREE.Vector3().crossVectors(nn, u);
  return [nn, u, w];
}

/** The part of the fitted sphere within distance t of its foot point (a disc for a plane). */
function capObject(foot: Vec3, normal: Vec3, r: number, sign: number, t: number): THREE.Object3D {
  const [n, u, w] = tangents(normal);
  const rings = 12;
  const segs = 48;
  const theta = Number.isFinite(r) ? 2 * Math.asin(Math.min(1, t / (2 * r))) : 0;
  const pos: number[] = [];
  for (let j = 0; j <= rings; j++) {
    // Ring j: polar angle φ from the foot (sphere), or radius ρ (plane).
    const phi = (theta * j) / rings;
    const rho = Number.isFinite(r) ? r * Math.sin(phi) : (t * j) / rings;
    // r (cos φ − 1), written without cancellation: −2 r sin²(φ/2).
    const h = Number.isFinite(r) ? -2 * r * Math.sin(phi / 2) ** 2 * sign : 0;
    for (let k = 0; k < segs; k++) {
      const psi = (2 * Math.PI * k) / segs;
      const c = Math.cos(psi);
      const s = Math.sin(psi);
      for (let a = 0; a < 3; a++) {
        const axis = a === 0 ? 'x' : a === 1 ? 'y' : 'z';
        pos.push(foot[a] + h * n[axis] + rho * (c * u[axis] + s * w[axis]));
      }
    }
  }
  const index: number[] = [];
  for (let j = 0; j < rings; j++) {
    for (let k = 0; k < segs; k++) {
      const a = j * segs + k;
      const b = j * segs + ((k + 1) % segs);
      index.push(a, a + segs, b, b, a + segs, b + segs);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setIndex(index);
  const group = new THREE.Group();
  const mesh = new THREE.Mesh(g, new THREE.MeshBasicMaterial({ color: SPHERE, transparent: true, opacity: 0.3, side: THREE.DoubleSide, depthWrite: false }));
  const wire = new THREE.LineSegments(new THREE.WireframeGeometry(g), new THREE.LineBasicMaterial({ color: SPHERE, transparent: true, opacity: 0.55 }));
  mesh.renderOrder = 5;
  wire.renderOrder = 6;
  group.add(mesh, wire);
  return group;
}

/** Three great circles of the ball of radius t around p (the GLS neighbourhood). */
function ballObject(p: Vec3, normal: Vec3, t: number): THREE.Object3D {
  const [n, u, w] = tangents(normal);
  const group = new THREE.Group();
  for (const [a, b] of [[u, w], [n, u], [n, w]] as const) {
    const pts: THREE.Vector3[] = [];
    for (let k = 0; k < 96; k++) {
      const psi = (2 * Math.PI * k) / 96;
      pts.push(new THREE.Vector3(...p).addScaledVector(a, t * Math.cos(psi)).addScaledVector(b, t * Math.sin(psi)));
    }
    const line = new THREE.LineLoop(
      new THREE.BufferGeometry().setFromPoints(pts),
      new THREE.LineBasicMaterial({ color: NEIGHBOURHOOD, transparent: true, opacity: 0.7, depthTest: false }),
    );
    line.renderOrder = 7;
    group.add(line);
  }
  return group;
}

/** Per-point colours from normals: a fixed head light, so the shape reads without lighting. */
function shade(normals: Float32Array, out: Float32Array): void {
  const l = HEAD_LIGHT;
  for (let i = 0; i < normals.length; i += 3) {
    const k = 0.3 + 0.7 * Math.abs(normals[i] * l[0] + normals[i + 1] * l[1] + normals[i + 2] * l[2]);
    out[i] = POINT_BASE[0] * k;
    out[i + 1] = POINT_BASE[1] * k;
    out[i + 2] = POINT_BASE[2] * k;
  }
}
