// Page object of the reassembly page with the user's own fragments: opening files through the
// page's first file input, the real fracture pairs of ../shared (with their known solution,
// SOURCE.md: obj2 back in place by the exact inverse of T) as the reference the test measures
// against, small STL / OBJ / PLY files written for a test, and the state fields of issue 11.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { fragmentFromPly, invert, ReassemblyPage, type Matrix, type ReassemblyState } from './reassembly-page';

/** The shared data beside the checkout (never copied into the repository). */
export const SHARED = join(fileURLToPath(new URL('../..', import.meta.url)), '..', 'shared');
export const REAL_PAIRS = join(SHARED, 'data', 'real_fracture_pairs_aafr');

export interface OwnFragment {
  id: string;
  name: string;
  count: number;
  source: 'demo' | 'file';
  normals: 'exact' | 'file' | 'estimated';
  group: string | null;
  pose: Matrix;
}

export type OwnState = Omit<ReassemblyState, 'fragments'> & {
  fragments: OwnFragment[];
  hasReference: boolean;
  budget: number;
  imports: { file: string; fragment: string | null; points: number; normals: string | null; ms: number; error: string | null }[];
  device: { state: 'off' | 'saved' | 'error'; saves: number; fragments: number; groups: number; error: string | null } | null;
};

/** The two files of a real pair and its solution: fragment 2's pose that puts it back (inverse of T). */
export function realPair(name: string, fracture = 'fracture_1_2'): { files: [string, string]; solution: Matrix } {
  const dir = join(REAL_PAIRS, name, fracture);
  const sol = JSON.parse(readFileSync(join(dir, 'solution', 'solution.json'), 'utf8')) as { T: number[][] };
  return { files: [join(dir, 'objects', 'obj1_challenge.ply'), join(dir, 'objects', 'obj2_challenge.ply')], solution: invert(sol.T.flat()) };
}

/** A file's points as the geometry helpers take them, with `referencePose` its pose in the solved pair. */
export const fragmentOf = fragmentFromPly;

/** A binary STL of a closed cone (`n` side and `n` base triangles), every corner written anew (unwelded). */
export function stlBytes(n = 24): Buffer {
  const tris: number[][] = [];
  for (let k = 0; k < n; k++) {
    const a = (2 * Math.PI * k) / n;
    const b = (2 * Math.PI * ((k + 1) % n)) / n;
    const p = [Math.cos(a), Math.sin(a), 0];
    const q = [Math.cos(b), Math.sin(b), 0];
    tris.push([0, 0, 1, ...p, ...q]);
    tris.push([0, 0, 0, ...q, ...p]);
  }
  const out = Buffer.alloc(84 + 50 * tris.length);
  out.writeUInt32LE(tris.length, 80);
  tris.forEach((t, i) => {
    const o = 84 + 50 * i;
    // stored normal zero: the winding decides
    for (let k = 0; k < 9; k++) out.writeFloatLE(t[k], o + 12 + 4 * k);
  });
  return out;
}

/** An OBJ grid of `side`² vertices on a wavy sheet, faces, no normals. */
export function objText(side = 30): string {
  const lines: string[] = [];
  for (let i = 0; i < side; i++) for (let j = 0; j < side; j++) lines.push(`v ${i / side} ${j / side} ${0.05 * Math.sin(i / 3) * Math.cos(j / 4)}`);
  for (let i = 0; i + 1 < side; i++)
    for (let j = 0; j + 1 < side; j++) {
      const v = i * side + j + 1;
      lines.push(`f ${v} ${v + 1} ${v + side}`, `f ${v + 1} ${v + side + 1} ${v + side}`);
    }
  return `${lines.join('\n')}\n`;
}

export class OwnFragmentsPage extends ReassemblyPage {
  /** The page's first file input ("Open fragments…", several files). */
  fileInput() {
    return this.page.locator('input[type=file]').first();
  }

  async open(files: string[]): Promise<void> {
    await this.fileInput().setInputFiles(files);
  }

  own(): Promise<OwnState> {
    return this.page.evaluate(() => window.pharos.state() as unknown as OwnState);
  }

  /** Waits until `predicate` holds on the own-fragment state. */
  async untilOwn(predicate: (s: OwnState) => boolean, what: string, timeoutMs = 60_000): Promise<OwnState> {
    await this.until((s) => predicate(s as unknown as OwnState), what, timeoutMs);
    return this.own();
  }

  /** Taps a fragment's thumbnail and waits for it in `side`. */
  async assign(id: string, side: 'left' | 'right'): Promise<void> {
    const t = await this.screenPosition('selection', id, 0);
    if (!t) throw new Error(`no thumbnail for ${id}`);
    await this.tap(t.x, t.y);
    await this.until((s) => s.panes[side] === id, `${id} in the ${side} pane`);
  }
}
