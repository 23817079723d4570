// Comparing a shared scene with the sharer's: what both browsers must show alike.

/** Numbers to 5 significant digits: a shared fragment travels as float32 PLY, so quantities the
 * app derives from the points (bounding sphere, default scales) may differ in the 7th digit from
 * the sharer's, whose demo points were generated in double precision. */
export function rounded(v: unknown): unknown {
  if (typeof v === 'number') return Math.abs(v) < 1e-9 ? 0 : Number(v.toPrecision(5));
  if (Array.isArray(v)) return v.map(rounded);
  if (v && typeof v === 'object') return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, rounded(x)]));
  return v;
}
