// Gestures of the reassembly workflow (Hammer.js, one manager per pane so that each pane
// follows its own fingers: one hand on each pane works), the thumbnails of the selection
// strip (tap or click: to the free pane; drag onto a pane: there), and the toolbar buttons,
// all turned into reassembly commands. Knows the store and a picker (the render layer's
// answers about what is under a finger, handed over by the composition root); never the
// renderer itself.
//
// In a manipulation pane: one finger (or the mouse) orbits; pinch zooms; two fingers pan
// (shift-drag with the mouse); the wheel zooms; double-tap focuses the point under the finger
// (or frames the object again off it). A tap on the object drops the next marker (or
// completes the open pair); a tap on a marker selects it; dragging a marker slides it along
// the surface; a long-press on a marker deletes it; a long-press on the surface elsewhere runs
// the similarity query from that point (`onSurfacePress`), or clears the one shown. With
// "Draw line" or "Mark skin" on, a one-finger drag paints instead of orbiting (app/reassembly/
// marks.ts): a line through the surface points under the finger (picked as a tap picks), or the
// visible points within BRUSH_PX of the stroke added to the fragment's skin patch. The
// result pane orbits, zooms and pans; with Direct on, its gestures move B instead
// (direct-gestures.ts).
import Hammer from 'hammerjs';
import type { Anchor } from '../../app/reassembly/doc';
import type { PaneView, Side } from '../../app/reassembly/state';
import type { ReassemblyStore } from '../../app/reassembly/commands';
import type { Vec3 } from '../../app/reassembly/math';
import { preventNativeGestures } from '../no-fling';
import { directGestures } from './direct-gestures';

export interface PanePicker {
  pick(side: Side, clientX: number, clientY: number): Anchor | null;
  /** The visible points of the pane's object within `radiusPx` of the segment `from`–`to` (page pixels). */
  brush(side: Side, from: { x: number; y: number }, to: { x: number; y: number }, radiusPx: number): Anchor[];
  markerAt(side: Side, clientX: number, clientY: number): { pair: number } | null;
  worldPoint(view: PaneView, anchor: Anchor): Vec3 | null;
}

/** Radians of orbit per pixel dragged. */
const ORBIT_PER_PIXEL = 0.008;
export const LONG_PRESS_MS = 550;
/** A tap: released within TAP_MS; a double tap: the next tap down within DOUBLE_TAP_MS, DOUBLE_TAP_SLOP px. */
export const TAP_MS = 350;
export const DOUBLE_TAP_MS = 280;
const SLOP = 8;
/** The wheel's pause that ends a Direct move in depth. */
const WHEEL_RELEASE_MS = 300;
const DOUBLE_TAP_SLOP = 24;
/** "Mark skin"'s brush: points within this many CSS pixels of the stroke. */
export const BRUSH_PX = 12;
/** "Draw line": the stroke is picked every this many pixels between its events (at most LINE_SAMPLES per event). */
const LINE_STEP_PX = 6;
const LINE_SAMPLES = 4;

export function attachPaneGestures(
  element: HTMLElement,
  view: PaneView,
  store: ReassemblyStore,
  picker: PanePicker,
  onSurfacePress?: (side: Side, anchor: Anchor) => void,
): () => void {
  const side: Side | null = view === 'result' ? null : view;
  const mc = new Hammer.Manager(element, { touchAction: 'none' });
  const releaseTouch = preventNativeGestures(element);
  const pan1 = new Hammer.Pan({ event: 'pan', pointers: 1, threshold: 4, direction: Hammer.DIRECTION_ALL });
  const pan2 = new Hammer.Pan({ event: 'twopan', pointers: 2, threshold: 0, direction: Hammer.DIRECTION_ALL });
  const pinch = new Hammer.Pinch({ threshold: 0 });
  pinch.recognizeWith(pan2);
  mc.add([pan2, pinch, pan1]);

  const dispatch = store.dispatch;
  const direct = view === 'result' ? directGestures(store, element) : null;
  /** A Direct gesture moved B: its end lets go. */
  let handMoved = false;
  // Taps, double taps and long-presses are told apart here from the input events' own time
  // stamps, not by Hammer's Tap and Press: those time the gesture when they process it, and
  // on a busy main thread (a software-rendered frame, a queued alignment) a quick tap is
  // processed late and fails, and Press's timer fires before the queued moves that cancel it.
  // One finger, moved less than SLOP px: released within TAP_MS is a tap (held back
  // DOUBLE_TAP_MS for a second one: a double tap), held LONG_PRESS_MS or more a long-press.
  let held: { at: number; x: number; y: number; far: boolean; single: boolean } | null = null;
  let lastTap: { up: number; x: number; y: number } | null = null;
  let pendingTap: ReturnType<typeof setTimeout> | null = null;
  mc.on('hammer.input', (e: HammerInput) => {
    const t = (e.srcEvent as Event).timeStamp;
    if (e.isFirst) held = { at: t, x: e.center.x, y: e.center.y, far: false, single: true };
    if (e.isFinal && handMoved && direct) {
      handMoved = false;
      direct.release();
    }
    if (!held) return;
    if (e.pointers.length > 1) held.single = false;
    if (Math.hypot(e.center.x - held.x, e.center.y - held.y) > SLOP) held.far = true;
    if (!e.isFinal) return;
    const h = held;
    held = null;
    if (!h.single || h.far) return;
    const duration = t - h.at;
    if (duration >= LONG_PRESS_MS) return longPress(h.x, h.y);
    if (duration > TAP_MS) return;
    if (lastTap && pendingTap !== null && h.at - lastTap.up <= DOUBLE_TAP_MS && Math.hypot(h.x - lastTap.x, h.y - lastTap.y) <= DOUBLE_TAP_SLOP) {
      clearTimeout(pendingTap);
      pendingTap = null;
      lastTap = null;
      return doubleTap(h.x, h.y);
    }
    lastTap = { up: t, x: h.x, y: h.y };
    if (pendingTap !== null) clearTimeout(pendingTap);
    pendingTap = setTimeout(() => {
      pendingTap = null;
      tap(h.x, h.y);
    }, DOUBLE_TAP_MS);
  });
  mc.on('panstart twopanstart pinchstart', () => {
    if (held) held.far = true;
  });
  let mode: 'orbit' | 'pan' | 'marker' | 'hand' | 'tumble' | 'twist' | 'paint' | null = null;
  let dragPair: number | null = null;
  let dragStarted = false;
  let last = { x: 0, y: 0 };
  /** A paint stroke: its mode, where its last event was, the fragment of its line, whether it has changed the record yet. */
  let paint: { mode: 'line' | 'skin'; at: { x: number; y: number }; fragment: string | null; started: boolean } | null = null;

  const heightOf = () => Math.max(1, element.clientHeight);

  mc.on('panstart', (e: HammerInput) => {
    last = { x: 0, y: 0 };
    const x0 = e.center.x - e.deltaX;
    const y0 = e.center.y - e.deltaY;
    const marker = side ? picker.markerAt(side, x0, y0) : null;
    dragStarted = false;
    const src0 = e.srcEvent as PointerEvent | MouseEvent;
    const markMode = store.getState().markMode;
    if (side && markMode !== null && !('shiftKey' in src0 && src0.shiftKey)) {
      // painting: from where the finger went down
      mode = 'paint';
      paint = { mode: markMode, at: { x: x0, y: y0 }, fragment: null, started: false };
      if (markMode === 'line') paintLine([{ x: x0, y: y0 }]);
      paintTo(e.center.x, e.center.y);
    } else if (marker) {
      mode = 'marker';
      dragPair = marker.pair;
      moveMarker(e, 'start');
    } else {
      const src = e.srcEvent as PointerEvent | MouseEvent;
      const shift = 'shiftKey' in src && src.shiftKey;
      const twist = 'altKey' in src && (src.altKey || src.ctrlKey);
      if (direct?.active()) mode = twist ? 'twist' : shift ? 'tumble' : 'hand';
      else mode = shift ? 'pan' : 'orbit';
    }
  });

  function moveMarker(e: HammerInput, phase: 'start' | 'move' | 'end'): void {
    if (!side || dragPair === null) return;
    // Off the surface the marker stays where it was last on it.
    const anchor = picker.pick(side, e.center.x, e.center.y);
    if (!anchor) return;
    dispatch({ type: 'marker/move', pair: dragPair, side, anchor, phase: dragStarted ? phase : 'start' });
    dragStarted = true;
  }

  /** The stroke's points since its last event, as one command (`start` until the record changes). */
  function paintAnchors(anchors: Anchor[]): void {
    if (!side || !paint || anchors.length === 0) return;
    const before = store.getState().doc;
    dispatch({ type: 'marks/stroke', side, mode: paint.mode, anchors, phase: paint.started ? 'move' : 'start' });
    if (store.getState().doc !== before) paint.started = true;
  }
  /** A line: the surface point under each position, those on the stroke's fragment (its first point's). */
  function paintLine(at: { x: number; y: number }[]): void {
    if (!side || !paint) return;
    const anchors: Anchor[] = [];
    for (const p of at) {
      const a = picker.pick(side, p.x, p.y);
      if (!a) continue;
      paint.fragment ??= a.fragment;
      if (a.fragment === paint.fragment) anchors.push(a);
    }
    paintAnchors(anchors);
  }
  function paintTo(x: number, y: number): void {
    if (!side || !paint) return;
    const from = paint.at;
    const to = { x, y };
    if (paint.mode === 'skin') paintAnchors(picker.brush(side, from, to, BRUSH_PX));
    else {
      const n = Math.min(LINE_SAMPLES, Math.max(1, Math.round(Math.hypot(x - from.x, y - from.y) / LINE_STEP_PX)));
      paintLine(Array.from({ length: n }, (_, k) => ({ x: from.x + ((x - from.x) * (k + 1)) / n, y: from.y + ((y - from.y) * (k + 1)) / n })));
    }
    paint.at = to;
  }

  mc.on('panmove', (e: HammerInput) => {
    if (mode === 'marker') return moveMarker(e, 'move');
    if (mode === 'paint') return paintTo(e.center.x, e.center.y);
    const dx = e.deltaX - last.x;
    const dy = e.deltaY - last.y;
    last = { x: e.deltaX, y: e.deltaY };
    if (mode === 'twist' && direct) {
      // the mouse's twist: half a turn per pane height dragged sideways, clockwise to the right
      handMoved = true;
      direct.twist((Math.PI * dx) / heightOf());
    } else if ((mode === 'hand' || mode === 'tumble') && direct) {
      handMoved = true;
      direct.drag(dx, dy, mode === 'tumble');
    } else if (mode === 'pan') dispatch({ type: 'camera/pan', view, fx: dx / heightOf(), fy: dy / heightOf() });
    else if (mode === 'orbit') dispatch({ type: 'camera/orbit', view, dYaw: -dx * ORBIT_PER_PIXEL, dPitch: dy * ORBIT_PER_PIXEL });
  });
  mc.on('panend pancancel', (e: HammerInput) => {
    if (mode === 'marker') moveMarker(e, 'end');
    if (mode === 'paint' && e.type === 'panend') paintTo(e.center.x, e.center.y);
    mode = null;
    dragPair = null;
    paint = null;
  });

  let lastTwo = { x: 0, y: 0 };
  let lastScale = 1;
  let lastRotation = 0;
  mc.on('twopanstart', () => (lastTwo = { x: 0, y: 0 }));
  mc.on('twopanmove', (e: HammerInput) => {
    const dx = e.deltaX - lastTwo.x;
    const dy = e.deltaY - lastTwo.y;
    lastTwo = { x: e.deltaX, y: e.deltaY };
    if (direct?.active()) {
      handMoved = true;
      direct.drag(dx, dy, true);
    } else dispatch({ type: 'camera/pan', view, fx: dx / heightOf(), fy: dy / heightOf() });
  });
  mc.on('pinchstart', (e: HammerInput) => {
    lastScale = 1;
    lastRotation = e.rotation;
  });
  mc.on('pinchmove', (e: HammerInput) => {
    if (direct?.active()) {
      // Hammer's rotation: degrees, clockwise on the screen, in (−180, 180]
      let turn = e.rotation - lastRotation;
      if (turn > 180) turn -= 360;
      if (turn < -180) turn += 360;
      handMoved = true;
      direct.twist((turn * Math.PI) / 180);
      if (e.scale > 0) direct.depth(e.scale / lastScale);
    } else if (e.scale > 0) dispatch({ type: 'camera/zoom', view, factor: e.scale / lastScale });
    lastScale = e.scale;
    lastRotation = e.rotation;
  });

  function tap(x: number, y: number): void {
    if (!side) return;
    const marker = picker.markerAt(side, x, y);
    if (marker) {
      const selected = store.getState().selectedPair;
      dispatch({ type: 'pair/select', pair: selected === marker.pair ? null : marker.pair });
      return;
    }
    const anchor = picker.pick(side, x, y);
    if (anchor) dispatch({ type: 'marker/tap', side, anchor });
    else dispatch({ type: 'pair/select', pair: null });
  }
  function doubleTap(x: number, y: number): void {
    const anchor = side ? picker.pick(side, x, y) : null;
    const w = anchor ? picker.worldPoint(view, anchor) : null;
    if (w) dispatch({ type: 'camera/focus', view, target: w });
    else dispatch({ type: 'camera/reset', view });
  }
  function longPress(x: number, y: number): void {
    if (!side) return;
    const marker = picker.markerAt(side, x, y);
    if (marker) {
      dispatch({ type: 'marker/delete', pair: marker.pair, side });
      return;
    }
    if (store.getState().similar) {
      dispatch({ type: 'view/similar', similar: null });
      return;
    }
    const anchor = picker.pick(side, x, y);
    if (anchor && onSurfacePress) onSurfacePress(side, anchor);
  }

  // The wheel in Direct mode moves B in depth; a pause of the wheel lets go.
  let wheelRelease: ReturnType<typeof setTimeout> | null = null;
  const onWheel = (e: WheelEvent) => {
    e.preventDefault();
    const factor = Math.exp(-e.deltaY * 0.0015);
    if (!direct?.active()) return dispatch({ type: 'camera/zoom', view, factor });
    direct.depth(factor);
    if (wheelRelease !== null) clearTimeout(wheelRelease);
    wheelRelease = setTimeout(() => {
      wheelRelease = null;
      direct.release();
    }, WHEEL_RELEASE_MS);
  };
  element.addEventListener('wheel', onWheel, { passive: false });
  return () => {
    if (pendingTap !== null) clearTimeout(pendingTap);
    if (wheelRelease !== null) clearTimeout(wheelRelease);
    releaseTouch();
    element.removeEventListener('wheel', onWheel);
    mc.destroy();
  };
}

/**
 * A thumbnail of the selection strip: a tap or click (or Enter) puts the fragment in the free
 * pane, or the last-used one; dragging it onto a pane puts it in that pane; dragging it
 * sideways scrolls the strip.
 *
 * The thumbnail takes every touch itself (no-fling.ts) and scrolls the strip in code: with the
 * browser's own scrolling, a drop that ended with the finger still moving left a fling behind,
 * and the next tap on the page (the Undo after a drop) was lost.
 */
export function attachThumbnail(button: HTMLButtonElement, fragment: string, store: ReassemblyStore, strip: HTMLElement): () => void {
  // A click that ends a drag of this press is not a tap (keyboard clicks have detail 0).
  let dragged = false;
  const onPointerDown = () => (dragged = false);
  const onClick = (e: MouseEvent) => {
    if (dragged && e.detail !== 0) return;
    store.dispatch({ type: 'pane/assign-free', fragment });
  };
  button.addEventListener('pointerdown', onPointerDown, true);
  button.addEventListener('click', onClick);
  const releaseTouch = preventNativeGestures(button);
  const mc = new Hammer.Manager(button, { touchAction: 'none' });
  mc.add(new Hammer.Pan({ threshold: 10, direction: Hammer.DIRECTION_ALL }));
  let mode: 'scroll' | 'drag' | null = null;
  let ghost: HTMLElement | null = null;
  let lastX = 0;
  mc.on('panstart', (e: HammerInput) => {
    dragged = true;
    lastX = e.deltaX;
    // sideways first: the strip scrolls; any other way: the thumbnail is dragged
    mode = Math.abs(e.deltaX) > Math.abs(e.deltaY) ? 'scroll' : 'drag';
    if (mode === 'scroll') return;
    ghost = button.cloneNode(true) as HTMLElement;
    ghost.classList.add('thumb-ghost');
    ghost.removeAttribute('data-fragment');
    ghost.setAttribute('aria-hidden', 'true');
    document.body.append(ghost);
    place(e);
  });
  const place = (e: HammerInput) => {
    if (ghost) ghost.style.transform = `translate(${e.center.x - 40}px, ${e.center.y - 30}px)`;
  };
  mc.on('panmove', (e: HammerInput) => {
    if (mode === 'drag') return place(e);
    strip.scrollLeft -= e.deltaX - lastX;
    lastX = e.deltaX;
  });
  mc.on('panend pancancel', (e: HammerInput) => {
    const wasDragging = mode === 'drag';
    mode = null;
    ghost?.remove();
    ghost = null;
    if (e.type === 'pancancel' || !wasDragging) return;
    const target = document.elementFromPoint(e.center.x, e.center.y)?.closest<HTMLElement>('[data-view]');
    const v = target?.dataset.view;
    if (v === 'left' || v === 'right') store.dispatch({ type: 'pane/assign', side: v, fragment });
  });
  return () => {
    releaseTouch();
    button.removeEventListener('pointerdown', onPointerDown, true);
    button.removeEventListener('click', onClick);
    ghost?.remove();
    mc.destroy();
  };
}

export interface ToolbarActions {
  export(): void;
  /** "Demo": the demo statue again. */
  demo?(): void;
  /** "Remove fragment". */
  remove?(): void;
  /** "Pair a phone". */
  pairPhone?(): void;
  /** The curvature slider's value to a scale. */
  sliderToScale(v: number): number;
}

/** A vertical wheel over the strip scrolls it sideways (touch scrolls it through the thumbnails). */
export function attachStripWheel(strip: HTMLElement): () => void {
  const onWheel = (e: WheelEvent) => {
    if (Math.abs(e.deltaY) <= Math.abs(e.deltaX)) return;
    e.preventDefault();
    strip.scrollLeft += e.deltaMode === 1 ? 40 * e.deltaY : e.deltaY;
  };
  strip.addEventListener('wheel', onWheel, { passive: false });
  return () => strip.removeEventListener('wheel', onWheel);
}

/** The toolbar buttons and the keyboard shortcuts (Ctrl+Z, Ctrl+Shift+Z / Ctrl+Y, Delete; Escape leaves the paint mode). */
export function attachToolbar(buttons: Record<string, HTMLButtonElement>, store: ReassemblyStore, actions: ToolbarActions, curvatureScale?: HTMLInputElement): () => void {
  const d = store.dispatch;
  const handlers: [string, () => void][] = [
    ['undo', () => d({ type: 'history/undo' })],
    ['redo', () => d({ type: 'history/redo' })],
    ['validate', () => d({ type: 'assembly/validate' })],
    [
      'deletePair',
      () => {
        const p = store.getState().selectedPair;
        if (p !== null) d({ type: 'pair/delete', pair: p });
      },
    ],
    [
      'ungroup',
      () => {
        const f = store.getState().doc.panes.left;
        if (f !== null) d({ type: 'assembly/ungroup', fragment: f });
      },
    ],
    ['transparent', () => d({ type: 'view/transparent', on: !store.getState().transparent })],
    ['training', () => d({ type: 'view/training', on: !store.getState().training })],
    ['curvature', () => d({ type: 'view/curvature', on: !store.getState().curvature.on })],
    ['eyeDome', () => d({ type: 'view/eye-dome', on: !store.getState().eyeDome })],
    ['clearSimilar', () => d({ type: 'view/similar', similar: null })],
    ['nextAlternative', () => d({ type: 'result/next-alternative' })],
    ['drawLine', () => d({ type: 'marks/mode', mode: store.getState().markMode === 'line' ? null : 'line' })],
    ['markSkin', () => d({ type: 'marks/mode', mode: store.getState().markMode === 'skin' ? null : 'skin' })],
    ['clearMarks', () => d({ type: 'marks/clear' })],
    ['direct', () => d({ type: 'direct/toggle', on: !store.getState().direct.on })],
    ['acceptSnap', () => d({ type: 'direct/accept' })],
    ['clutch', () => d({ type: 'direct/clutch', engaged: !store.getState().direct.clutch })],
    ['pairPhone', () => actions.pairPhone?.()],
    ['export', () => actions.export()],
    ['demo', () => actions.demo?.()],
    ['remove', () => actions.remove?.()],
  ];
  for (const [name, h] of handlers) buttons[name]?.addEventListener('click', h);
  const onScale = () => curvatureScale && d({ type: 'view/curvature', scale: actions.sliderToScale(Number(curvatureScale.value)) });
  curvatureScale?.addEventListener('change', onScale);
  const onKey = (e: KeyboardEvent) => {
    const target = e.target as HTMLElement | null;
    if (target && (target.tagName === 'INPUT' || target.tagName === 'TEXTAREA')) return;
    const mod = e.ctrlKey || e.metaKey;
    if (mod && e.key.toLowerCase() === 'z') {
      e.preventDefault();
      d({ type: e.shiftKey ? 'history/redo' : 'history/undo' });
    } else if (mod && e.key.toLowerCase() === 'y') {
      e.preventDefault();
      d({ type: 'history/redo' });
    } else if (e.key === 'Escape' && store.getState().markMode !== null) {
      d({ type: 'marks/mode', mode: null });
    } else if (e.key === 'Delete' || e.key === 'Backspace') {
      const p = store.getState().selectedPair;
      if (p !== null) d({ type: 'pair/delete', pair: p });
    }
  };
  window.addEventListener('keydown', onKey);
  return () => {
    for (const [name, h] of handlers) buttons[name]?.removeEventListener('click', h);
    curvatureScale?.removeEventListener('change', onScale);
    window.removeEventListener('keydown', onKey);
  };
}

/**
 * The clutch margins of the result pane (Direct): while a finger holds one, the clutch is
 * released (the other hand re-grips without moving B); lifting it engages the clutch again.
 * The margin takes its touches itself, so they never reach the pane's gestures.
 */
export function attachClutchMargins(margins: HTMLElement[], store: ReassemblyStore): () => void {
  const held = new Set<number>();
  const offs = margins.map((m) => {
    const down = (e: PointerEvent) => {
      e.stopPropagation();
      e.preventDefault();
      m.setPointerCapture?.(e.pointerId);
      held.add(e.pointerId);
      m.classList.add('held');
      store.dispatch({ type: 'direct/clutch', engaged: false });
    };
    const up = (e: PointerEvent) => {
      if (!held.delete(e.pointerId)) return;
      e.stopPropagation();
      m.classList.remove('held');
      if (held.size === 0) store.dispatch({ type: 'direct/clutch', engaged: true });
    };
    const stop = (e: Event) => e.stopPropagation();
    m.addEventListener('pointerdown', down);
    m.addEventListener('pointerup', up);
    m.addEventListener('pointercancel', up);
    m.addEventListener('touchstart', stop);
    return () => {
      m.removeEventListener('pointerdown', down);
      m.removeEventListener('pointerup', up);
      m.removeEventListener('pointercancel', up);
      m.removeEventListener('touchstart', stop);
    };
  });
  return () => {
    for (const off of offs) off();
  };
}
