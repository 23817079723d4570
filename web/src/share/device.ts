// The user's own session kept on the device: whenever the share session captures the content
// (its fragments' PLY bytes are then in the offline store, by hash), a document that holds
// fragments opened from files is kept as the device's working session (IndexedDB, the share
// layer's store), so a reload or a restart of the browser, offline too, finds the same
// fragments, poses, pairs and groups. The demo alone is not kept. A failure to store (a quota
// error) is reported and leaves the session kept before it untouched: fragment blobs are
// written first, the document only after them, in one put.
import { readDocument, type SceneDocument, type SceneFormat } from './document';
import type { OfflineStore } from './store';

/** The offline store's record of the device's own session. */
export const DEVICE_SESSION = 'device-session';

export interface DeviceStatus {
  /** off: nothing kept (the demo); saved: the session shown is kept; error: the last save failed. */
  state: 'off' | 'saved' | 'error';
  /** Saves done since the page opened. */
  saves: number;
  fragments: number;
  /** Groups in the kept document. */
  groups: number;
  error: string | null;
}

/** Whether a document is the user's own (it holds a fragment opened from a file). */
export function isOwnSession(doc: SceneDocument): boolean {
  const v = doc.view as Record<string, unknown> | undefined;
  const sources = v && typeof v.sources === 'object' && v.sources !== null ? (v.sources as Record<string, unknown>) : {};
  return doc.fragments.some((f) => sources[f.id] === 'file');
}

export class DeviceKeeper {
  private status: DeviceStatus = { state: 'off', saves: 0, fragments: 0, groups: 0, error: null };
  private last: string | null = null;
  private paused = false;

  constructor(
    private readonly store: OfflineStore,
    private readonly format: SceneFormat,
    private readonly report: (message: string) => void,
  ) {}

  current(): DeviceStatus {
    return { ...this.status };
  }

  /** The kept session and its fragments' bytes, or null when there is none (or it is unreadable). */
  async load(): Promise<{ doc: SceneDocument; blobs: Map<string, Uint8Array> } | null> {
    const rec = await this.store.getScene(DEVICE_SESSION).catch(() => null);
    if (!rec) return null;
    try {
      const doc = readDocument(this.format, rec.doc);
      const blobs = new Map<string, Uint8Array>();
      for (const f of doc.fragments) {
        const b = await this.store.getBlob(f.hash);
        if (!b) throw new Error(`fragment ${f.name || f.id} is missing from this device`);
        blobs.set(f.hash, b);
      }
      this.last = rec.doc;
      this.status = { state: 'saved', saves: 0, fragments: doc.fragments.length, groups: doc.groups.length, error: null };
      return { doc, blobs };
    } catch (e) {
      this.report(`Your fragments kept on this device could not be opened: ${e instanceof Error ? e.message : String(e)}`);
      return null;
    }
  }

  /** A captured document: kept when it is the user's own session. */
  async document(json: string): Promise<void> {
    if (this.paused || json === this.last) return;
    const doc = JSON.parse(json) as SceneDocument;
    if (!isOwnSession(doc)) return;
    try {
      await this.store.putScene({ id: DEVICE_SESSION, editKey: null, base: 0, doc: json, dirty: false, conflict: null, updatedAt: Date.now() });
      this.last = json;
      this.status = { state: 'saved', saves: this.status.saves + 1, fragments: doc.fragments.length, groups: doc.groups.length, error: null };
    } catch (e) {
      this.failed(`Could not keep the session on this device: ${e instanceof Error ? e.message : String(e)}`);
    }
  }

  failed(message: string): void {
    const quota = /quota/i.test(message) ? ' (the browser’s storage for this site is full: remove fragments or free space; what was kept before is unchanged)' : '';
    this.status = { ...this.status, state: 'error', error: message };
    this.report(`${message}${quota}`);
  }

  /** Forgets the kept session (the demo was brought back). */
  async forget(): Promise<void> {
    this.last = null;
    this.status = { state: 'off', saves: this.status.saves, fragments: 0, groups: 0, error: null };
    await this.store.deleteScene(DEVICE_SESSION).catch(() => undefined);
  }
}
