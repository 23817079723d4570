// The share layer without a browser: links, the PLY encoder, and the session (autosave, sync
// queue, offline, conflicts kept, view links) against an in-memory server that follows the
// API's rules (If-Match, 409, 403), with the real scene format (wasm).
import { readFileSync } from 'node:fs';
import { describe, expect, it, vi } from 'vitest';
import { initSync, scene_format_version, scene_normalize } from '../src/engine/pkg/gls_wasm.js';
import { ApiError, ConflictError, OfflineError, type ShareServer } from '../src/share/api';
import { IDENTITY, matrixFromPose, poseFromMatrix, type SceneDocument } from '../src/share/document';
import { sha256Hex } from '../src/share/hash';
import { editPath, parseSceneLink, viewLink } from '../src/share/links';
import { encodePly, encodePlyBlob } from '../src/share/ply';
import { ShareSession, type HostContent, type ShareHost } from '../src/share/session';
import { memoryStore } from '../src/share/store';

initSync({ module: readFileSync(new URL('../src/engine/pkg/gls_wasm_bg.wasm', import.meta.url)) });
const format = { version: scene_format_version(), normalize: (j: string) => scene_normalize(j) };

describe('share links', () => {
  it('parses view and edit links and refuses others', () => {
    expect(parseSceneLink('/s/AbC_-9', '')).toEqual({ id: 'AbC_-9', editKey: null });
    const key = 'k'.repeat(43);
    expect(parseSceneLink('/s/abc', `#edit=${key}`)).toEqual({ id: 'abc', editKey: key });
    expect(parseSceneLink('/s/abc/', '#edit=short')).toEqual({ id: 'abc', editKey: null });
    expect(parseSceneLink('/analyze', '')).toBeNull();
    expect(parseSceneLink('/s/a%2Fb', '')).toBeNull();
    expect(parseSceneLink('/s/', '')).toBeNull();
    expect(editPath('abc', key)).toBe(`/s/abc#edit=${key}`);
    expect(viewLink('http://h:1', 'abc')).toBe('http://h:1/s/abc');
  });
});

describe('PLY encoder', () => {
  it('writes binary little-endian floats (and colours) deterministically', () => {
    const positions = new Float32Array([0, 1, 2, 3, 4, 5]);
    const normals = new Float32Array([0, 0, 1, 0, 1, 0]);
    const a = encodePly({ positions, normals, colors: new Uint8Array([1, 2, 3, 4, 5, 6]) });
    const b = encodePly({ positions, normals, colors: new Uint8Array([1, 2, 3, 4, 5, 6]) });
    expect(a).toEqual(b);
    const text = new TextDecoder().decode(a.subarray(0, a.indexOf(10, a.indexOf(101 /* e */) + 60)));
    expect(text).toContain('format binary_little_endian 1.0\nelement vertex 2\n');
    const header = 'end_header\n';
    const start = new TextDecoder().decode(a).indexOf(header) + header.length;
    expect(a.length - start).toBe(2 * 27);
    expect(new DataView(a.buffer).getFloat32(start + 27 + 8, true)).toBe(5);
    expect(a[a.length - 1]).toBe(6);
    expect(() => encodePly({ positions: new Float32Array(0), normals: null, colors: null })).toThrow('at least one point');
  });

  it("writes a mesh's triangles as faces after the points", () => {
    const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0]);
    const triangles = new Uint32Array([0, 1, 2, 2, 1, 3]);
    const a = encodePly({ positions, normals: null, colors: null, triangles });
    const all = new TextDecoder().decode(a);
    expect(all).toContain('element vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar uint vertex_indices\nend_header\n');
    const start = all.indexOf('end_header\n') + 'end_header\n'.length;
    expect(a.length - start).toBe(4 * 12 + 2 * 13);
    const faces = new DataView(a.buffer, a.byteOffset + start + 48);
    expect([faces.getUint8(0), faces.getUint32(1, true), faces.getUint32(5, true), faces.getUint32(9, true)]).toEqual([3, 0, 1, 2]);
    expect([faces.getUint8(13), faces.getUint32(14, true), faces.getUint32(18, true), faces.getUint32(22, true)]).toEqual([3, 2, 1, 3]);
    // no triangles: no face element
    expect(new TextDecoder().decode(encodePly({ positions, normals: null, colors: null, triangles: new Uint32Array(0) }))).not.toContain('element face');
    expect(() => encodePly({ positions, normals: null, colors: null, triangles: new Uint32Array([0, 1, 4]) })).toThrow('triangles');
  });

  it('writes the same bytes into a Blob part by part', async () => {
    const n = 1000;
    const positions = Float32Array.from({ length: 3 * n }, (_, i) => Math.sin(i));
    const normals = Float32Array.from({ length: 3 * n }, (_, i) => Math.cos(i));
    const whole = encodePly({ positions, normals, colors: null });
    const blob = encodePlyBlob({ positions, normals, colors: null }, 64);
    expect(blob.size).toBe(whole.length);
    expect(new Uint8Array(await blob.arrayBuffer())).toEqual(whole);
  });

  it('converts poses between quaternion + translation and row-major matrices', () => {
    const m = matrixFromPose([0, 0, Math.SQRT1_2, Math.SQRT1_2], [1, 2, 3]);
    expect(m.map((v) => Math.round(v * 1e12) / 1e12 + 0)).toEqual([0, -1, 0, 1, 1, 0, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1]);
    const p = poseFromMatrix(m);
    expect(p.translation).toEqual([1, 2, 3]);
    expect(p.rotation[2]).toBeCloseTo(Math.SQRT1_2, 12);
    expect(matrixFromPose([0, 0, 0, 1], [0, 0, 0])).toEqual(IDENTITY);
  });
});

/** The API's rules in memory. `offline` makes every call fail as unreachable. */
function fakeServer() {
  const blobs = new Map<string, Uint8Array>();
  const scenes = new Map<string, { key: string; revisions: string[] }>();
  let n = 0;
  const s = {
    offline: false,
    blobs,
    scenes,
    calls: [] as string[],
    /** What each upload sent (a Blob from the offline store). */
    uploads: [] as (Uint8Array | Blob)[],
    check(call: string) {
      s.calls.push(call);
      if (s.offline) throw new OfflineError();
    },
    /** Another editor saves a revision. */
    edit(id: string, doc: string) {
      scenes.get(id)!.revisions.push(format.normalize(doc));
    },
  };
  const api: ShareServer = {
    async hasFragment(h) {
      s.check('head');
      return blobs.has(h);
    },
    async uploadFragment(data) {
      s.check('upload');
      s.uploads.push(data);
      const bytes = data instanceof Blob ? new Uint8Array(await data.arrayBuffer()) : data;
      const id = await sha256Hex(bytes);
      blobs.set(id, bytes);
      return { id, points: 0 };
    },
    async fragment(h) {
      s.check('fragment');
      const b = blobs.get(h);
      if (!b) throw new ApiError(404, 'no fragment');
      return b;
    },
    async createScene(json) {
      s.check('create');
      const doc = JSON.parse(format.normalize(json)) as SceneDocument;
      for (const f of doc.fragments) if (!blobs.has(f.hash)) throw new ApiError(400, 'missing fragment');
      const id = `scene${++n}`;
      const key = `key-${id}-0123456789abcdef`;
      scenes.set(id, { key, revisions: [format.normalize(json)] });
      return { id, editKey: key, revision: 1 };
    },
    async scene(id) {
      s.check('get');
      const sc = scenes.get(id);
      if (!sc) throw new ApiError(404, 'no scene');
      return { id, revision: sc.revisions.length, scene: JSON.parse(sc.revisions[sc.revisions.length - 1]) };
    },
    async updateScene(id, key, base, json) {
      s.check('put');
      const sc = scenes.get(id)!;
      if (key !== sc.key) throw new ApiError(403, 'bad key');
      if (base !== sc.revisions.length) throw new ConflictError(sc.revisions.length, JSON.parse(sc.revisions[sc.revisions.length - 1]), 'stale revision');
      sc.revisions.push(format.normalize(json));
      return sc.revisions.length;
    },
  };
  return { s, api };
}

/** A host with one fragment whose view yaw the test changes. */
function fakeHost() {
  const listeners = new Set<() => void>();
  const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0]);
  const h = {
    yaw: 0,
    restored: [] as SceneDocument[],
    loading: false,
    change(yaw: number) {
      h.yaw = yaw;
      for (const l of listeners) l();
    },
  };
  const host: ShareHost = {
    capture(): HostContent | null {
      if (h.loading) return null;
      return {
        fragments: [{ id: 'a', name: 'a.ply', points: 3, hasColor: false, hasNormals: true, pose: IDENTITY, bytes: () => encodePly({ positions, normals: positions, colors: null }) }],
        rest: { title: 'test', view: { yaw: h.yaw } },
      };
    },
    async restore(doc) {
      h.restored.push(doc);
      h.yaw = Number(doc.view.yaw ?? 0);
    },
    subscribe(fn) {
      listeners.add(fn);
      return () => listeners.delete(fn);
    },
  };
  return { h, host };
}

function session(server: ShareServer, host: ShareHost, store = memoryStore(), paths: string[] = []) {
  return new ShareSession({ host, server, store, format, origin: 'http://test', navigate: (p) => paths.push(p), debounceMs: 1, retryMs: 5 });
}

/** Waits for the session's debounced capture of the last change to run, and for it to be recorded. */
async function captured(ss: ShareSession): Promise<void> {
  await vi.waitFor(() => expect(ss.capturePending).toBe(false), { interval: 1 });
  await ss.flushCapture();
}

describe('share session', () => {
  it('shares, autosaves every change as a revision, and shows both links', async () => {
    const { s, api } = fakeServer();
    const { h, host } = fakeHost();
    const paths: string[] = [];
    const ss = session(api, host, memoryStore(), paths);
    expect(ss.status().state).toBe('local');
    await ss.share();
    const st = ss.status();
    expect(st.mode).toBe('edit');
    expect(st.viewLink).toBe('http://test/s/scene1');
    expect(st.editLink).toBe('http://test/s/scene1#edit=key-scene1-0123456789abcdef');
    expect(paths).toEqual(['/s/scene1#edit=key-scene1-0123456789abcdef']);
    expect(s.blobs.size).toBe(1);
    h.change(0.5);
    await captured(ss);
    await ss.save();
    expect(ss.status()).toMatchObject({ state: 'synced', revision: 2, pending: false });
    expect(JSON.parse(s.scenes.get('scene1')!.revisions[1]).view.yaw).toBe(0.5);
    // No change, no revision.
    await ss.save();
    expect(s.scenes.get('scene1')!.revisions.length).toBe(2);
    // The same fragment is uploaded once.
    expect(s.calls.filter((c) => c === 'upload').length).toBe(1);
  });

  it('uploads each missing fragment as a Blob from the offline store, saying which of how many', async () => {
    const { s, api } = fakeServer();
    const listeners = new Set<() => void>();
    const cloud = (k: number) => encodePlyBlob({ positions: new Float32Array([k, 0, 0, 0, k, 0, 0, 0, k]), normals: null, colors: null });
    const made: string[] = [];
    const host: ShareHost = {
      capture: () => ({
        fragments: [1, 2, 3].map((k) => ({ id: `f${k}`, name: `f${k}`, points: 3, hasColor: false, hasNormals: false, pose: IDENTITY, bytes: () => {
            made.push(`f${k}`);
            return cloud(k);
          },
        })),
        rest: { title: 'three' },
      }),
      restore: async () => undefined,
      subscribe: (fn) => {
        listeners.add(fn);
        return () => listeners.delete(fn);
      },
    };
    // the server has the second one already
    const second = new Uint8Array(await cloud(2).arrayBuffer());
    s.blobs.set(await sha256Hex(second), second);
    const store = memoryStore();
    const ss = session(api, host, store);
    const seen: string[] = [];
    ss.subscribe((st) => seen.push(st.message));
    await ss.share();
    expect(s.uploads.length).toBe(2);
    expect(s.uploads.every((u) => u instanceof Blob)).toBe(true);
    expect(seen.filter((m) => m.startsWith('Uploading'))).toEqual(['Uploading fragment 1 of 2 (1 kB)…', 'Uploading fragment 2 of 2 (1 kB)…']);
    expect(ss.status().message).toMatch(/^Saved/);
    // the bytes are asked once per fragment and kept in the store, by hash
    await ss.save();
    expect(made).toEqual(['f1', 'f2', 'f3']);
    const doc = JSON.parse(s.scenes.get('scene1')!.revisions[0]) as SceneDocument;
    for (const f of doc.fragments) expect(await store.file(f.hash)).toBeInstanceOf(Blob);
  });

  it('keeps offline edits on the device and syncs them when the server is back', async () => {
    const { s, api } = fakeServer();
    const { h, host } = fakeHost();
    const store = memoryStore();
    const ss = session(api, host, store);
    await ss.share();
    s.offline = true;
    h.change(1);
    await captured(ss);
    await ss.save();
    expect(ss.status()).toMatchObject({ state: 'offline', pending: true, revision: 1 });
    expect(JSON.parse((await store.getScene('scene1'))!.doc).view.yaw).toBe(1);
    h.change(2);
    await captured(ss);
    // A new page on the same device (reload while offline) opens the local copy.
    const { h: h2, host: host2 } = fakeHost();
    const ss2 = session(api, host2, store);
    await ss2.open({ id: 'scene1', editKey: 'key-scene1-0123456789abcdef' });
    expect(h2.yaw).toBe(2);
    expect(ss2.status()).toMatchObject({ state: 'offline', pending: true });
    ss.dispose();
    s.offline = false;
    ss2.networkBack();
    await vi.waitFor(() => expect(ss2.status()).toMatchObject({ state: 'synced', revision: 2, pending: false }), { interval: 1 });
    expect(JSON.parse(s.scenes.get('scene1')!.revisions[1]).view.yaw).toBe(2);
  });

  it('keeps both versions on a conflict and lets the user choose', async () => {
    const { s, api } = fakeServer();
    const { h, host } = fakeHost();
    const store = memoryStore();
    const ss = session(api, host, store);
    await ss.share();
    const theirs = s.scenes.get('scene1')!.revisions[0].replace('"yaw":0', '"yaw":7');
    s.edit('scene1', theirs);
    h.change(3);
    await captured(ss);
    await ss.save();
    expect(ss.status()).toMatchObject({ state: 'conflict', conflict: { revision: 2 }, pending: true });
    expect(s.scenes.get('scene1')!.revisions.length).toBe(2);
    // Both are kept: theirs on the server and in the record, mine as the working copy.
    const rec = (await store.getScene('scene1'))!;
    expect(JSON.parse(rec.conflict!.doc).view.yaw).toBe(7);
    expect(JSON.parse(rec.doc).view.yaw).toBe(3);
    await ss.resolve('mine');
    expect(ss.status()).toMatchObject({ state: 'synced', revision: 3 });
    const revs = s.scenes.get('scene1')!.revisions.map((r) => JSON.parse(r).view.yaw);
    expect(revs).toEqual([0, 7, 3]);
    expect((await store.kept('scene1')).map((k) => JSON.parse(k.doc).view.yaw)).toEqual([7]);
  });

  it('on "use theirs" shows their version and keeps mine on the device; "save mine as a copy" makes a new scene', async () => {
    const { s, api } = fakeServer();
    const { h, host } = fakeHost();
    const store = memoryStore();
    const paths: string[] = [];
    const ss = session(api, host, store, paths);
    await ss.share();
    s.edit('scene1', s.scenes.get('scene1')!.revisions[0].replace('"yaw":0', '"yaw":7'));
    h.change(3);
    await captured(ss);
    await ss.save();
    await ss.resolve('theirs');
    expect(h.yaw).toBe(7);
    expect(ss.status()).toMatchObject({ state: 'synced', revision: 2, pending: false });
    expect((await store.kept('scene1')).map((k) => JSON.parse(k.doc).view.yaw)).toEqual([3]);

    s.edit('scene1', s.scenes.get('scene1')!.revisions[0].replace('"yaw":0', '"yaw":8'));
    h.change(4);
    await captured(ss);
    await ss.save();
    expect(ss.status().state).toBe('conflict');
    await ss.resolve('copy');
    expect(ss.status()).toMatchObject({ state: 'synced', sceneId: 'scene2', revision: 1 });
    expect(JSON.parse(s.scenes.get('scene2')!.revisions[0]).view.yaw).toBe(4);
    expect(s.scenes.get('scene1')!.revisions.length).toBe(3);
    expect(paths[paths.length - 1]).toBe('/s/scene2#edit=key-scene2-0123456789abcdef');
  });

  it('opens a view link read-only and offers a copy', async () => {
    const { s, api } = fakeServer();
    const { host } = fakeHost();
    const owner = session(api, host);
    await owner.share();
    const { h: h2, host: host2 } = fakeHost();
    const viewer = session(api, host2);
    await viewer.open({ id: 'scene1', editKey: null });
    expect(h2.restored.length).toBe(1);
    expect(h2.restored[0].fragments[0].hash).toBe([...s.blobs.keys()][0]);
    expect(viewer.status()).toMatchObject({ mode: 'view', state: 'view', editLink: null, viewLink: 'http://test/s/scene1' });
    h2.change(9);
    await captured(viewer);
    await viewer.save();
    expect(s.scenes.get('scene1')!.revisions.length).toBe(1);
    expect(viewer.status().message).toContain('cannot save');
    await viewer.saveCopy();
    expect(viewer.status()).toMatchObject({ mode: 'edit', sceneId: 'scene2' });
    expect(JSON.parse(s.scenes.get('scene2')!.revisions[0]).view.yaw).toBe(9);
  });

  it('says so when a scene was never opened here and the server cannot be reached', async () => {
    const { s, api } = fakeServer();
    const { host } = fakeHost();
    s.offline = true;
    const ss = session(api, host);
    await ss.open({ id: 'nowhere', editKey: null });
    expect(ss.status().error).toContain('cannot be reached');
    await ss.share();
    expect(ss.status().error).toContain('needs the server');
  });

  it('turns to view-only when the server refuses the key', async () => {
    const { s, api } = fakeServer();
    const { h, host } = fakeHost();
    const ss = session(api, host);
    await ss.share();
    s.scenes.get('scene1')!.key = 'rotated';
    h.change(5);
    await captured(ss);
    await ss.save();
    expect(ss.status()).toMatchObject({ mode: 'view' });
    expect(ss.status().error).toContain('edit key');
  });
});
