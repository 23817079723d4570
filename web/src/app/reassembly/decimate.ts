// What a pane draws of a fragment: at most `budget` of its points (the point budget per pane,
// `?budget=N`), chosen uniformly at random with a fixed seed and kept in random order, so any
// prefix is a uniform subset too (the result pane draws a prefix). Taps pick among the drawn
// points; `drawn[k]` maps drawn point k back to its index in the file, the index every
// contract speaks of (pairs, screenPosition). Pure: no three.js.

/** Points drawn per pane by default: a full pane still orbits smoothly. */
export const DEFAULT_POINT_BUDGET = 300_000;
export const MIN_POINT_BUDGET = 1_000;
export const MAX_POINT_BUDGET = 4_000_000;

/** A small deterministic generator (mulberry32): the same fragment draws the same points. */
function random(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/**
 * The file indices of the drawn points of a fragment of `count` points: all of them in file
 * order when `shuffle` is false and they fit the budget (the demo, whose points are already in
 * random order), else `min(count, budget)` of them in random order (a partial Fisher–Yates).
 */
export function drawOrder(count: number, budget: number, shuffle: boolean, seed = 1): Uint32Array {
  const n = Math.max(0, Math.floor(count));
  const m = Math.min(n, Math.max(1, Math.floor(budget)));
  if (!shuffle && m === n) {
    const all = new Uint32Array(n);
    for (let i = 0; i < n; i++) all[i] = i;
    return all;
  }
  const perm = new Uint32Array(n);
  for (let i = 0; i < n; i++) perm[i] = i;
  const rnd = random(seed);
  for (let i = 0; i < m; i++) {
    const j = i + Math.floor(rnd() * (n - i));
    const t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
  }
  return perm.slice(0, m);
}

/** Gathers per-point values (`stride` numbers per point) of the file order into the drawn order. */
export function gather<T extends Float32Array | Uint8Array>(values: T, drawn: Uint32Array, stride = 1): T {
  const out = new (values.constructor as { new (n: number): T })(drawn.length * stride);
  for (let k = 0; k < drawn.length; k++) for (let c = 0; c < stride; c++) out[k * stride + c] = values[drawn[k] * stride + c];
  return out;
}

/** The file index of drawn point `k` (undefined outside). */
export function fileIndex(drawn: Uint32Array, k: number): number | undefined {
  return Number.isInteger(k) && k >= 0 && k < drawn.length ? drawn[k] : undefined;
}

/** The budget from `?budget=N` (clamped), or the default. */
export function pointBudget(param: string | null): number {
  const v = Number(param ?? NaN);
  if (!Number.isFinite(v) || (param ?? '').trim() === '') return DEFAULT_POINT_BUDGET;
  return Math.min(MAX_POINT_BUDGET, Math.max(MIN_POINT_BUDGET, Math.round(v)));
}

/** A seed from a fragment id (FNV-1a), so each fragment draws its own subset. */
export function seedOf(id: string): number {
  let h = 0x811c9dc5;
  for (let i = 0; i < id.length; i++) h = Math.imul(h ^ id.charCodeAt(i), 0x01000193);
  return h >>> 0;
}
