// The user's own fragments (issue 11): the budgeted decimation and its index mapping, fragment
// names and ids from file names, removal (undoable), the snapshot's source / normals fields,
// training only with a reference, and the device session's choice of what to keep.
import { describe, expect, it } from 'vitest';
import { DEFAULT_POINT_BUDGET, drawOrder, fileIndex, gather, pointBudget, seedOf } from '../src/app/reassembly/decimate';
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import { reassemblySnapshot } from '../src/app/reassembly/snapshot';
import { initialReassembly, type FragmentMeta, type ReassemblyState } from '../src/app/reassembly/state';
import { isOwnSession } from '../src/share/device';
import type { SceneDocument } from '../src/share/document';
import { fragmentInfo, reassemblyRest } from '../src/share/reassembly/document';

const I = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
const meta = (id: string, extra: Partial<FragmentMeta> = {}): FragmentMeta => ({ id, name: id, count: 50, centroid: [0, 0, 0], diag: 0.1, startPose: I, referencePose: null, source: 'file', normals: 'file', ...extra });
const run = (cmds: ReassemblyCommand[], s: ReassemblyState = initialReassembly()) => cmds.reduce(reduceReassembly, s);

describe('budgeted decimation', () => {
  it('keeps the demo whole and in order under the budget', () => {
    const d = drawOrder(1000, 5000, false);
    expect(Array.from(d)).toEqual(Array.from({ length: 1000 }, (_, k) => k));
  });

  it('draws at most the budget, distinct file indices, the same for the same seed', () => {
    const d = drawOrder(2_000_000, DEFAULT_POINT_BUDGET, true, seedOf('pot'));
    expect(d.length).toBe(DEFAULT_POINT_BUDGET);
    expect(new Set(d).size).toBe(d.length);
    expect(Math.max(...d.subarray(0, 1000))).toBeLessThan(2_000_000);
    expect(Array.from(drawOrder(2_000_000, DEFAULT_POINT_BUDGET, true, seedOf('pot')).subarray(0, 50))).toEqual(Array.from(d.subarray(0, 50)));
    expect(Array.from(drawOrder(2_000_000, DEFAULT_POINT_BUDGET, true, seedOf('other')).subarray(0, 50))).not.toEqual(Array.from(d.subarray(0, 50)));
  });

  it('a prefix of the drawn order is spread over the whole file (the result pane draws a prefix)', () => {
    const d = drawOrder(100_000, 20_000, true, 7);
    const prefix = d.subarray(0, 1000);
    const firstHalf = Array.from(prefix).filter((i) => i < 50_000).length;
    expect(firstHalf).toBeGreaterThan(430);
    expect(firstHalf).toBeLessThan(570);
  });

  it('maps a tap on a drawn point to the file index, and gathers values into the drawn order', () => {
    const count = 10;
    const positions = new Float32Array(3 * count).map((_, k) => k);
    const drawn = drawOrder(count, 4, true, 3);
    const shown = gather(positions, drawn, 3);
    for (let k = 0; k < drawn.length; k++) {
      const file = fileIndex(drawn, k) as number;
      // the drawn point k is the file's point `file`
      expect(Array.from(shown.subarray(3 * k, 3 * k + 3))).toEqual(Array.from(positions.subarray(3 * file, 3 * file + 3)));
    }
    expect(fileIndex(drawn, 4)).toBeUndefined();
    expect(fileIndex(drawn, -1)).toBeUndefined();
    const mask = new Uint8Array(count).map((_, k) => (k % 2 ? 1 : 0));
    expect(Array.from(gather(mask, drawn))).toEqual(Array.from(drawn, (i) => i % 2));
  });

  it('reads ?budget=', () => {
    expect(pointBudget(null)).toBe(DEFAULT_POINT_BUDGET);
    expect(pointBudget('50000')).toBe(50_000);
    expect(pointBudget('3')).toBe(1000);
    expect(pointBudget('x')).toBe(DEFAULT_POINT_BUDGET);
  });
});

describe('imported fragments in the state', () => {
  const loaded = () => run([{ type: 'scene/loading', total: 2 }, { type: 'scene/fragment', fragment: meta('a', { normals: 'estimated' }) }, { type: 'scene/fragment', fragment: meta('b') }, { type: 'scene/ready' }]);

  it('shows source and normals, and no reference: no training', () => {
    const snap = reassemblySnapshot(loaded());
    expect(snap.fragments.map((f) => [f.id, f.source, f.normals])).toEqual([
      ['a', 'file', 'estimated'],
      ['b', 'file', 'file'],
    ]);
    expect(snap.hasReference).toBe(false);
    const demo = reassemblySnapshot(run([{ type: 'scene/fragment', fragment: { ...meta('d'), source: undefined, normals: undefined, referencePose: I } }]));
    expect([demo.fragments[0].source, demo.fragments[0].normals, demo.hasReference]).toEqual(['demo', 'exact', true]);
  });

  it('adding files keeps the session loading until they are in, a failed one is not waited for', () => {
    let s = run([{ type: 'scene/adding', count: 2 }], loaded());
    expect([s.status, s.total]).toEqual(['loading', 4]);
    s = run([{ type: 'scene/skipped' }, { type: 'scene/fragment', fragment: meta('c') }, { type: 'scene/ready' }], s);
    expect([s.status, s.loaded, s.total]).toEqual(['ready', 3, 3]);
  });

  it('removes a fragment from panes, pairs and groups, undoably', () => {
    let s = run([{ type: 'pane/assign', side: 'left', fragment: 'a' }, { type: 'pane/assign', side: 'right', fragment: 'b' }], loaded());
    s = run([{ type: 'fragment/remove', fragment: 'b' }], s);
    expect(reassemblySnapshot(s).fragments.map((f) => f.id)).toEqual(['a']);
    expect(s.doc.panes).toEqual({ left: 'a', right: null });
    s = run([{ type: 'history/undo' }], s);
    expect(reassemblySnapshot(s).fragments.map((f) => f.id)).toEqual(['a', 'b']);
    expect(s.doc.panes.right).toBe('b');
  });

  it('the document says where fragments came from, and drops removed ones', () => {
    const s = run([{ type: 'fragment/remove', fragment: 'b' }], loaded());
    const rest = reassemblyRest(s, 't');
    const view = rest.view as Record<string, unknown>;
    expect(view.sources).toEqual({ a: 'file' });
    expect(view.normals).toEqual({ a: 'estimated' });
    const doc = { ...rest, formatVersion: 2, fragments: [{ id: 'a', hash: 'h', name: 'a', points: 50, hasColor: false, hasNormals: true, pose: I }] } as unknown as SceneDocument;
    expect(fragmentInfo(doc)).toEqual({ a: { source: 'file', normals: 'estimated' } });
    expect(isOwnSession(doc)).toBe(true);
    expect(isOwnSession({ ...doc, view: { ...view, sources: { a: 'demo' } } })).toBe(false);
  });
});
