// The tangible mode's gestures in the result pane (Direct on), turned into `direct/move`
// commands with the motions of app/reassembly/hand-motion.ts: one finger or a mouse drag
// translates B in the view plane; a two-finger drag or a shift-drag tumbles it about the
// view's horizontal axes; a two-finger twist (alt- or ctrl-drag sideways) turns it about the
// view axis; a pinch or the wheel moves it in depth. Lifting the last finger (or the mouse button) lets go
// (`direct/release`: the preview, if any, is accepted). The pane gestures (gestures.ts) call
// these instead of the camera's while Direct is on.
//
// Why integrated rather than separated degrees of freedom (tBox and similar touch widgets
// give each axis its own handle): the fragment itself is the handle, so the hand never leaves
// it to find a widget, and a two-finger gesture does what it does on every photo or map (drag,
// twist, pinch at once). Precision comes from elsewhere: the magnet finishes the last degrees
// and millimetres (the snap), and the clutch lets the hand re-grip as often as it needs
// without moving B, so large motions are made of small, controlled strokes.
import type { ReassemblyStore } from '../../app/reassembly/commands';
import { viewRadius } from '../../app/reassembly/camera';
import { handCentre } from '../../app/reassembly/direct';
import { depthInView, dragInView, tumbleInView, twistInView, viewBasis } from '../../app/reassembly/hand-motion';
import type { Matrix } from '../../app/reassembly/math';

export interface DirectGestures {
  /** Direct is on: the result pane's gestures move B. */
  active(): boolean;
  /** A drag of `dx`, `dy` pixels; `tumble`: turn instead of translate (two fingers, shift). */
  drag(dx: number, dy: number, tumble: boolean): void;
  twist(radians: number): void;
  /** A pinch by the ratio `scale` of finger distances since the last step. */
  depth(scale: number): void;
  release(): void;
}

export function directGestures(store: ReassemblyStore, element: HTMLElement): DirectGestures {
  const height = () => Math.max(1, element.clientHeight);
  const move = (motion: (s: ReturnType<typeof store.getState>, centre: [number, number, number]) => Matrix) => {
    const s = store.getState();
    const centre = handCentre(s);
    if (!s.direct.on || centre === null) return;
    store.dispatch({ type: 'direct/move', world: motion(s, centre) });
  };
  const basis = (s: ReturnType<typeof store.getState>) => viewBasis(s.cameras.result, viewRadius(s, 'result'));
  return {
    active: () => store.getState().direct.on,
    drag(dx, dy, tumble) {
      if (dx === 0 && dy === 0) return;
      const fx = dx / height();
      const fy = dy / height();
      move((s, c) => (tumble ? tumbleInView(basis(s), fx, fy, c) : dragInView(basis(s), fx, fy)));
    },
    twist(radians) {
      if (radians !== 0 && Number.isFinite(radians)) move((s, c) => twistInView(basis(s), radians, c));
    },
    depth(scale) {
      if (scale > 0 && scale !== 1 && Number.isFinite(scale)) move((s) => depthInView(basis(s), scale, viewRadius(s, 'result')));
    },
    release: () => store.dispatch({ type: 'direct/release' }),
  };
}
