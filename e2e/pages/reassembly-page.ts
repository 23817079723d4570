// Page object of the reassembly page (/): the `window.pharos` test interface, real touch input
// (Playwright's touchscreen for taps, CDP Input.dispatchTouchEvent for drags with several
// fingers at once), and the demo statue's points from `pharos demo reassembly` (the same
// points and indices the page generates), with the geometry the tests need to find
// corresponding points through the reference assembly.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { expect, type Page } from '@playwright/test';
import { PHAROS } from './cli';
import { collectErrors, Fingers, gesturePace } from './touch';

export type Matrix = number[];
export const IDENTITY: Matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
export type Vec3 = [number, number, number];
export type View = 'left' | 'right' | 'result' | 'selection';

export interface Anchor {
  fragment: string;
  point: number;
}

export interface PoseError {
  rotationDeg: number;
  translation: number;
  translationPct: number;
}

/** The part of the reassembly page's `state()` (web/src/reassembly/main.ts) the tests read. */
export interface ReassemblyState {
  route: string;
  status: 'loading' | 'ready' | 'error';
  engine: { status: string; version: string | null; error: string | null };
  panes: { left: string | null; right: string | null };
  pairs: { id: number; left: Anchor | null; right: Anchor | null }[];
  selectedPair: number | null;
  result: {
    left: string;
    right: string;
    transform: Matrix;
    rms: number;
    iterations: number;
    ms: number;
    /** How the start pose came from the pairs: horn, line-and-normals, one-pair-and-normal. */
    method: string;
    /** Shares of B's points touching A (normals opposed) and inside A's solid. */
    contact: number;
    penetration: number;
    current: boolean;
    latencyMs: number | null;
    error: PoseError | null;
    /** The alternatives (several starts, verified once the input settles). */
    verified: boolean;
    score: number | null;
    uncertain: boolean;
    alternatives: { transform: Matrix; contact: number; penetration: number; score: number }[];
    alternative: number;
    verifyMs: number | null;
    /** The continuity path's figures (units of the larger diagonal); null from the taps and the ICP. */
    continuity: { tapRms: number; skinRms: number; lineRms: number; faceGap: number; faceRms: number; marksUsed: number } | null;
  } | null;
  /** The continuity marks: the paint mode, the lines and skin points on each pane's object. */
  marks: { mode: 'line' | 'skin' | null; left: { lines: number; skinPoints: number }; right: { lines: number; skinPoints: number } };
  groups: { id: string; fragments: string[] }[];
  fragments: { id: string; name: string; count: number; placed: boolean; group: string | null; pose: Matrix; referencePose: Matrix | null; error: (PoseError & { relativeTo: string }) | null }[];
  canUndo: boolean;
  canRedo: boolean;
  canValidate: boolean;
  transparent: boolean;
  training: boolean;
  curvature: { on: boolean; scale: number };
  cameras: Record<'left' | 'right' | 'result', { yaw: number; pitch: number; distance: number; target: Vec3 }>;
  latencies: number[];
  latency: { count: number; p50: number | null; p95: number | null; parts: Record<string, number | null> };
  superseded: number;
  stale: number;
  /** The tangible mode: poses are B into A's frame. */
  direct: {
    on: boolean;
    clutch: boolean;
    preview: { transform: Matrix; rms: number; support: number; behind: number } | null;
    handPose: Matrix | null;
    moves: number;
    answered: number;
    ignored: number;
    aTurn: Matrix;
  };
  /** Fragments drawn with each point's own splat radius. */
  splatRadii: string[];
  /** Fragments drawn as their mesh's triangles. */
  meshes: string[];
  /** Fragments whose κ·t at the curvature scale is attached. */
  curvatureReady: string[];
  radianceScaling: { on: boolean; strength: number; mode: 'object' | 'screen' };
  /** Eye-dome lighting in the panes. */
  eyeDome: boolean;
  /** Frame times of the last seconds, points drawn per view (and per fragment shown there: 0
   * outside the view), frames drawn. */
  frame: { p50Ms: number | null; p95Ms: number | null; drawn: Record<'left' | 'result' | 'right', number>; drawnByFragment: Record<'left' | 'result' | 'right', Record<string, number>>; count: number; lighter: number };
  /** How the demo was loaded (from the files built with the app, or generated) and when it was ready. */
  demo: { from: 'files' | 'generated'; readyMs: number } | null;
  prop: { session: string | null; phones: number; latencyMs: { p50: number | null; p95: number | null }; parts: { relayMs: number | null; drawMs: number | null }; readings: number; samples: number };
  similar: { pane: 'left' | 'right'; fragment: string; point: number; status: 'computing' | 'done' | 'failed'; count: { left: number; right: number } | null; threshold: number | null; ms: number | null } | null;
}

// ---------------------------------------------------------------------------------------
// rigid transforms (row-major 4×4, flat)

export function multiply(a: Matrix, b: Matrix): Matrix {
  const o = new Array<number>(16).fill(0);
  for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) for (let k = 0; k < 4; k++) o[4 * i + j] += a[4 * i + k] * b[4 * k + j];
  return o;
}

export function invert(m: Matrix): Matrix {
  const r = [m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]];
  const t = [m[3], m[7], m[11]];
  return [r[0], r[1], r[2], -(r[0] * t[0] + r[1] * t[1] + r[2] * t[2]), r[3], r[4], r[5], -(r[3] * t[0] + r[4] * t[1] + r[5] * t[2]), r[6], r[7], r[8], -(r[6] * t[0] + r[7] * t[1] + r[8] * t[2]), 0, 0, 0, 1];
}

export function apply(m: Matrix, p: ArrayLike<number>, o = 0): Vec3 {
  return [m[0] * p[o] + m[1] * p[o + 1] + m[2] * p[o + 2] + m[3], m[4] * p[o] + m[5] * p[o + 1] + m[6] * p[o + 2] + m[7], m[8] * p[o] + m[9] * p[o + 1] + m[10] * p[o + 2] + m[11]];
}

export function rotate(m: Matrix, v: ArrayLike<number>, o = 0): Vec3 {
  return [m[0] * v[o] + m[1] * v[o + 1] + m[2] * v[o + 2], m[4] * v[o] + m[5] * v[o + 1] + m[6] * v[o + 2], m[8] * v[o] + m[9] * v[o + 1] + m[10] * v[o + 2]];
}

/** score.py's errors: angle of R_est R_trueᵀ, and the distance of the two images of `point` in % of `diag`. */
export function poseError(est: Matrix, truth: Matrix, point: Vec3, diag: number): PoseError {
  const d = multiply(est, invert(truth));
  const c = (d[0] + d[5] + d[10] - 1) / 2;
  const s = Math.hypot(d[9] - d[6], d[2] - d[8], d[4] - d[1]) / 2;
  const a = apply(est, point);
  const b = apply(truth, point);
  const translation = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  return { rotationDeg: (Math.atan2(s, c) * 180) / Math.PI, translation, translationPct: (100 * translation) / diag };
}

// ---------------------------------------------------------------------------------------
// the demo statue, as `pharos demo reassembly` writes it

export interface DemoFragment {
  id: string;
  positions: Float64Array;
  normals: Float64Array;
  referencePose: Matrix;
  centroid: Vec3;
  diag: number;
}

function readPly(path: string): { positions: Float64Array; normals: Float64Array } {
  const bytes = readFileSync(path);
  const end = bytes.indexOf('end_header\n') + 'end_header\n'.length;
  const header = bytes.subarray(0, end).toString('latin1');
  const n = Number(/element vertex (\d+)/.exec(header)?.[1] ?? 0);
  if (!header.includes('binary_little_endian') || (header.match(/property double/g) ?? []).length !== 6) throw new Error(`${path}: unexpected PLY layout`);
  const view = new DataView(bytes.buffer, bytes.byteOffset + end, n * 48);
  const positions = new Float64Array(3 * n);
  const normals = new Float64Array(3 * n);
  for (let i = 0; i < n; i++) {
    for (let k = 0; k < 3; k++) {
      positions[3 * i + k] = view.getFloat64(48 * i + 8 * k, true);
      normals[3 * i + k] = view.getFloat64(48 * i + 24 + 8 * k, true);
    }
  }
  return { positions, normals };
}

/** A fragment's points from a PLY file, with its centroid and bounding-box diagonal. */
export function fragmentFromPly(id: string, file: string, referencePose: Matrix): DemoFragment {
  const { positions, normals } = readPly(file);
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const c = [0, 0, 0];
  for (let i = 0; i < positions.length; i += 3)
    for (let k = 0; k < 3; k++) {
      c[k] += positions[i + k];
      lo[k] = Math.min(lo[k], positions[i + k]);
      hi[k] = Math.max(hi[k], positions[i + k]);
    }
  const n = positions.length / 3;
  return { id, positions, normals, referencePose, centroid: [c[0] / n, c[1] / n, c[2] / n], diag: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
}

/** The demo fragments written by the native `pharos demo reassembly` (cached per binary build). */
export function demoScene(): Map<string, DemoFragment> {
  const stamp = Math.round(statSync(PHAROS).mtimeMs);
  const dir = join(tmpdir(), `pharos-e2e-demo-reassembly-${stamp}`);
  if (!existsSync(join(dir, 'scene.json'))) {
    mkdirSync(dir, { recursive: true });
    execFileSync(PHAROS, ['demo', 'reassembly', '--out', dir], { stdio: ['ignore', 'pipe', 'pipe'] });
  }
  const scene = JSON.parse(readFileSync(join(dir, 'scene.json'), 'utf8')) as { fragments: { id: string; file: string; referencePose: number[][] }[] };
  const out = new Map<string, DemoFragment>();
  for (const f of scene.fragments) {
    out.set(f.id, fragmentFromPly(f.id, join(dir, f.file), f.referencePose.flat()));
  }
  return out;
}

export interface Correspondence {
  /** A point of fragment `a`, and the point of fragment `b` at the same place in the reference assembly. */
  a: Anchor;
  b: Anchor;
  /** World position in the reference assembly, and A's normal there (world). */
  world: Vec3;
  normal: Vec3;
}

/**
 * Fragment `b`'s points in the reference assembly, in a grid of cells of `radius`: the nearest
 * of them to a world point within `radius`, among those `accept` takes (their index, world
 * position and normal).
 */
export class ReferenceGrid {
  private readonly grid = new Map<string, number[]>();
  private readonly world: Vec3[] = [];

  constructor(
    private readonly b: DemoFragment,
    private readonly radius: number,
  ) {
    for (let j = 0; j < b.positions.length / 3; j++) {
      const w = apply(b.referencePose, b.positions, 3 * j);
      this.world.push(w);
      const key = this.cell(w).join(',');
      const list = this.grid.get(key);
      if (list) list.push(j);
      else this.grid.set(key, [j]);
    }
  }

  private cell(w: Vec3): number[] {
    return w.map((v) => Math.floor(v / this.radius));
  }

  normal(j: number): Vec3 {
    return rotate(this.b.referencePose, this.b.normals, 3 * j);
  }

  nearest(w: Vec3, accept: (j: number) => boolean = () => true): { j: number; d: number } | null {
    const g = this.cell(w);
    let best: { j: number; d: number } | null = null;
    for (let dx = -1; dx <= 1; dx++)
      for (let dy = -1; dy <= 1; dy++)
        for (let dz = -1; dz <= 1; dz++)
          for (const j of this.grid.get(`${g[0] + dx},${g[1] + dy},${g[2] + dz}`) ?? []) {
            const q = this.world[j];
            const d = Math.hypot(q[0] - w[0], q[1] - w[1], q[2] - w[2]);
            if (d < this.radius && (best === null || d < best.d) && accept(j)) best = { j, d };
          }
    return best;
  }
}

const dot3 = (u: Vec3, v: Vec3): number => u[0] * v[0] + u[1] * v[1] + u[2] * v[2];

/**
 * Points of `a` with a point of `b` within `radius` in the reference assembly and opposed
 * normals (the shared fracture face), every `stride`-th point of `a`.
 */
export function correspondences(a: DemoFragment, b: DemoFragment, radius = 0.35, stride = 5): Correspondence[] {
  const grid = new ReferenceGrid(b, radius);
  const out: Correspondence[] = [];
  for (let i = 0; i < a.positions.length / 3; i += stride) {
    const w = apply(a.referencePose, a.positions, 3 * i);
    const na = rotate(a.referencePose, a.normals, 3 * i);
    const hit = grid.nearest(w);
    if (hit === null || dot3(na, grid.normal(hit.j)) > -0.8) continue;
    out.push({ a: { fragment: a.id, point: i }, b: { fragment: b.id, point: hit.j }, world: w, normal: na });
  }
  return out;
}

/** `count` items of `items` spread apart by farthest-point choice on `pos`. */
export function spread<T>(items: T[], pos: (t: T) => Vec3, count: number): T[] {
  if (items.length <= count) return [...items];
  const chosen = [items[0]];
  while (chosen.length < count) {
    let best = items[0];
    let bestD = -1;
    for (const it of items) {
      const p = pos(it);
      const d = Math.min(...chosen.map((c) => Math.hypot(...(pos(c).map((v, k) => v - p[k]) as Vec3))));
      if (d > bestD) {
        bestD = d;
        best = it;
      }
    }
    chosen.push(best);
  }
  return chosen;
}

// ---------------------------------------------------------------------------------------
// the page

/** A seeded generator for the taps' noise (splitmix32), so that a failure replays. */
export function noise(seed: number): () => number {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x9e3779b9) >>> 0;
    let z = s;
    z = Math.imul(z ^ (z >>> 16), 0x85ebca6b) >>> 0;
    z = Math.imul(z ^ (z >>> 13), 0xc2b2ae35) >>> 0;
    return ((z ^ (z >>> 16)) >>> 0) / 4294967296;
  };
}

export class ReassemblyPage {
  readonly errors: string[];
  private readonly fingers: Fingers;

  constructor(readonly page: Page) {
    this.errors = collectErrors(page);
    this.fingers = new Fingers(page);
  }

  async goto(query = ''): Promise<void> {
    await this.page.goto(`/${query}`);
    await this.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  }

  async ready(): Promise<void> {
    await this.page.evaluate(() => window.pharos.ready());
  }

  state(): Promise<ReassemblyState> {
    return this.page.evaluate(() => window.pharos.state() as unknown as ReassemblyState);
  }

  screenPosition(view: View, fragment: string, point: number): Promise<{ x: number; y: number } | null> {
    return this.page.evaluate(([v, f, i]) => window.pharos.screenPosition(v as never, f as string, i as number), [view, fragment, point] as const);
  }

  /** screenPosition of many points at once (one round trip). */
  screenPositions(view: View, anchors: Anchor[]): Promise<({ x: number; y: number } | null)[]> {
    return this.page.evaluate(([v, list]) => list.map((a) => window.pharos.screenPosition(v as never, a.fragment, a.point)), [view, anchors] as const);
  }

  async rect(view: View): Promise<{ x: number; y: number; width: number; height: number }> {
    const box = await this.page.locator(`[data-view="${view}"]`).boundingBox();
    if (!box) throw new Error(`no [data-view=${view}]`);
    return box;
  }

  /** A tap with one finger (touchStart + touchEnd). */
  async tap(x: number, y: number): Promise<void> {
    await this.page.touchscreen.tap(x, y);
  }

  /**
   * Fingers down at `paths[k].from` together, moved in `steps` steps to `paths[k].to`
   * together (one touchMove carries every finger), then lifted together; `stepMs` apart (the
   * gesture's pace, touch.ts). The lift comes one step after the last move, as a finger that
   * stops before it lifts: a lift right on a move is a flick still moving, the case that left a
   * fling behind to swallow the next tap (web/src/input/no-fling.ts).
   */
  async drag(paths: { from: { x: number; y: number }; to: { x: number; y: number } }[], steps = 12, stepMs = 30): Promise<void> {
    const at = (t: number) => paths.map((p) => ({ x: p.from.x + (p.to.x - p.from.x) * t, y: p.from.y + (p.to.y - p.from.y) * t }));
    await this.fingers.send('touchStart', at(0));
    for (let s = 1; s <= steps; s++) {
      await gesturePace(this.page, stepMs);
      await this.fingers.send('touchMove', at(s / steps));
    }
    await gesturePace(this.page, stepMs);
    await this.fingers.send('touchEnd', []);
  }

  /** Puts `left` and `right` in their panes by tapping their thumbnails (the free pane takes each). */
  async assignByTap(left: string, right: string): Promise<void> {
    for (const [id, side] of [
      [left, 'left'],
      [right, 'right'],
    ] as const) {
      const t = await this.screenPosition('selection', id, 0);
      if (!t) throw new Error(`no thumbnail of ${id} in view`);
      await this.tap(t.x, t.y);
      await this.until((x) => x.panes[side] === id, `${id} in the ${side} pane`);
    }
  }

  /** Fingers down at `points` (finger k at points[k]), and kept down. */
  async press(points: { x: number; y: number }[]): Promise<void> {
    await this.fingers.send('touchStart', points);
  }

  /** The fingers that are down moved from `from` to `to` in `steps` steps `stepMs` apart, kept down. */
  async moveFingers(from: { x: number; y: number }[], to: { x: number; y: number }[], steps = 10, stepMs = 30): Promise<void> {
    for (let s = 1; s <= steps; s++) {
      await gesturePace(this.page, stepMs);
      const t = s / steps;
      await this.fingers.send('touchMove', from.map((p, k) => ({ x: p.x + (to[k].x - p.x) * t, y: p.y + (to[k].y - p.y) * t })));
    }
  }

  /** Every finger lifted, one step after the last move. */
  async lift(stepMs = 30): Promise<void> {
    await gesturePace(this.page, stepMs);
    await this.fingers.send('touchEnd', []);
  }

  /** One finger held still at (x, y) for `ms`, then lifted: a long-press. This page tells it
   * from the events' own time stamps at the lift (held LONG_PRESS_MS = 550 or more,
   * web/src/input/reassembly/gestures.ts), so the hold is the gesture itself, not a wait. */
  async longPress(x: number, y: number, ms = 800): Promise<void> {
    await this.fingers.send('touchStart', [{ x, y }]);
    await gesturePace(this.page, ms);
    await this.fingers.send('touchEnd', []);
  }

  /** One finger along a polyline (`steps` moves per segment, `stepMs` apart; the lift one step
   * after the last move, as in `drag`). */
  async dragAlong(points: { x: number; y: number }[], steps = 8, stepMs = 20): Promise<void> {
    await this.fingers.send('touchStart', [points[0]]);
    for (let k = 1; k < points.length; k++) {
      for (let s = 1; s <= steps; s++) {
        await gesturePace(this.page, stepMs);
        const t = s / steps;
        const a = points[k - 1];
        const b = points[k];
        await this.fingers.send('touchMove', [{ x: a.x + (b.x - a.x) * t, y: a.y + (b.y - a.y) * t }]);
      }
    }
    await gesturePace(this.page, stepMs);
    await this.fingers.send('touchEnd', []);
  }

  /**
   * Resolves once the page has run `count` animation frames from now. The views draw in a
   * requestAnimationFrame callback scheduled when the state changes (web/src/render/
   * render/reassembly/views.ts), and the browser dispatches queued input before a frame's callbacks:
   * so after a state change has been seen, two frames later it is drawn and presented, and
   * every event already sent (a gesture's trailing click) has been handled.
   */
  async frames(count = 2): Promise<void> {
    await this.page.evaluate(
      (n) =>
        new Promise<void>((resolve) => {
          const step = (left: number) => (left === 0 ? resolve() : requestAnimationFrame(() => step(left - 1)));
          step(n);
        }),
      count,
    );
  }

  /** Waits until `predicate(state)` holds (polling), and returns that state. */
  async until(predicate: (s: ReassemblyState) => boolean, what: string, timeoutMs = 20_000): Promise<ReassemblyState> {
    let s = await this.state();
    try {
      await expect
        .poll(
          async () => {
            s = await this.state();
            return predicate(s);
          },
          { timeout: timeoutMs, intervals: [50] },
        )
        .toBe(true);
    } catch {
      throw new Error(`timed out waiting for ${what}; state: ${JSON.stringify({ panes: s.panes, pairs: s.pairs, result: s.result && { ...s.result, transform: undefined }, groups: s.groups })}`);
    }
    return s;
  }
}

// ---------------------------------------------------------------------------------------
// the workflow's steps (reassembly.spec.ts, own-fragments.spec.ts)

/** Radians of orbit per pixel of a one-finger drag (web/src/input/reassembly/gestures.ts); the loop below corrects any error. */
const ORBIT_PER_PIXEL = 0.008;

function wrap(a: number): number {
  return Math.atan2(Math.sin(a), Math.cos(a));
}

/** Orbits a pane (one-finger drags) until its camera looks at the surface with world normal `n` from the front. */
export async function face(app: ReassemblyPage, view: 'left' | 'right', n: Vec3): Promise<void> {
  const yaw = Math.atan2(n[1], n[0]);
  const pitch = Math.max(-1.2, Math.min(1.2, Math.asin(Math.max(-1, Math.min(1, n[2])))));
  const r = await app.rect(view);
  for (let k = 0; k < 4; k++) {
    const cam = (await app.state()).cameras[view];
    const dYaw = wrap(yaw - cam.yaw);
    const dPitch = pitch - cam.pitch;
    if (Math.abs(dYaw) < 0.05 && Math.abs(dPitch) < 0.05) return;
    // start off the centre so that the drag rarely starts on a marker (none yet, anyway)
    const dx = Math.max(-0.8 * r.width, Math.min(0.8 * r.width, -dYaw / ORBIT_PER_PIXEL));
    const dy = Math.max(-0.8 * r.height, Math.min(0.8 * r.height, dPitch / ORBIT_PER_PIXEL));
    const from = { x: r.x + r.width / 2 - dx / 2, y: r.y + r.height / 2 - dy / 2 };
    await app.drag([{ from, to: { x: from.x + dx, y: from.y + dy } }], 10, 16);
  }
}

/** The world normal, in the pane's current poses, of a correspondence's point on fragment `f`. */
function normalNow(s: ReassemblyState, f: DemoFragment, point: number): Vec3 {
  const pose = s.fragments.find((x) => x.id === f.id)?.pose as number[];
  return rotate(pose, f.normals, 3 * point);
}

function mean(vs: Vec3[]): Vec3 {
  const c: Vec3 = [0, 0, 0];
  for (const v of vs) for (let k = 0; k < 3; k++) c[k] += v[k] / vs.length;
  const n = Math.hypot(...c) || 1;
  return c.map((v) => v / n) as Vec3;
}

/**
 * Shows the shared face of `a` (a member of the left pane's object) and `b` (the right pane's)
 * in both panes and returns `count` spread correspondences visible in both.
 */
export async function visiblePairs(app: ReassemblyPage, demo: Map<string, DemoFragment>, cands: Correspondence[], count: number): Promise<{ c: Correspondence; left: { x: number; y: number }; right: { x: number; y: number } }[]> {
  const s = await app.state();
  const a = demo.get(cands[0].a.fragment) as DemoFragment;
  const b = demo.get(cands[0].b.fragment) as DemoFragment;
  await face(app, 'left', mean(cands.filter((_, i) => i % 7 === 0).map((c) => normalNow(s, a, c.a.point))));
  await face(app, 'right', mean(cands.filter((_, i) => i % 7 === 0).map((c) => normalNow(s, b, c.b.point))));
  const sample = cands.filter((_, i) => i % Math.max(1, Math.floor(cands.length / 400)) === 0);
  const left = await app.screenPositions('left', sample.map((c) => c.a));
  const right = await app.screenPositions('right', sample.map((c) => c.b));
  const lr = await app.rect('left');
  const rr = await app.rect('right');
  const inside = (p: { x: number; y: number } | null, r: { x: number; y: number; width: number; height: number }) => p !== null && p.x > r.x + 30 && p.x < r.x + r.width - 30 && p.y > r.y + 40 && p.y < r.y + r.height - 30;
  const both = sample.map((c, i) => ({ c, left: left[i], right: right[i] })).filter((x) => inside(x.left, lr) && inside(x.right, rr)) as { c: Correspondence; left: { x: number; y: number }; right: { x: number; y: number } }[];
  expect(both.length, 'corresponding points visible in both panes').toBeGreaterThanOrEqual(count);
  return spread(both, (x) => x.c.world, count);
}

/** Taps the pairs (left then right, each with ±3 px of noise) and waits for the current result. */
export async function tapPairs(app: ReassemblyPage, pairs: { left: { x: number; y: number }; right: { x: number; y: number } }[], rnd: () => number): Promise<ReassemblyState> {
  const jitter = () => (rnd() - 0.5) * 6;
  for (const p of pairs) {
    const before = (await app.state()).pairs.length;
    await app.tap(p.left.x + jitter(), p.left.y + jitter());
    await app.until((s) => s.pairs.length === before + 1, 'a new marker on the left');
    await app.tap(p.right.x + jitter(), p.right.y + jitter());
    await app.until((s) => s.pairs.length === before + 1 && s.pairs[before].right !== null, 'the pair completed on the right');
  }
  return app.until((s) => s.result?.current === true && s.result.latencyMs !== null, 'the result of the last pair');
}

