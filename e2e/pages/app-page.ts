// Page object of the Pharos app: navigation, the `window.pharos` test API, real input events
// (touch through the Chrome DevTools Protocol, mouse, keyboard), and canvas pixels.
import { expect, type Page } from '@playwright/test';
import { PNG } from 'pngjs';
import { nearColour } from './silhouette';
import { collectErrors, Fingers, gesturePace } from './touch';

/** Must match web/src/render/analysis/colors.ts (BACKGROUND). */
export const BACKGROUND = { r: 0x0b, g: 0x0f, b: 0x14 };
/** Must match web/src/app/colormap.ts (HIGHLIGHT_RGB = 0.2, 0.95, 0.35). */
export const HIGHLIGHT = { r: 51, g: 242, b: 89 };

/** The subset of the app state (web/src/app/analysis/state.ts) the tests read. */
export interface ProfileRow {
  t: number;
  tau: number | null;
  kappa: number | null;
  phi: number | null;
  v: number | null;
  status: string;
}
export interface AppStateSnapshot {
  route: string;
  engine: { status: string; version: string | null; error: string | null };
  content: { status: string; name: string | null; phase: string | null };
  fragments: {
    id: string;
    name: string;
    source: string;
    format: string;
    count: number;
    normals: string;
    hasColors: boolean;
    pose: { rotation: number[]; translation: number[] };
  }[];
  analysis: {
    status: string;
    scales: number[];
    done: number;
    total: number;
    elapsedMs: number | null;
    workers: number;
    neighbourBudget: number;
    backend: { kind: 'webgpu' | 'cpu'; adapter: string | null; fallback: string | null; requested: string } | null;
    mode: 'exact' | 'lod';
  };
  view: { yaw: number; pitch: number; distance: number; target: number[] | null; colorBy: string; scaleIndex: number; showSphere: boolean };
  legend: { colorBy: string; min: number; max: number } | null;
  picked: {
    fragmentId: string;
    index: number;
    status: string;
    profile: ProfileRow[];
    mu: number[];
    feature: number | null;
    pertinent: { scaleIndex: number; t: number; mu: number }[];
  } | null;
  query: {
    index: number;
    lo: number;
    hi: number;
    threshold: number;
    autoThreshold: boolean;
    status: string;
    seq: number;
    highlighted: number | null;
    computeMs: number | null;
    latencyMs: number | null;
  } | null;
  notice: { kind: string; message: string } | null;
  radianceScaling: { on: boolean; strength: number; mode: 'object' | 'screen' };
  /** Eye-dome lighting (the display panel's "Eye-dome lighting"). */
  eyeDome: boolean;
  frames: number;
}

export interface Point {
  x: number;
  y: number;
}

export class AppPage {
  readonly errors: string[];
  private readonly fingers: Fingers;

  constructor(readonly page: Page) {
    this.errors = collectErrors(page);
    this.fingers = new Fingers(page);
  }

  async goto(path: string): Promise<void> {
    await this.page.goto(path);
    await this.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  }

  /** Waits for `window.pharos.ready()` (content loaded, analysed and drawn in its colours). */
  async ready(): Promise<void> {
    await this.page.evaluate(() => window.pharos.ready());
  }

  async state(): Promise<AppStateSnapshot> {
    return this.page.evaluate(() => window.pharos.state() as unknown as AppStateSnapshot);
  }

  /** Polls the state until `pred` holds (the app works asynchronously: workers, frames). */
  async waitForState(pred: (s: AppStateSnapshot) => boolean, timeout = 30_000): Promise<AppStateSnapshot> {
    let last: AppStateSnapshot | null = null;
    await expect
      .poll(
        async () => {
          last = await this.state();
          return pred(last);
        },
        { timeout, intervals: [100, 200, 500] },
      )
      .toBe(true);
    return last!;
  }

  async screenPosition(fragmentId: string, index: number): Promise<Point | null> {
    return this.page.evaluate(([f, i]) => window.pharos.screenPosition('analysis', f as string, i as number), [fragmentId, index] as const);
  }

  /** The stored descriptors of the current analysis at `indices`: per index, per scale
   * [τ/t, t·κ, φ, v] (null where undefined), from whichever backend ran. */
  async storedRows(indices: number[]): Promise<(number | null)[][][]> {
    const flat = await this.page.evaluate((ix) => window.pharos.storedRows!(ix), indices);
    const s = flat.length / (4 * Math.max(1, indices.length));
    return indices.map((_, p) => Array.from({ length: s }, (_, k) => flat.slice((p * s + k) * 4, (p * s + k) * 4 + 4)));
  }

  /** The first of `candidates` that is visible in the analysis view, with its screen position. */
  async visiblePoint(fragmentId: string, candidates: number[]): Promise<{ index: number; at: Point }> {
    for (const index of candidates) {
      const at = await this.screenPosition(fragmentId, index);
      if (at) return { index, at };
    }
    throw new Error(`none of ${candidates.length} candidate points is visible`);
  }

  canvas() {
    return this.page.locator('canvas#view');
  }

  async canvasCenter(): Promise<Point> {
    const b = (await this.canvas().boundingBox())!;
    return { x: b.x + b.width / 2, y: b.y + b.height / 2 };
  }

  // --- Touch, through the DevTools protocol (what a finger does) ---------------------------
  private touch(type: 'touchStart' | 'touchMove' | 'touchEnd', points: Point[]): Promise<void> {
    return this.fingers.send(type, points);
  }

  async tap(p: Point): Promise<void> {
    await this.page.touchscreen.tap(p.x, p.y);
  }

  /** One finger held still until the page has recognised a long-press (Hammer's Press fires
   * after LONG_PRESS_MS, web/src/input/gestures.ts, and starts a similarity query: a new
   * `query.seq`), then lifted. Fails if no query starts while the finger rests. */
  async longPress(p: Point, timeout = 15_000): Promise<void> {
    const before = (await this.state()).query?.seq ?? 0;
    await this.touch('touchStart', [p]);
    try {
      await expect
        .poll(async () => (await this.state()).query?.seq ?? 0, { message: `a long-press at (${p.x.toFixed(0)}, ${p.y.toFixed(0)}) starts a query`, timeout, intervals: [100] })
        .toBeGreaterThan(before);
    } finally {
      await this.touch('touchEnd', []);
    }
  }

  /** The pause between two events of one gesture (see touch.ts). */
  gesturePace(ms: number): Promise<void> {
    return gesturePace(this.page, ms);
  }

  /** One finger dragged from `a` to `b`. */
  async drag(a: Point, b: Point, steps = 12): Promise<void> {
    await this.touch('touchStart', [a]);
    for (let k = 1; k <= steps; k++) {
      await this.touch('touchMove', [{ x: a.x + ((b.x - a.x) * k) / steps, y: a.y + ((b.y - a.y) * k) / steps }]);
      await gesturePace(this.page, 16);
    }
    await this.touch('touchEnd', []);
  }

  /** Two fingers on a horizontal line through `c`, from `from` to `to` px apart, the pair's
   * centre moving by `shift` px (a pinch, a two-finger pan, or both). */
  async twoFingers(c: Point, from: number, to: number, shift: Point = { x: 0, y: 0 }, steps = 12): Promise<void> {
    const at = (k: number) => {
      const d = (from + ((to - from) * k) / steps) / 2;
      const cx = c.x + (shift.x * k) / steps;
      const cy = c.y + (shift.y * k) / steps;
      return [
        { x: cx - d, y: cy },
        { x: cx + d, y: cy },
      ];
    };
    await this.touch('touchStart', at(0));
    for (let k = 1; k <= steps; k++) {
      await this.touch('touchMove', at(k));
      await gesturePace(this.page, 16);
    }
    await this.touch('touchEnd', []);
  }

  // --- Pixels --------------------------------------------------------------------------------
  private async pixels(): Promise<PNG> {
    await expect(this.canvas()).toBeVisible();
    return PNG.sync.read(await this.canvas().screenshot());
  }

  /** Pixels of a screenshot of the view canvas that differ from the background colour. */
  async canvasCoverage(): Promise<{ nonBackground: number; total: number }> {
    const png = await this.pixels();
    let nonBackground = 0;
    for (let i = 0; i < png.width * png.height; i++) if (!nearColour(png, i, BACKGROUND, 24)) nonBackground++;
    return { nonBackground, total: png.width * png.height };
  }

  /** Pixels of the view canvas in the similarity highlight colour. */
  async highlightPixels(): Promise<number> {
    const png = await this.pixels();
    let n = 0;
    for (let i = 0; i < png.width * png.height; i++) if (nearColour(png, i, HIGHLIGHT, 29)) n++;
    return n;
  }
}

declare global {
  interface Window {
    pharos: {
      ready(): Promise<void>;
      state(): unknown;
      screenPosition(view: 'analysis', fragmentId: string, pointIndex: number): { x: number; y: number } | null;
      storedRows?(indices: number[]): Promise<(number | null)[]>;
    };
  }
}
