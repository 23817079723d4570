// The reassembly workflow's three.js views: the left and right manipulation panes (pane.ts: each
// its own camera and scene, showing the pane's fragment or group at its current poses, with
// numbered markers as an HTML overlay, markers.ts, and the continuity marks drawn in their
// colours on the points, fragments.ts `setMarks`) and the result pane between them
// (A fixed, B at the computed pose, semi-transparent on demand, with the contact surface, a
// ground plane and the points' drop shadows: result-view.ts). Drawn on demand, per view, when
// what the view shows changes. Reads the store; dispatches nothing. Picking (picking.ts: the
// point under a finger, the skin brush's points) and the test interface's screen positions are
// answered here because they need the cameras.
//
// One WebGL context draws every pane (as three.js's multiple-elements example): a canvas fixed
// over the viewport behind the page, each pane drawn within its rectangle (viewport and
// scissor), so each fragment's points are uploaded to the GPU once, not once per pane, and a
// page start creates one context instead of three. The canvas keeps its pixels between frames
// (preserveDrawingBuffer): a frame redraws only the panes whose content changed.
import * as THREE from 'three';
import { FOV_DEG, viewRadius } from '../../app/reassembly/camera';
import type { ReassemblyStore } from '../../app/reassembly/commands';
import { type Anchor, membersOf } from '../../app/reassembly/doc';
import { marksOf } from '../../app/reassembly/marks';
import { multiply, type Matrix, type Vec3 } from '../../app/reassembly/math';
import { posesAt } from '../../app/reassembly/direct';
import { resultPoses } from '../../app/reassembly/result';
import type { PaneView, ReassemblyState, Side } from '../../app/reassembly/state';
import { createFragmentData, type FragmentBuffers, type FragmentData, fileIndexOf, setCurvature, setMarks, setSimilar, setSplatRadii } from './fragments';
import { createFrameCounter, type FrameStats } from './frame-stats';
import { createMarkers } from './markers';
import { atRest, drawnByFragment, lighten, MOVING_POINTS, MOVING_SETTLE_MS, pointsDrawn, sightOf } from './motion';
import { REASSEMBLY_BACKGROUND } from './colors';
import { createPane, objectFor, type Pane, placeCamera, project, type Role, resize, type ScreenPoint, setMatrix, targetPane, worldOf } from './pane';
import { brushHits, rayHit } from './picking';
import { pixelScale, setOpacity } from './points-material';
import { drawShaded, RadiancePass } from '../radiance-pass';
import { createResultScenery } from './result-view';

export type { FragmentBuffers } from './fragments';
export type { FrameStats } from './frame-stats';

/** Opacity of the snap preview (Direct). */
const PREVIEW_OPACITY = 0.4;
export type { ScreenPoint } from './pane';

export interface ReassemblyViews {
  /** Resolves once each view has drawn a frame. */
  readonly firstFrame: Promise<void>;
  addFragment(b: FragmentBuffers): void;
  /** Forgets a fragment's GPU data (a session replaced). */
  removeFragment(id: string): void;
  /** The contact surface of the result for input `input`: flat xyz in A's frame. */
  setContact(input: number, contactA: Float32Array, contactB: Float32Array): void;
  /** The front-most point of the pane's object under a page position, or null (background). */
  pick(side: Side, clientX: number, clientY: number): Anchor | null;
  /** The visible points of the pane's object within `radiusPx` of a page segment ("Mark skin"). */
  brush(side: Side, from: { x: number; y: number }, to: { x: number; y: number }, radiusPx: number): Anchor[];
  /** The world position of a fragment's point as `view` shows it (null when not shown). */
  worldPoint(view: PaneView, anchor: Anchor): Vec3 | null;
  /** The marker of the pane nearest a page position, within its touch radius. */
  markerAt(side: Side, clientX: number, clientY: number): { pair: number } | null;
  /** Page (CSS pixel) position of a point in a view; null when off-view or hidden behind the surface. */
  screenPosition(view: PaneView, fragment: string, point: number): ScreenPoint | null;
  /** Called after the result view has drawn the result of `input`. */
  onResultDrawn(listener: (input: number) => void): void;
  /** Called after the result view has drawn Direct's hand pose number `seq`. */
  onHandDrawn(listener: (seq: number) => void): void;
  /** Typical distance between neighbouring points of a fragment. */
  spacing(fragment: string): number;
  /** The GLS aid: per point κ·t of a fragment (NaN where undefined), or null to drop it. */
  setCurvature(fragment: string, values: Float32Array | null): void;
  /** The similarity query: 1 per highlighted point of a fragment, or null to clear. */
  setSimilar(fragment: string, mask: Uint8Array | null): void;
  /** Each drawn point's splat radius (drawn order), once computed: the surface closes where sparse. */
  setSplatRadii(fragment: string, radii: Float32Array): void;
  /** The fragment is drawn with its points' own splat radii. */
  hasSplatRadii(fragment: string): boolean;
  /** The fragment is drawn as its mesh's triangles. */
  isMesh(fragment: string): boolean;
  /** The frames drawn lately (state().frame). */
  frameStats(): FrameStats;
  dispose(): void;
}

/** `budget`: the points a pane draws at most, all its fragments together. */
export function createReassemblyViews(elements: Record<PaneView, HTMLElement>, store: ReassemblyStore, budget: number): ReassemblyViews {
  const fragments = new Map<string, FragmentData>();
  const resultListeners: ((input: number) => void)[] = [];
  const handListeners: ((seq: number) => void)[] = [];
  const pixelRatio = Math.min(window.devicePixelRatio || 1, 1.5);

  const canvas = document.createElement('canvas');
  canvas.className = 'panes-canvas';
  canvas.setAttribute('aria-hidden', 'true');
  document.body.prepend(canvas);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, alpha: true, preserveDrawingBuffer: true, powerPreference: 'high-performance' });
  renderer.setPixelRatio(pixelRatio);
  renderer.setClearColor(REASSEMBLY_BACKGROUND, 1);
  /** Follows the viewport; a resized canvas loses its pixels: every pane is drawn again. */
  function fitCanvas(): boolean {
    const size = renderer.getSize(new THREE.Vector2());
    if (size.x === window.innerWidth && size.y === window.innerHeight) return false;
    renderer.setSize(window.innerWidth, window.innerHeight);
    return true;
  }
  fitCanvas();

  const views = {} as Record<PaneView, Pane>;
  for (const name of ['left', 'result', 'right'] as PaneView[]) views[name] = createPane(name, elements[name], renderer);
  const result = createResultScenery(views.result, fragments, pixelRatio);
  const markers = createMarkers(views, fragments);

  /** Brings a view's scene and camera up to the state (without drawing). */
  function sync(view: Pane, s: ReassemblyState): void {
    resize(view);
    for (const o of view.objects.values()) o.visible = false;
    for (const o of view.shadows.values()) o.visible = false;
    view.placed.clear();
    const px = pixelScale(view.height * pixelRatio, FOV_DEG);
    const rs = s.radianceScaling;
    const show = (fragment: string, role: Role, pose: Matrix, opacity: number) => {
      const data = fragments.get(fragment);
      if (!data) return;
      const o = objectFor(view, data, role);
      o.visible = true;
      setMatrix(o, pose);
      const m = o.material as THREE.ShaderMaterial;
      m.uniforms.pxScale.value = px;
      m.uniforms.useKt.value = s.curvature.on && data.hasKt ? 1 : 0;
      m.uniforms.useRadius.value = data.hasRadius ? 1 : 0;
      m.uniforms.rsMode.value = rs.on && rs.mode === 'object' ? 1 : 0;
      m.uniforms.rsGamma.value = rs.strength;
      // the continuity marks show where they are drawn: the manipulation panes
      m.uniforms.useMarks.value = view.name === 'result' ? 0 : 1;
      setOpacity(m, opacity);
      // the snap preview is drawn, not placed: picking and screen positions see B where the hand is
      if (role !== 'ghost') view.placed.set(fragment, pose);
    };
    if (view.name === 'left' || view.name === 'right') {
      const f = s.doc.panes[view.name];
      if (f !== null) for (const m of membersOf(s.doc, f)) show(m, view.name === 'left' ? 'a' : 'b', s.doc.poses[m], 1);
    } else {
      const opacity = s.transparent ? 0.45 : 1;
      const a = s.doc.panes.left;
      // Direct: B where the hand holds it, the snap preview semi-transparent, all turned by the second hand
      const hand = s.direct.on ? s.direct.handPose : null;
      const turn = (pose: Matrix) => (hand ? multiply(s.direct.aTurn, pose) : pose);
      if (a !== null) for (const m of membersOf(s.doc, a)) show(m, 'a', turn(s.doc.poses[m]), opacity);
      const posed = hand ? posesAt(s.doc, hand) : resultPoses(s);
      if (posed) for (const [m, pose] of Object.entries(posed)) show(m, 'b', turn(pose), opacity);
      const preview = hand && s.direct.preview ? posesAt(s.doc, s.direct.preview.transform) : null;
      if (preview) for (const [m, pose] of Object.entries(preview)) show(m, 'ghost', turn(pose), PREVIEW_OPACITY);
      result.syncGround(view);
      // the contact surface is the aligned pose's: not drawn for another alternative
      const aligned = s.result !== null && s.result.transform === s.result.aligned;
      result.syncContact(posed !== null && hand === null && aligned, a !== null ? s.doc.poses[a] : null);
    }
    placeCamera(view, s.cameras[view.name], viewRadius(s, view.name));
    view.scene.updateMatrixWorld();
  }

  /** Each pane's screen pass (screen-space Radiance Scaling, eye-dome lighting), made on first use. */
  const radiance = new Map<PaneView, RadiancePass>();
  function drawView(view: Pane, s: ReassemblyState): void {
    const target = targetPane(view);
    if (!target) return;
    const moving = view.movingUntil > performance.now();
    // the budget goes where the fragments show: none outside the view, the most to the largest on screen
    const lighter = lighten(view, moving ? Math.min(MOVING_POINTS, budget) : budget, sightOf(view.camera, target.width, target.height));
    const pass = () => {
      let p = radiance.get(view.name);
      if (!p) {
        p = new RadiancePass(renderer);
        radiance.set(view.name, p);
      }
      return p;
    };
    drawShaded(renderer, pass, view.scene, view.camera, { radiance: s.radianceScaling, eyeDome: s.eyeDome, width: target.width, height: target.height });
    frames.drew(view.name, pointsDrawn(view), moving && lighter.length > 0, drawnByFragment(view));
    // back to rest: picking and the next still frame see every drawn point
    for (const o of lighter) atRest(o);
  }

  /** The pane's camera moved: lighter frames until it stops, then one at rest. */
  function cameraMoved(name: PaneView): void {
    const view = views[name];
    view.movingUntil = performance.now() + MOVING_SETTLE_MS;
    clearTimeout(settleTimers.get(name));
    settleTimers.set(
      name,
      setTimeout(() => request(name), MOVING_SETTLE_MS + 5),
    );
  }
  const settleTimers = new Map<PaneView, ReturnType<typeof setTimeout>>();

  const frames = createFrameCounter();

  let frameScheduled = false;
  /** The panes moved or changed size since the last frame. */
  let relayout = false;
  let resolveFirst!: () => void;
  const firstFrame = new Promise<void>((r) => {
    resolveFirst = r;
  });

  function frame(): void {
    frameScheduled = false;
    const start = performance.now();
    const s = store.getState();
    if (fitCanvas() || relayout) {
      // what was drawn where a pane no longer is would cover the page: clear it all
      relayout = false;
      renderer.setScissorTest(false);
      renderer.setClearColor(0x000000, 0);
      renderer.clear();
      renderer.setClearColor(REASSEMBLY_BACKGROUND, 1);
      for (const v of Object.values(views)) v.dirty = true;
    }
    let drew = false;
    // The result first: it is what the latency is measured to.
    for (const view of [views.result, views.left, views.right]) {
      if (!view.dirty && !view.markersDirty) continue;
      const draw = view.dirty;
      view.dirty = false;
      view.markersDirty = false;
      sync(view, s);
      if (draw) {
        drawView(view, s);
        view.drawn = true;
        drew = true;
      }
      if (view.name !== 'result') markers.sync(view, view.name, s);
      else if (draw && s.result && s.result.latencyMs === null) for (const l of resultListeners) l(s.result.input);
      if (view.name === 'result' && draw && s.direct.on) for (const l of handListeners) l(s.direct.seq);
    }
    if (drew) frames.frame(start);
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
    for (const name of ['left', 'right', 'result'] as const) if (s.cameras[name] !== prev.cameras[name]) cameraMoved(name);
    if (shared || s.doc.panes.left !== prev.doc.panes.left || s.cameras.left !== prev.cameras.left) request('left');
    else if (pairs) requestMarkers('left');
    if (shared || s.doc.panes.right !== prev.doc.panes.right || s.cameras.right !== prev.cameras.right) request('right');
    else if (pairs) requestMarkers('right');
    // (recording a result's latency changes nothing drawn)
    const resultChanged = s.result !== prev.result && !(s.result && prev.result && s.result.input === prev.result.input && s.result.transform === prev.result.transform);
    if (shared || s.doc.panes !== prev.doc.panes || resultChanged || s.cameras.result !== prev.cameras.result || s.transparent !== prev.transparent) request('result');
    if (s.curvature.on !== prev.curvature.on || s.radianceScaling !== prev.radianceScaling || s.eyeDome !== prev.eyeDome) request('left', 'right', 'result');
    if (s.direct !== prev.direct) request('result');
    if (s.doc.marks !== prev.doc.marks) {
      let changed = false;
      for (const id of new Set([...Object.keys(s.doc.marks ?? {}), ...Object.keys(prev.doc.marks ?? {})])) {
        const data = fragments.get(id);
        if (data && s.doc.marks?.[id] !== prev.doc.marks?.[id] && setMarks(data, s.doc.marks?.[id] ?? null)) changed = true;
      }
      if (changed) request('left', 'right');
    }
  });
  const moved = () => {
    relayout = true;
    request('left', 'right', 'result');
  };
  const observer = new ResizeObserver(moved);
  for (const v of Object.values(views)) observer.observe(v.element);
  // the panes can move on the page without changing size (a layout change above them, a scroll)
  window.addEventListener('resize', moved);
  window.addEventListener('scroll', moved, true);
  request('left', 'right', 'result');

  const tmp = new THREE.Vector3();
  return {
    firstFrame,
    addFragment(b) {
      const data = createFragmentData(b);
      fragments.set(b.id, data);
      const marks = marksOf(store.getState().doc, b.id);
      if (marks.lines.length > 0 || marks.skin.length > 0) setMarks(data, marks);
      request('left', 'right', 'result');
    },
    removeFragment(id) {
      const data = fragments.get(id);
      if (!data) return;
      fragments.delete(id);
      for (const v of Object.values(views)) {
        for (const [key, o] of v.objects) {
          if (o.userData.fragment !== id) continue;
          v.scene.remove(o);
          (o.material as THREE.Material).dispose();
          v.objects.delete(key);
        }
        const shadow = v.shadows.get(id);
        if (shadow) {
          v.scene.remove(shadow);
          shadow.geometry.dispose();
          (shadow.material as THREE.Material).dispose();
          v.shadows.delete(id);
        }
      }
      for (const g of [data.geometry, ...data.derived]) g.dispose();
      request('left', 'right', 'result');
    },
    setContact(input, a, b) {
      result.setContact(input, a, b);
      request('result');
    },
    pick(side, clientX, clientY) {
      const s = store.getState();
      const view = views[side];
      sync(view, s);
      const hit = rayHit(view, s, fragments, clientX, clientY);
      if (!hit || hit.index === undefined) return null;
      const fragment = hit.object.userData.fragment as string;
      const data = fragments.get(fragment);
      // taps pick among the drawn points and name the point by its index in the file
      return data ? { fragment, point: fileIndexOf(data, hit.index) } : null;
    },
    brush(side, from, to, radiusPx) {
      const view = views[side];
      sync(view, store.getState());
      return brushHits(view, store.getState(), fragments, from, to, radiusPx).flatMap(({ fragment, index }) => {
        const data = fragments.get(fragment);
        return data ? [{ fragment, point: fileIndexOf(data, index) }] : [];
      });
    },
    worldPoint(view, anchor) {
      const v = views[view];
      sync(v, store.getState());
      return worldOf(v, fragments.get(anchor.fragment), anchor);
    },
    markerAt: (side, clientX, clientY) => markers.markerAt(side, clientX, clientY),
    screenPosition(viewName, fragment, point) {
      const view = views[viewName];
      if (!view) return null;
      const s = store.getState();
      sync(view, s);
      const w = worldOf(view, fragments.get(fragment), { fragment, point });
      if (!w) return null;
      const sp = project(view, w);
      if (!sp) return null;
      // Hidden when the surface seen at that pixel is clearly in front of the point.
      const hit = rayHit(view, s, fragments, sp.x, sp.y);
      const dist = view.camera.position.distanceTo(tmp.set(w[0], w[1], w[2]));
      const spacing = fragments.get(fragment)?.spacing ?? 0;
      if (hit && hit.distance < dist - Math.max(3 * spacing, 0.01 * viewRadius(s, viewName))) return null;
      return sp;
    },
    onResultDrawn(listener) {
      resultListeners.push(listener);
    },
    onHandDrawn(listener) {
      handListeners.push(listener);
    },
    spacing: (fragment) => fragments.get(fragment)?.spacing ?? 1,
    setCurvature(fragment, values) {
      const data = fragments.get(fragment);
      if (!data) return;
      setCurvature(data, values);
      request('left', 'right', 'result');
    },
    setSplatRadii(fragment, radii) {
      const data = fragments.get(fragment);
      if (data && setSplatRadii(data, radii)) request('left', 'right', 'result');
    },
    hasSplatRadii: (fragment) => fragments.get(fragment)?.hasRadius ?? false,
    isMesh: (fragment) => (fragments.get(fragment)?.index ?? null) !== null,
    frameStats: () => frames.stats(),
    setSimilar(fragment, mask) {
      const data = fragments.get(fragment);
      if (!data) return;
      if (setSimilar(data, mask)) request('left', 'right', 'result');
    },
    dispose() {
      unsubscribe();
      observer.disconnect();
      for (const t of settleTimers.values()) clearTimeout(t);
      window.removeEventListener('resize', moved);
      window.removeEventListener('scroll', moved, true);
      for (const p of radiance.values()) p.dispose();
      renderer.dispose();
      canvas.remove();
    },
  };
}
