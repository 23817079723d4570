// Gestures on the view canvas, turned into app commands. Knows the store and a Picker port (the
// renderer, handed in by main.ts), not the renderer itself.
//
// Touch (Hammer.js 2.0.8, pointer events): one finger drags orbit, two fingers pan, pinch zooms,
// tap picks the point under the finger, double tap focuses it (orbit around it, closer), long
// press starts a similarity query from it. Mouse: left drag orbits, shift/ctrl/right drag pans,
// the wheel zooms, click picks, double click focuses, shift-click (or a long press) queries.
import Hammer from 'hammerjs';
import type { Picker } from '../../app/analysis/ports';
import type { AnalysisStore } from '../../app/analysis/commands';
import { preventNativeGestures } from '../no-fling';

/** Radians of orbit per CSS pixel dragged. */
const ORBIT_PER_PIXEL = 0.008;
/** Milliseconds a finger must rest for a long press. */
export const LONG_PRESS_MS = 500;

export function attachGestures(element: HTMLElement, store: AnalysisStore, picker: Picker): () => void {
  const hammer = new Hammer.Manager(element, { touchAction: 'none' });
  const releaseTouch = preventNativeGestures(element);
  const pan1 = new Hammer.Pan({ event: 'pan', pointers: 1, direction: Hammer.DIRECTION_ALL, threshold: 3 });
  const pan2 = new Hammer.Pan({ event: 'pan2', pointers: 2, direction: Hammer.DIRECTION_ALL, threshold: 3 });
  const pinch = new Hammer.Pinch({ threshold: 0 });
  const doubleTap = new Hammer.Tap({ event: 'doubletap', taps: 2, interval: 300, posThreshold: 24 });
  const tap = new Hammer.Tap({ event: 'tap', taps: 1 });
  const press = new Hammer.Press({ time: LONG_PRESS_MS, threshold: 8 });
  hammer.add([pan1, pan2, pinch, doubleTap, tap, press]);
  pinch.recognizeWith(pan2);
  tap.requireFailure(doubleTap);

  const pan = (dxPx: number, dyPx: number) => {
    const k = picker.worldPerPixel();
    store.dispatch({ type: 'view/pan', dx: dxPx * k, dy: dyPx * k });
  };
  const modifierPan = (e: HammerInput) => {
    const s = e.srcEvent as MouseEvent;
    return e.pointerType === 'mouse' && (s.shiftKey || s.ctrlKey || s.metaKey);
  };

  let last = { x: 0, y: 0 };
  hammer.on('panstart', (e: HammerInput) => (last = { x: e.deltaX, y: e.deltaY }));
  hammer.on('panmove', (e: HammerInput) => {
    const dx = e.deltaX - last.x;
    const dy = e.deltaY - last.y;
    last = { x: e.deltaX, y: e.deltaY };
    if (modifierPan(e)) pan(dx, dy);
    else store.dispatch({ type: 'view/orbit', dYaw: -dx * ORBIT_PER_PIXEL, dPitch: dy * ORBIT_PER_PIXEL });
  });

  let last2 = { x: 0, y: 0 };
  hammer.on('pan2start', (e: HammerInput) => (last2 = { x: e.deltaX, y: e.deltaY }));
  hammer.on('pan2move', (e: HammerInput) => {
    const dx = e.deltaX - last2.x;
    const dy = e.deltaY - last2.y;
    last2 = { x: e.deltaX, y: e.deltaY };
    pan(dx, dy);
  });

  let lastScale = 1;
  hammer.on('pinchstart', (e: HammerInput) => (lastScale = e.scale || 1));
  hammer.on('pinchmove', (e: HammerInput) => {
    if (!(e.scale > 0)) return;
    store.dispatch({ type: 'view/zoom', factor: e.scale / lastScale });
    lastScale = e.scale;
  });

  const query = (x: number, y: number) => {
    const hit = picker.pick(x, y);
    if (hit) store.dispatch({ type: 'query/start', fragmentId: hit.fragmentId, index: hit.index, position: hit.position });
  };

  hammer.on('tap', (e: HammerInput) => {
    const { x, y } = e.center;
    if ((e.srcEvent as MouseEvent).shiftKey) return query(x, y);
    const hit = picker.pick(x, y);
    if (hit) store.dispatch({ type: 'pick/set', fragmentId: hit.fragmentId, index: hit.index, position: hit.position });
  });
  hammer.on('doubletap', (e: HammerInput) => {
    const hit = picker.pick(e.center.x, e.center.y);
    if (hit) store.dispatch({ type: 'view/focus', target: hit.position });
  });
  hammer.on('press', (e: HammerInput) => query(e.center.x, e.center.y));

  // Right-button drag pans (Hammer only follows the left button).
  let right: { x: number; y: number } | null = null;
  const onPointerDown = (e: PointerEvent) => {
    if (e.pointerType === 'mouse' && e.button === 2) {
      right = { x: e.clientX, y: e.clientY };
      element.setPointerCapture(e.pointerId);
    }
  };
  const onPointerMove = (e: PointerEvent) => {
    if (!right) return;
    pan(e.clientX - right.x, e.clientY - right.y);
    right = { x: e.clientX, y: e.clientY };
  };
  const onPointerUp = () => (right = null);
  const onContextMenu = (e: Event) => e.preventDefault();
  const onWheel = (e: WheelEvent) => {
    e.preventDefault();
    store.dispatch({ type: 'view/zoom', factor: Math.exp(-e.deltaY * 0.0015) });
  };
  element.addEventListener('pointerdown', onPointerDown);
  element.addEventListener('pointermove', onPointerMove);
  element.addEventListener('pointerup', onPointerUp);
  element.addEventListener('contextmenu', onContextMenu);
  element.addEventListener('wheel', onWheel, { passive: false });

  return () => {
    element.removeEventListener('pointerdown', onPointerDown);
    element.removeEventListener('pointermove', onPointerMove);
    element.removeEventListener('pointerup', onPointerUp);
    element.removeEventListener('contextmenu', onContextMenu);
    element.removeEventListener('wheel', onWheel);
    releaseTouch();
    hammer.destroy();
  };
}
