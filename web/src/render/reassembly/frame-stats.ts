// The reassembly views' frame statistics (`state().frame`): frame times while the panes draw,
// the points each view drew in its latest frame (and of each fragment: view-dependent budgets,
// view-budget.ts), the frames drawn, and the pane draws made lighter because their camera was
// moving (motion.ts).
import type { PaneView } from '../../app/reassembly/state';

/** p50 / p95 of the frame times of the last FRAME_WINDOW_MS: the intervals between the browser's
 * animation frames while the panes draw, until FRAME_IDLE_MS after the last drawn frame (what an
 * orbit feels like, the GPU work a frame waits for included; null when none); the points each
 * view drew in its latest frame, and per fragment shown there (0: outside the view); the frames
 * drawn since the page opened; the lighter draws. */
export interface FrameStats {
  p50Ms: number | null;
  p95Ms: number | null;
  drawn: Record<PaneView, number>;
  drawnByFragment: Record<PaneView, Record<string, number>>;
  count: number;
  lighter: number;
}

const FRAME_WINDOW_MS = 5000;
const FRAME_IDLE_MS = 250;

export interface FrameCounter {
  /** A frame that drew something began at `start` (performance.now()). */
  frame(start: number): void;
  /** What a view drew: its points, and whether the draw was a lighter one; its points by fragment. */
  drew(view: PaneView, points: number, lighter: boolean, byFragment?: Record<string, number>): void;
  stats(): FrameStats;
}

export function createFrameCounter(): FrameCounter {
  const times: { at: number; ms: number }[] = [];
  const drawn: Record<PaneView, number> = { left: 0, result: 0, right: 0 };
  const byFragment: Record<PaneView, Record<string, number>> = { left: {}, result: {}, right: {} };
  let count = 0;
  let lighter = 0;
  let lastDrawn = 0;
  let watching = false;
  return {
    frame(start) {
      count++;
      lastDrawn = start;
      if (watching) return;
      // time the animation frames until the panes rest
      watching = true;
      let previous = start;
      const tick = (now: number) => {
        times.push({ at: now, ms: now - previous });
        previous = now;
        while (times.length > 0 && times[0].at < now - FRAME_WINDOW_MS) times.shift();
        if (now - lastDrawn < FRAME_IDLE_MS) requestAnimationFrame(tick);
        else watching = false;
      };
      requestAnimationFrame(tick);
    },
    drew(view, points, wasLighter, fragments) {
      drawn[view] = points;
      byFragment[view] = fragments ?? {};
      if (wasLighter) lighter++;
    },
    stats() {
      const now = performance.now();
      const ms = times
        .filter((f) => f.at >= now - FRAME_WINDOW_MS)
        .map((f) => f.ms)
        .sort((a, b) => a - b);
      const q = (p: number) => (ms.length > 0 ? ms[Math.min(ms.length - 1, Math.floor(p * ms.length))] : null);
      return { p50Ms: q(0.5), p95Ms: q(0.95), drawn: { ...drawn }, drawnByFragment: { left: { ...byFragment.left }, result: { ...byFragment.result }, right: { ...byFragment.right } }, count, lighter };
    },
  };
}
