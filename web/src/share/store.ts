// What the browser keeps for offline use, in IndexedDB: fragment blobs by hash, the local
// working copy of each scene opened here (with its sync state), and every version set aside
// while resolving a conflict (never deleted by the app). `persist()` asks the browser not to
// evict it under storage pressure.
//
// Fragment bytes are kept as Blobs (IndexedDB writes a Blob's bytes to disk without bringing
// them into the page): `file` gives the Blob (an upload sends it as it is), `getBlob` reads it
// into memory (a fragment about to be parsed). Records written as ArrayBuffers still read.

export interface LocalScene {
  /** The server's scene id. */
  id: string;
  /** The edit key when this device may write (edit link), else null. */
  editKey: string | null;
  /** The server revision `doc` is based on. */
  base: number;
  /** The working copy: normalised scene JSON. */
  doc: string;
  /** True while `doc` has changes the server does not have yet (the sync queue). */
  dirty: boolean;
  /** The server's version that refused our edit (409), kept until the user decides. */
  conflict: { revision: number; doc: string; at: number } | null;
  updatedAt: number;
}

export interface KeptVersion {
  sceneId: string;
  at: number;
  /** The revision it was based on. */
  revision: number | null;
  doc: string;
  why: string;
}

export interface OfflineStore {
  getBlob(hash: string): Promise<Uint8Array | null>;
  /** A fragment's bytes as a Blob, not read into the page. */
  file(hash: string): Promise<Blob | null>;
  putBlob(hash: string, bytes: Uint8Array | Blob): Promise<void>;
  getScene(id: string): Promise<LocalScene | null>;
  putScene(scene: LocalScene): Promise<void>;
  deleteScene(id: string): Promise<void>;
  keep(version: KeptVersion): Promise<void>;
  kept(sceneId: string): Promise<KeptVersion[]>;
}

/** Asks the browser to keep this origin's storage (false when refused or unsupported). */
export async function requestPersistence(): Promise<boolean> {
  try {
    if (typeof navigator === 'undefined' || !navigator.storage?.persist) return false;
    if (await navigator.storage.persisted()) return true;
    return await navigator.storage.persist();
  } catch {
    return false;
  }
}

/** In memory: tests, and browsers without IndexedDB (private modes). */
export function memoryStore(): OfflineStore {
  const blobs = new Map<string, Blob>();
  const scenes = new Map<string, LocalScene>();
  const kept: KeptVersion[] = [];
  return {
    getBlob: async (h) => {
      const b = blobs.get(h);
      return b ? new Uint8Array(await b.arrayBuffer()) : null;
    },
    file: async (h) => blobs.get(h) ?? null,
    putBlob: async (h, b) => void blobs.set(h, asBlob(b)),
    getScene: async (id) => (scenes.has(id) ? structuredClone(scenes.get(id) as LocalScene) : null),
    putScene: async (s) => void scenes.set(s.id, structuredClone(s)),
    deleteScene: async (id) => void scenes.delete(id),
    keep: async (v) => void kept.push(structuredClone(v)),
    kept: async (id) => kept.filter((k) => k.sceneId === id).map((k) => structuredClone(k)),
  };
}

function asBlob(b: Uint8Array | Blob): Blob {
  return b instanceof Blob ? b : new Blob([b as Uint8Array<ArrayBuffer>], { type: 'application/octet-stream' });
}

function promised<T>(req: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error('IndexedDB request failed'));
  });
}

function done(tx: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    tx.oncomplete = () => resolve();
    tx.onerror = () => reject(tx.error ?? new Error('IndexedDB transaction failed'));
    tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
  });
}

export async function openIndexedDbStore(name = 'pharos-share'): Promise<OfflineStore> {
  const open = indexedDB.open(name, 1);
  open.onupgradeneeded = () => {
    const db = open.result;
    db.createObjectStore('blobs');
    db.createObjectStore('scenes', { keyPath: 'id' });
    db.createObjectStore('kept', { autoIncrement: true }).createIndex('sceneId', 'sceneId');
  };
  const db = await promised(open);
  async function put(store: string, value: unknown, key?: IDBValidKey): Promise<void> {
    const tx = db.transaction(store, 'readwrite');
    tx.objectStore(store).put(value, key);
    await done(tx);
  }
  return {
    async getBlob(hash) {
      const v = (await promised(db.transaction('blobs').objectStore('blobs').get(hash))) as ArrayBuffer | Blob | undefined;
      return v ? new Uint8Array(v instanceof Blob ? await v.arrayBuffer() : v) : null;
    },
    async file(hash) {
      const v = (await promised(db.transaction('blobs').objectStore('blobs').get(hash))) as ArrayBuffer | Blob | undefined;
      return v ? asBlob(v instanceof Blob ? v : new Uint8Array(v)) : null;
    },
    putBlob: (hash, bytes) => put('blobs', asBlob(bytes), hash),
    async getScene(id) {
      return ((await promised(db.transaction('scenes').objectStore('scenes').get(id))) as LocalScene | undefined) ?? null;
    },
    putScene: (s) => put('scenes', s),
    async deleteScene(id) {
      const tx = db.transaction('scenes', 'readwrite');
      tx.objectStore('scenes').delete(id);
      await done(tx);
    },
    keep: (v) => put('kept', v),
    async kept(sceneId) {
      return (await promised(db.transaction('kept').objectStore('kept').index('sceneId').getAll(sceneId))) as KeptVersion[];
    },
  };
}
