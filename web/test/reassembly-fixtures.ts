// Fixtures shared by the reassembly unit tests: a turn about z, a small fragment's metadata
// (its start pose and reference pose from its number), and a command list run through the
// reducer.
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import type { Matrix } from '../src/app/reassembly/math';
import type { FragmentMeta, ReassemblyState } from '../src/app/reassembly/state';

/** A turn by `a` radians about z, then the translation `t` (row-major 4×4). */
export function rotZ(a: number, t: [number, number, number] = [0, 0, 0]): Matrix {
  const c = Math.cos(a);
  const s = Math.sin(a);
  return [c, -s, 0, t[0], s, c, 0, t[1], 0, 0, 1, t[2], 0, 0, 0, 1];
}

export const meta = (i: number): FragmentMeta => ({
  id: `fragment-0${i}`,
  name: `fragment-0${i}`,
  count: 100,
  centroid: [0, 0, 0],
  diag: 10,
  startPose: rotZ(0.3 * i, [20 * i, 0, 0]),
  referencePose: rotZ(0.1 * i, [0, 0, 5 * i]),
});

export function run(cmds: ReassemblyCommand[], s: ReassemblyState): ReassemblyState {
  return cmds.reduce(reduceReassembly, s);
}
