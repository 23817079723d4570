// A reassembly session through the scene document (web/src/share/reassembly/document.ts):
// captured, judged by the wasm build of pharos-scene (the server's rules), restored into a
// fresh page, captured again (the same text), with what names missing fragments or points
// dropped on restore; and which page a share link opens (share/scene-page.ts).
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { initSync, scene_format_version, scene_normalize } from '../src/engine/pkg/gls_wasm.js';
import { reduceReassembly, type ReassemblyCommand } from '../src/app/reassembly/commands';
import { objectsKey } from '../src/app/reassembly/doc';
import { reassemblySnapshot } from '../src/app/reassembly/snapshot';
import { initialReassembly, type ReassemblyState } from '../src/app/reassembly/state';
import type { SceneDocument } from '../src/share/document';
import { documentPose, reassemblyFromDocument, reassemblyRest, referencePoses } from '../src/share/reassembly/document';
import { pageOfDocument, pageOfLink } from '../src/share/scene-page';
import { memoryStore } from '../src/share/store';
import { OfflineError, type ShareServer } from '../src/share/api';

import { meta, rotZ, run } from './reassembly-fixtures';

initSync({ module: readFileSync(new URL('../src/engine/pkg/gls_wasm_bg.wasm', import.meta.url)) });

function loaded(): ReassemblyState {
  return run([{ type: 'scene/loading', total: 3 }, ...[1, 2, 3].map((i) => ({ type: 'scene/fragment', fragment: meta(i) }) as ReassemblyCommand), { type: 'scene/ready' }], initialReassembly());
}

const a = (fragment: string, point: number) => ({ fragment, point });

/** Fragments 1 and 2 validated into a group from three pairs, fragment 3 in the right pane with an open pair, the view changed. */
function session(): ReassemblyState {
  let s = run(
    [
      { type: 'pane/assign-free', fragment: 'fragment-01' },
      { type: 'pane/assign-free', fragment: 'fragment-02' },
      ...[1, 2, 3].flatMap((k) => [
        { type: 'marker/tap', side: 'left', anchor: a('fragment-01', 10 * k) } as ReassemblyCommand,
        { type: 'marker/tap', side: 'right', anchor: a('fragment-02', 10 * k + 1) } as ReassemblyCommand,
      ]),
    ],
    loaded(),
  );
  s = reduceReassembly(s, {
    type: 'result/arrived',
    ticket: { input: s.input, objects: objectsKey(s.doc) },
    outcome: { transform: rotZ(0.123456789, [1.5, -2.25, 0.1]), rms: 0.1, iterations: 5, pairsUsed: 50, method: 'horn', ms: 3, dT: 0.5, contact: 0.04, penetration: 0 },
  });
  return run(
    [
      { type: 'assembly/validate' },
      { type: 'pane/assign-free', fragment: 'fragment-03' },
      { type: 'marker/tap', side: 'left', anchor: a('fragment-02', 5) },
      { type: 'camera/orbit', view: 'left', dYaw: 0.4, dPitch: -0.1 },
      { type: 'camera/zoom', view: 'result', factor: 1.7 },
      { type: 'view/transparent', on: true },
      { type: 'view/curvature', on: true, scale: 1.25 },
    ],
    s,
  );
}

/** The document a page would save (fragment hashes made up: the host adds the real ones). */
function documentOf(s: ReassemblyState): string {
  const fragments = s.fragments.map((f, k) => ({ id: f.id, hash: String(k + 1).repeat(64), name: f.name, points: f.count, hasColor: false, hasNormals: true, pose: documentPose(s, f.id) }));
  return scene_normalize(JSON.stringify({ ...reassemblyRest(s, 'Demo statue'), formatVersion: scene_format_version(), fragments }));
}

function restored(json: string): ReassemblyState {
  const doc = JSON.parse(json) as SceneDocument;
  const refs = referencePoses(doc);
  const fresh = run(
    [
      { type: 'scene/loading', total: doc.fragments.length },
      ...doc.fragments.map((f) => ({ type: 'scene/fragment', fragment: { ...meta(Number(f.id.slice(-1))), startPose: f.pose, referencePose: refs[f.id] ?? null } }) as ReassemblyCommand),
    ],
    initialReassembly(),
  );
  const { doc: record, view } = reassemblyFromDocument(doc);
  return run([{ type: 'scene/restore', doc: record, view }, { type: 'scene/ready' }], fresh);
}

describe('a reassembly session as a scene document', () => {
  it('holds the fragments, poses, pairings, groups, history, reference and view, and the server rules accept it', () => {
    const s = session();
    const doc = JSON.parse(documentOf(s)) as SceneDocument;
    expect(doc.fragments.map((f) => f.id)).toEqual(['fragment-01', 'fragment-02', 'fragment-03']);
    expect(doc.fragments[1].pose).toEqual(s.doc.poses['fragment-02'].map((v) => expect.closeTo(v, 9)));
    expect(doc.pairings.map((p) => [p.id, p.validated, p.pairs.length])).toEqual([
      ['join-1', true, 3],
      ['open', false, 1],
    ]);
    expect(doc.pairings[0].result).toEqual(rotZ(0.123456789, [1.5, -2.25, 0.1]).map((v) => expect.closeTo(v, 10)));
    expect(doc.groups).toEqual([{ id: 'group-1', fragments: ['fragment-01', 'fragment-02'] }]);
    expect(doc.history).toEqual([{ op: 'join', group: 'group-1', fragments: ['fragment-02'], pairing: 'join-1' }]);
    expect(Object.keys(doc.reference?.poses ?? {})).toEqual(['fragment-01', 'fragment-02', 'fragment-03']);
    expect(doc.view).toMatchObject({ page: 'reassemble', panes: { left: 'fragment-01', right: 'fragment-03' }, transparent: true, curvature: { on: true, scale: 1.25 } });
  });

  it('restores into a fresh page as the same session, and captures back to the same text', () => {
    const s = session();
    const json = documentOf(s);
    const r = restored(json);
    const snap = (x: ReassemblyState) => {
      const { canUndo, canRedo, canValidate, result, latencies, ...rest } = reassemblySnapshot(x);
      void [canUndo, canRedo, canValidate, result, latencies];
      return JSON.parse(JSON.stringify(rest, (_, v: unknown) => (typeof v === 'number' ? Number(v.toPrecision(10)) : v))) as unknown;
    };
    expect(snap(r)).toEqual(snap(s));
    expect(r.doc.history.map((e) => e.op)).toEqual(['join']);
    expect(r.past).toEqual([]);
    expect(documentOf(r)).toBe(json);
    // the next validation gets a new group number; ungroup and its history entry
    const u = run([{ type: 'assembly/ungroup', fragment: 'fragment-01' }], r);
    expect(JSON.parse(documentOf(u)).history.map((h: { op: string }) => h.op)).toEqual(['join', 'ungroup']);
    expect(r.doc.nextGroup).toBe(2);
  });

  it('drops, on restore, what names a fragment or point the page does not have', () => {
    const doc = JSON.parse(documentOf(session())) as SceneDocument;
    const { doc: record, view } = reassemblyFromDocument({ ...doc, view: { ...doc.view, panes: { left: 'fragment-09', right: 'fragment-03' }, cameras: { left: { yaw: 'x' } } } });
    expect(record.panes).toEqual({ left: null, right: 'fragment-03' });
    expect(view.cameras).toBeNull();
    // a page that has only two of the fragments: the pair on fragment-02 at point 500 (of 100) goes
    const two = run([{ type: 'scene/loading', total: 2 }, ...[1, 2].map((i) => ({ type: 'scene/fragment', fragment: meta(i) }) as ReassemblyCommand)], initialReassembly());
    const bad = { ...record, panes: { left: 'fragment-01', right: 'fragment-03' }, pairs: [{ id: 1, left: a('fragment-02', 500), right: null }, { id: 2, left: a('fragment-01', 3), right: null }] };
    const r = reduceReassembly(two, { type: 'scene/restore', doc: bad, view });
    expect(r.doc.panes).toEqual({ left: 'fragment-01', right: null });
    expect(r.doc.pairs).toEqual([{ id: 2, left: a('fragment-01', 3), right: null }]);
    expect(r.doc.groups).toEqual([{ id: 'group-1', fragments: ['fragment-01', 'fragment-02'] }]);
    // B may not be a member of A's group
    const same = reduceReassembly(two, { type: 'scene/restore', doc: { ...record, panes: { left: 'fragment-01', right: 'fragment-02' } }, view });
    expect(same.doc.panes).toEqual({ left: 'fragment-01', right: null });
  });
});

describe('the page a share link opens', () => {
  it('is the one the scene names, else the analysis view for one fragment without pairings', () => {
    expect(pageOfDocument({ view: { page: 'analyze' }, fragments: [1, 2] })).toBe('analyze');
    expect(pageOfDocument({ view: { page: 'reassemble' }, fragments: [1] })).toBe('reassemble');
    expect(pageOfDocument({ view: {}, fragments: [1], pairings: [], groups: [] })).toBe('analyze');
    expect(pageOfDocument({ view: {}, fragments: [1, 2], pairings: [], groups: [] })).toBe('reassemble');
    expect(pageOfDocument(null)).toBe('reassemble');
  });

  it('reads the device copy when it has unsynced changes or the server is unreachable', async () => {
    const store = memoryStore();
    const server = (page: string | null) =>
      ({
        scene: async () => {
          if (page === null) throw new OfflineError('offline');
          return { id: 's1', revision: 1, scene: { view: { page }, fragments: [] } };
        },
      }) as unknown as ShareServer;
    const link = { id: 's1', editKey: null };
    expect(await pageOfLink(link, server('analyze'), store)).toBe('analyze');
    expect(await pageOfLink(link, server(null), store)).toBe('reassemble');
    await store.putScene({ id: 's1', editKey: null, base: 1, doc: JSON.stringify({ view: { page: 'analyze' } }), dirty: false, conflict: null, updatedAt: 0 });
    expect(await pageOfLink(link, server(null), store)).toBe('analyze');
    expect(await pageOfLink(link, server('reassemble'), store)).toBe('reassemble');
    await store.putScene({ id: 's1', editKey: 'k', base: 1, doc: JSON.stringify({ view: { page: 'analyze' } }), dirty: true, conflict: null, updatedAt: 0 });
    expect(await pageOfLink(link, server('reassemble'), store)).toBe('analyze');
  });
});
