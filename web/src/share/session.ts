// The share session: the scene this page shows, where it lives (nowhere yet, a server scene
// this page may edit, or one it may only view), and the way local changes reach the server.
//
// - Every change of the content (the host calls back) is captured as a scene document after a
//   short pause, normalised by the shared format code, and, on an edit link, written to the
//   offline store at once (the working copy) and marked pending: the sync queue is "every
//   scene whose working copy is pending". Fragment bytes go to the offline store too, as the
//   host gives them (a Blob: never a second copy of a large fragment in the page); the session
//   keeps only their hashes.
// - Sync sends the working copy with `If-Match` = the revision it is based on, after
//   uploading the fragments the server lacks (each sent from the offline store as a Blob; the
//   status says "Uploading fragment k of n"). Unreachable server: retried with back-off and at
//   every `online` event. 409: the server's version is kept next to ours as a conflict, sync
//   stops for that scene and the user chooses (keep mine as a new revision, use theirs, or
//   save mine as a copy); whichever they choose, the other version is kept (server history or
//   the offline store's kept versions), never dropped.
// - Opening a link uses the server's version, or the offline copy when the server cannot be
//   reached or when the copy has pending changes.
// No DOM here (panel.ts draws the status); the host adapts the app (analysis/share-host.ts, reassembly/share-host.ts).
import { ApiError, ConflictError, OfflineError, type ShareServer } from './api';
import { readDocument, type Matrix, type SceneDocument, type SceneFormat } from './document';
import { sha256HexOf } from './hash';
import { editLink, editPath, viewLink, type SceneLink } from './links';
import type { LocalScene, OfflineStore } from './store';

export interface HostFragment {
  id: string;
  name: string;
  points: number;
  hasColor: boolean;
  hasNormals: boolean;
  pose: Matrix;
  /** The content hash, when the host knows it (a fragment restored from a document). */
  hash?: string;
  /** The fragment's PLY bytes (asked once per fragment; kept in the offline store, by hash). A
   * Blob keeps a large fragment's bytes out of the page's memory. */
  bytes(): Uint8Array | Blob | Promise<Uint8Array | Blob>;
}

export interface HostContent {
  fragments: HostFragment[];
  /** The rest of the document: title, pairings, groups, history, analysis, reference, view. */
  rest: Partial<Omit<SceneDocument, 'formatVersion' | 'fragments'>>;
}

export interface ShareHost {
  /** The current content, or null while it is not in a state to be saved (loading). */
  capture(): HostContent | null;
  /** Replaces the content by a document; `blobs` maps each fragment hash to its PLY bytes. */
  restore(doc: SceneDocument, blobs: Map<string, Uint8Array>): Promise<void>;
  /** Called back on every change that may change the document. */
  subscribe(listener: () => void): () => void;
}

export type ShareMode = 'local' | 'edit' | 'view';
export type ShareState = 'local' | 'opening' | 'synced' | 'pending' | 'offline' | 'conflict' | 'view' | 'error';

export interface ShareStatus {
  mode: ShareMode;
  state: ShareState;
  sceneId: string | null;
  viewLink: string | null;
  editLink: string | null;
  /** The server revision the working copy is based on. */
  revision: number | null;
  /** Local changes the server does not have yet. */
  pending: boolean;
  busy: boolean;
  conflict: { revision: number } | null;
  message: string;
  error: string | null;
}

export interface SessionDeps {
  host: ShareHost;
  server: ShareServer;
  store: OfflineStore;
  format: SceneFormat;
  /** e.g. `location.origin`. */
  origin: string;
  /** Shows a new address without reloading (history.replaceState). */
  navigate(path: string): void;
  /** Pause after a change before it is captured (ms). */
  debounceMs?: number;
  /** First retry delay when the server cannot be reached (ms); doubles up to 30 s. */
  retryMs?: number;
  /** Hears every captured document (normalised JSON; its fragments' bytes already in the
   * offline store) and every failure to capture one (device.ts keeps the session on the device). */
  captured?: { document(json: string): Promise<void>; failed(message: string): void };
}

function megabytes(n: number): string {
  return n < 1e6 ? `${Math.max(1, Math.round(n / 1e3))} kB` : `${(n / 1e6).toFixed(1)} MB`;
}

function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

export class ShareSession {
  private mode: ShareMode = 'local';
  private record: LocalScene | null = null;
  /** Unsaved changes on a view link (only "Save a copy" keeps them). */
  private viewDraft: string | null = null;
  private opening = false;
  private restoring = false;
  private busy = false;
  private online = true;
  private error: string | null = null;
  private listeners = new Set<(s: ShareStatus) => void>();
  /** Fragment id + points -> content hash (the bytes are in the offline store). */
  private hashes = new Map<string, string>();
  /** What an upload is doing now ("Uploading fragment k of n…"), shown as the status. */
  private progress: string | null = null;
  private onServer = new Set<string>();
  private captureTimer: ReturnType<typeof setTimeout> | null = null;
  private retryTimer: ReturnType<typeof setTimeout> | null = null;
  private retryDelay: number;
  private syncing: Promise<void> | null = null;
  private syncAgain = false;
  private capturing: Promise<void> = Promise.resolve();
  private readonly off: () => void;

  constructor(private readonly d: SessionDeps) {
    this.retryDelay = d.retryMs ?? 1000;
    this.off = d.host.subscribe(() => this.changed());
  }

  dispose(): void {
    this.off();
    if (this.captureTimer) clearTimeout(this.captureTimer);
    if (this.retryTimer) clearTimeout(this.retryTimer);
    this.listeners.clear();
  }

  subscribe(fn: (s: ShareStatus) => void): () => void {
    this.listeners.add(fn);
    return () => this.listeners.delete(fn);
  }

  status(): ShareStatus {
    const r = this.record;
    const conflict = r?.conflict ? { revision: r.conflict.revision } : null;
    const pending = !!r?.dirty;
    let state: ShareState;
    let text: string;
    if (this.opening) {
      state = 'opening';
      text = 'Opening the shared scene…';
    } else if (this.error && !r) {
      state = 'error';
      text = this.error;
    } else if (this.mode === 'local') {
      state = 'local';
      text = 'Not shared yet. Share uploads the fragments and gives a view link and an edit link.';
    } else if (this.mode === 'view') {
      state = 'view';
      text = this.viewDraft
        ? 'View only: this link cannot save changes. Your changes stay in this page unless you save a copy.'
        : 'View only: this link cannot save changes. Save a copy to edit your own.';
    } else if (conflict) {
      state = 'conflict';
      text = `Conflict: revision ${conflict.revision} was saved elsewhere while you edited. Both versions are kept; choose which goes on.`;
    } else if (pending && !this.online) {
      state = 'offline';
      text = 'Offline: changes are kept on this device and will be saved when the server is reachable.';
    } else if (pending) {
      state = 'pending';
      text = 'Saving…';
    } else {
      state = 'synced';
      text = `Saved (revision ${r?.base}).`;
    }
    if (this.progress) text = this.progress;
    return {
      mode: this.mode,
      state,
      sceneId: r?.id ?? null,
      viewLink: r ? viewLink(this.d.origin, r.id) : null,
      editLink: r?.editKey ? editLink(this.d.origin, r.id, r.editKey) : null,
      revision: r?.base ?? null,
      pending,
      busy: this.busy,
      conflict,
      message: text,
      error: this.error,
    };
  }

  private emit(): void {
    const s = this.status();
    for (const fn of this.listeners) fn(s);
  }

  /** The server answered (or not): updates the state and schedules retries. */
  private reached(ok: boolean): void {
    this.online = ok;
    if (ok) {
      this.retryDelay = this.d.retryMs ?? 1000;
      if (this.retryTimer) clearTimeout(this.retryTimer);
      this.retryTimer = null;
    } else if (!this.retryTimer) {
      this.retryTimer = setTimeout(() => {
        this.retryTimer = null;
        void this.sync();
      }, this.retryDelay);
      this.retryDelay = Math.min(this.retryDelay * 2, 30_000);
    }
  }

  /** The browser says the network is back: try now. */
  networkBack(): void {
    if (this.retryTimer) clearTimeout(this.retryTimer);
    this.retryTimer = null;
    this.retryDelay = this.d.retryMs ?? 1000;
    void this.sync();
  }

  networkLost(): void {
    this.online = false;
    this.emit();
  }

  // --- Capturing the content ------------------------------------------------------------------

  private changed(): void {
    if (this.restoring || this.opening) return;
    if (this.captureTimer) clearTimeout(this.captureTimer);
    this.captureTimer = setTimeout(() => {
      this.captureTimer = null;
      this.capturing = this.capture();
    }, this.d.debounceMs ?? 400);
  }

  /** A change waits for its pause to end before it is captured. */
  get capturePending(): boolean {
    return this.captureTimer !== null;
  }

  /** Captures now (a pending pause is cut short); resolves once recorded. */
  async flushCapture(): Promise<void> {
    if (this.captureTimer) {
      clearTimeout(this.captureTimer);
      this.captureTimer = null;
      this.capturing = this.capture();
    }
    await this.capturing;
  }

  private async fragmentHash(f: HostFragment): Promise<string> {
    const key = `${f.id}\u0000${f.points}`;
    const known = this.hashes.get(key);
    if (known) return known;
    if (f.hash) return f.hash;
    const bytes = await f.bytes();
    const hash = await sha256HexOf(bytes);
    // stored first: a failure (quota) leaves the hash unknown, so the next capture tries again
    await this.d.store.putBlob(hash, bytes);
    this.hashes.set(key, hash);
    return hash;
  }

  /** The current content as normalised JSON, or null when there is none to save. */
  private async currentJson(): Promise<string | null> {
    const c = this.d.host.capture();
    if (!c || c.fragments.length === 0) return null;
    const fragments = [];
    for (const f of c.fragments) {
      const hash = await this.fragmentHash(f);
      fragments.push({ id: f.id, hash, name: f.name, points: f.points, hasColor: f.hasColor, hasNormals: f.hasNormals, pose: f.pose });
    }
    const doc = { ...c.rest, formatVersion: this.d.format.version, fragments };
    return this.d.format.normalize(JSON.stringify(doc));
  }

  private async capture(): Promise<void> {
    let json: string | null;
    try {
      json = await this.currentJson();
    } catch (e) {
      this.error = `The scene cannot be saved: ${message(e)}`;
      this.d.captured?.failed(this.error);
      this.emit();
      return;
    }
    if (json === null) return;
    if (this.d.captured) await this.d.captured.document(json);
    const r = this.record;
    if (this.mode === 'view') {
      this.viewDraft = r && json === r.doc ? null : json;
      this.emit();
      return;
    }
    if (this.mode !== 'edit' || !r || json === r.doc) return;
    r.doc = json;
    r.dirty = true;
    r.updatedAt = Date.now();
    await this.d.store.putScene(r);
    this.emit();
    void this.sync();
  }

  // --- Sync -------------------------------------------------------------------------------------

  private async uploadMissing(json: string): Promise<void> {
    const doc = JSON.parse(json) as SceneDocument;
    const missing: string[] = [];
    for (const hash of new Set(doc.fragments.map((f) => f.hash))) {
      if (this.onServer.has(hash)) continue;
      if (await this.d.server.hasFragment(hash)) this.onServer.add(hash);
      else missing.push(hash);
    }
    try {
      for (const [k, hash] of missing.entries()) {
        const file = await this.d.store.file(hash);
        if (!file) throw new Error(`the bytes of fragment ${hash.slice(0, 12)}… are not on this device`);
        this.progress = `Uploading fragment ${k + 1} of ${missing.length} (${megabytes(file.size)})…`;
        this.emit();
        await this.d.server.uploadFragment(file);
        this.onServer.add(hash);
      }
    } finally {
      if (this.progress) {
        this.progress = null;
        this.emit();
      }
    }
  }

  /** Sends pending changes (single flight: a call during a sync runs it once more after). */
  sync(): Promise<void> {
    if (this.syncing) {
      this.syncAgain = true;
      return this.syncing;
    }
    this.syncing = (async () => {
      try {
        do {
          this.syncAgain = false;
          await this.syncOnce();
        } while (this.syncAgain);
      } finally {
        this.syncing = null;
        this.emit();
      }
    })();
    return this.syncing;
  }

  private async syncOnce(): Promise<void> {
    const r = this.record;
    if (!r || this.mode !== 'edit' || !r.editKey || !r.dirty || r.conflict) return;
    const sent = r.doc;
    this.busy = true;
    this.emit();
    try {
      await this.uploadMissing(sent);
      const revision = await this.d.server.updateScene(r.id, r.editKey, r.base, sent);
      r.base = revision;
      if (r.doc === sent) r.dirty = false;
      r.updatedAt = Date.now();
      await this.d.store.putScene(r);
      this.error = null;
      this.reached(true);
      if (r.dirty) this.syncAgain = true;
    } catch (e) {
      if (e instanceof ConflictError) {
        this.reached(true);
        r.conflict = { revision: e.revision, doc: this.d.format.normalize(JSON.stringify(e.scene)), at: Date.now() };
        await this.d.store.putScene(r);
      } else if (e instanceof OfflineError) {
        this.reached(false);
      } else if (e instanceof ApiError && e.status === 403) {
        this.reached(true);
        this.error = 'The edit key of this link is not valid: changes cannot be saved. Save a copy to keep them.';
        r.editKey = null;
        this.mode = 'view';
        this.viewDraft = r.doc;
        await this.d.store.putScene(r);
      } else {
        this.reached(true);
        this.error = `The server refused the scene: ${message(e)}`;
      }
    } finally {
      this.busy = false;
    }
  }

  // --- Opening a link ---------------------------------------------------------------------------

  async open(link: SceneLink): Promise<void> {
    this.opening = true;
    this.mode = link.editKey ? 'edit' : 'view';
    this.emit();
    try {
      const local = await this.d.store.getScene(link.id);
      let fromServer: { revision: number; doc: string } | null = null;
      try {
        const s = await this.d.server.scene(link.id);
        fromServer = { revision: s.revision, doc: this.d.format.normalize(JSON.stringify(s.scene)) };
        this.reached(true);
      } catch (e) {
        if (!(e instanceof OfflineError)) throw e;
        this.online = false;
      }
      const keepLocal = !!local && local.dirty && this.mode === 'edit';
      let rec: LocalScene;
      if (keepLocal || (!fromServer && local)) {
        const l = local as LocalScene;
        rec = { ...l, editKey: link.editKey, dirty: l.dirty && this.mode === 'edit' };
      } else if (fromServer) {
        rec = { id: link.id, editKey: link.editKey, base: fromServer.revision, doc: fromServer.doc, dirty: false, conflict: local?.conflict ?? null, updatedAt: Date.now() };
      } else {
        throw new Error('This scene has not been opened on this device before, and the server cannot be reached.');
      }
      const doc = readDocument(this.d.format, rec.doc);
      const blobs = new Map<string, Uint8Array>();
      for (const hash of new Set(doc.fragments.map((f) => f.hash))) {
        let bytes = await this.d.store.getBlob(hash);
        if (!bytes) {
          bytes = await this.d.server.fragment(hash);
          await this.d.store.putBlob(hash, bytes);
        }
        this.onServer.add(hash);
        blobs.set(hash, bytes);
      }
      await this.d.store.putScene(rec);
      this.record = rec;
      this.restoring = true;
      try {
        await this.d.host.restore(doc, blobs);
      } finally {
        this.restoring = false;
      }
      this.error = null;
    } catch (e) {
      this.error = e instanceof OfflineError ? 'The scene could not be downloaded: the server cannot be reached.' : `The scene could not be opened: ${message(e)}`;
      if (!this.record) this.mode = 'local';
    } finally {
      this.opening = false;
      this.emit();
    }
    if (this.record?.dirty) void this.sync();
  }

  // --- User actions -----------------------------------------------------------------------------

  private async create(json: string): Promise<LocalScene> {
    await this.uploadMissing(json);
    const r = await this.d.server.createScene(json);
    const rec: LocalScene = { id: r.id, editKey: r.editKey, base: r.revision, doc: json, dirty: false, conflict: null, updatedAt: Date.now() };
    await this.d.store.putScene(rec);
    return rec;
  }

  private async act(what: string, fn: () => Promise<void>): Promise<void> {
    if (this.busy) return;
    this.busy = true;
    this.error = null;
    this.emit();
    try {
      await fn();
      this.reached(true);
    } catch (e) {
      if (e instanceof OfflineError) {
        this.online = false;
        this.error = `${what} needs the server, which cannot be reached now. Your work is kept in this page.`;
      } else {
        this.error = `${what} failed: ${message(e)}`;
      }
    } finally {
      this.busy = false;
      this.emit();
    }
  }

  /** Uploads what the server lacks and creates a scene from the current content (also "Save a copy"). */
  share(): Promise<void> {
    return this.act(this.mode === 'local' ? 'Sharing' : 'Saving a copy', async () => {
      await this.flushCapture();
      const json = await this.currentJson();
      if (!json) throw new Error('there is nothing to share yet');
      const rec = await this.create(json);
      this.record = rec;
      this.mode = 'edit';
      this.viewDraft = null;
      this.d.navigate(editPath(rec.id, rec.editKey as string));
    });
  }

  saveCopy(): Promise<void> {
    return this.share();
  }

  /** Captures now and sends pending changes. */
  async save(): Promise<void> {
    await this.flushCapture();
    if (this.mode === 'edit' && this.record && !this.record.dirty && !this.record.conflict) {
      this.emit();
      return;
    }
    await this.sync();
  }

  /** Resolves a conflict; the version not chosen is kept (server history or kept versions). */
  async resolve(choice: 'mine' | 'theirs' | 'copy'): Promise<void> {
    const r = this.record;
    if (!r?.conflict) return;
    const theirs = r.conflict;
    if (choice === 'mine') {
      // Theirs stays on the server as its revision; a copy stays here too.
      await this.d.store.keep({ sceneId: r.id, at: Date.now(), revision: theirs.revision, doc: theirs.doc, why: 'conflict: their version, followed by mine' });
      r.base = theirs.revision;
      r.conflict = null;
      r.dirty = true;
      await this.d.store.putScene(r);
      this.emit();
      await this.sync();
    } else if (choice === 'theirs') {
      await this.d.store.keep({ sceneId: r.id, at: Date.now(), revision: r.base, doc: r.doc, why: 'conflict: my version, replaced by theirs' });
      r.doc = theirs.doc;
      r.base = theirs.revision;
      r.dirty = false;
      r.conflict = null;
      await this.d.store.putScene(r);
      this.restoring = true;
      try {
        const doc = readDocument(this.d.format, theirs.doc);
        const blobs = new Map<string, Uint8Array>();
        for (const hash of new Set(doc.fragments.map((f) => f.hash))) {
          const bytes = (await this.d.store.getBlob(hash)) ?? (await this.d.server.fragment(hash));
          await this.d.store.putBlob(hash, bytes);
          blobs.set(hash, bytes);
        }
        await this.d.host.restore(doc, blobs);
      } catch (e) {
        this.error = `Their version could not be shown: ${message(e)}`;
      } finally {
        this.restoring = false;
        this.emit();
      }
    } else {
      await this.act('Saving my version as a copy', async () => {
        const mine = r.doc;
        await this.d.store.keep({ sceneId: r.id, at: Date.now(), revision: r.base, doc: mine, why: 'conflict: my version, saved as a copy' });
        const copy = await this.create(mine);
        // The original scene goes on with their version.
        r.doc = theirs.doc;
        r.base = theirs.revision;
        r.dirty = false;
        r.conflict = null;
        await this.d.store.putScene(r);
        this.record = copy;
        this.d.navigate(editPath(copy.id, copy.editKey as string));
      });
    }
  }
}
