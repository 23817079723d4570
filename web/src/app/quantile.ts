// The one quantile of the app: legend ranges and the auto threshold of the analysis view, the
// similarity threshold and the latency figures of the reassembly page.

/**
 * The q-quantile (0..1) of the finite values of `values` by nearest rank: the smallest of them
 * with at least a share q of them at or below it (q = 0: the smallest). Reads at most about
 * `sample` of the values, at a fixed stride (all by default). NaN when there is no finite value.
 */
export function quantile(values: ArrayLike<number>, q: number, sample = Number.POSITIVE_INFINITY): number {
  const stride = Math.max(1, Math.floor(values.length / sample));
  const picked: number[] = [];
  for (let i = 0; i < values.length; i += stride) {
    const v = values[i];
    if (Number.isFinite(v)) picked.push(v);
  }
  if (picked.length === 0) return Number.NaN;
  picked.sort((a, b) => a - b);
  return picked[Math.min(picked.length - 1, Math.max(0, Math.ceil(q * picked.length) - 1))];
}
