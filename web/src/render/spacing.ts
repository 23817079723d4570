// A point set's typical spacing, for splat sizes on both pages: cheap (128 probes, each against
// every point), not exact; the reassembly page refines each splat by its own neighbours
// (gls_core::splat_radius).

/** 2 × the median distance from 128 spread points to their nearest neighbour. */
export function estimateSpacing(p: Float32Array): number {
  const n = p.length / 3;
  if (n < 2) return 1;
  const step = Math.max(1, Math.floor(n / 128));
  const d: number[] = [];
  for (let i = 0; i < n; i += step) {
    let best = Infinity;
    const x = p[3 * i], y = p[3 * i + 1], z = p[3 * i + 2];
    for (let j = 0; j < n; j++) {
      if (j === i) continue;
      const dx = p[3 * j] - x, dy = p[3 * j + 1] - y, dz = p[3 * j + 2] - z;
      const q = dx * dx + dy * dy + dz * dz;
      if (q < best && q > 0) best = q;
    }
    if (Number.isFinite(best)) d.push(Math.sqrt(best));
  }
  d.sort((a, b) => a - b);
  return 2 * (d[Math.floor(d.length / 2)] ?? 1);
}
