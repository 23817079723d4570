// `window.pharos`: the typed in-page API that the Playwright tests (and curious users in the
// console) read the app through. It only reads: tests act through real input events.
import type { AppState } from './app/analysis/state';
import type { ReassemblyPageState } from './reassembly/main';

/** The views `screenPosition` knows: the analysis page's, and the reassembly page's two
 * manipulation panes, the result pane, and the selection strip (a fragment's thumbnail centre). */
export type ViewName = 'analysis' | 'left' | 'right' | 'result' | 'selection';

export interface PharosTestApi {
  /** Resolves when the engine is ready and the current content is loaded, analysed and drawn in
   * its colours; rejects when the engine or the analysis failed or the analysis was cancelled. */
  ready(): Promise<void>;
  /** A JSON snapshot of the app state (a copy: changing it changes nothing): the analysis
   * page's `AppState`, or on the reassembly page (`route: 'reassemble'`) the workflow's. */
  state(): AppState | ReassemblyPageState;
  /** Where point `pointIndex` of fragment `fragmentId` is drawn in view `view`, in CSS pixels of
   * the page (the page does not scroll: these are the viewport coordinates that Playwright's
   * mouse and touchscreen take), or null when it is hidden (off-screen, behind the camera, behind
   * other points) or the view is unknown. */
  screenPosition(view: ViewName, fragmentId: string, pointIndex: number): { x: number; y: number } | null;
  /** Analysis page only: the stored descriptors of the current analysis at points `indices`,
   * row-major (index, scale, [τ/t, t·κ, φ, v]), f32 values, null where undefined. They come from
   * whichever backend ran (`state().analysis.backend`), so that tests can compare backends. */
  storedRows?(indices: number[]): Promise<(number | null)[]>;
}

declare global {
  interface Window {
    pharos: PharosTestApi;
  }
}
