// The placeholder point set shown until loading exists: `n` points of a unit sphere on a
// Fibonacci spiral (almost uniform, deterministic), with outward unit normals and a
// gentle bump so that the shading is not flat.
import type { PointCloud } from './scene';

export function placeholderCloud(n = 20000): PointCloud {
  const positions = new Float32Array(3 * n);
  const normals = new Float32Array(3 * n);
  const golden = Math.PI * (3 - Math.sqrt(5));
  for (let i = 0; i < n; i++) {
    const z = 1 - (2 * (i + 0.5)) / n;
    const r = Math.sqrt(1 - z * z);
    const a = golden * i;
    const x = r * Math.cos(a);
    const y = r * Math.sin(a);
    const bump = 1 + 0.08 * Math.sin(5 * x) * Math.sin(5 * y) * Math.sin(5 * z);
    positions.set([x * bump, y * bump, z * bump], 3 * i);
    normals.set([x, y, z], 3 * i);
  }
  return { info: { id: 'placeholder', source: 'placeholder', dim: 3, count: n }, positions, normals };
}
