// Gestures on the view canvas (Hammer.js: touch, pen and mouse) and the mouse wheel,
// turned into app commands. Knows the store, not the renderer.
import Hammer from 'hammerjs';
import type { Store } from '../app/store';

/** Radians of orbit per pixel dragged. */
const ORBIT_PER_PIXEL = 0.01;

export function attachGestures(element: HTMLElement, store: Store): () => void {
  const hammer = new Hammer.Manager(element, { touchAction: 'none' });
  hammer.add(new Hammer.Pan({ direction: Hammer.DIRECTION_ALL, threshold: 2 }));
  hammer.add(new Hammer.Pinch());

  let last = { x: 0, y: 0 };
  let lastScale = 1;
  hammer.on('panstart', () => (last = { x: 0, y: 0 }));
  hammer.on('panmove', (e: HammerInput) => {
    store.dispatch({ type: 'view/orbit', dYaw: -(e.deltaX - last.x) * ORBIT_PER_PIXEL, dPitch: (e.deltaY - last.y) * ORBIT_PER_PIXEL });
    last = { x: e.deltaX, y: e.deltaY };
  });
  hammer.on('pinchstart', () => (lastScale = 1));
  hammer.on('pinchmove', (e: HammerInput) => {
    store.dispatch({ type: 'view/zoom', factor: e.scale / lastScale });
    lastScale = e.scale;
  });

  const onWheel = (e: WheelEvent) => {
    e.preventDefault();
    store.dispatch({ type: 'view/zoom', factor: Math.exp(-e.deltaY * 0.001) });
  };
  element.addEventListener('wheel', onWheel, { passive: false });

  return () => {
    element.removeEventListener('wheel', onWheel);
    hammer.destroy();
  };
}
