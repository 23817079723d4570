// Keeps the browser's own scroll gestures off an element whose touches are all handled in
// code. CSS touch-action none is not enough in Chromium: a drag that is still moving when
// the finger lifts starts a fling in the gesture pipeline, and the next tap anywhere on the
// page is swallowed as that fling's stop (no click: a toolbar tap after a flick was lost).
// Cancelling the touch moves keeps the pipeline from ever starting a scroll; the touch start
// is left alone, so taps still make clicks.
export function preventNativeGestures(element: HTMLElement): () => void {
  const cancel = (e: TouchEvent) => {
    if (e.cancelable) e.preventDefault();
  };
  element.addEventListener('touchmove', cancel, { passive: false });
  return () => element.removeEventListener('touchmove', cancel);
}
