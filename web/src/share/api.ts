// The client of the server's API (README "API"). Failures are typed: `OfflineError` when the
// server could not be reached (no network, server down, timeout), `ConflictError` for a 409
// (it carries the server's current revision and scene), `ApiError` for any other refusal.

export class OfflineError extends Error {
  constructor(message = 'the server cannot be reached') {
    super(message);
    this.name = 'OfflineError';
  }
}

export class ApiError extends Error {
  constructor(
    readonly status: number,
    message: string,
    readonly body: Record<string, unknown> = {},
  ) {
    super(message);
    this.name = 'ApiError';
  }
}

export class ConflictError extends ApiError {
  constructor(
    readonly revision: number,
    readonly scene: unknown,
    message: string,
  ) {
    super(409, message);
    this.name = 'ConflictError';
  }
}

export interface StoredScene {
  id: string;
  revision: number;
  scene: unknown;
}

export interface ShareServer {
  hasFragment(hash: string): Promise<boolean>;
  /** Sends a fragment's bytes; a Blob goes as it is (fetch streams it from the blob store). */
  uploadFragment(bytes: Uint8Array | Blob): Promise<{ id: string; points: number }>;
  fragment(hash: string): Promise<Uint8Array>;
  createScene(json: string): Promise<{ id: string; editKey: string; revision: number }>;
  scene(id: string): Promise<StoredScene>;
  /** PUT with the edit key and the base revision; the new revision. */
  updateScene(id: string, editKey: string, base: number, json: string): Promise<number>;
}

type Fetch = (input: string, init?: RequestInit) => Promise<Response>;

export interface HttpOptions {
  /** Prefix of every path ('' for the page's own origin). */
  base?: string;
  fetch?: Fetch;
  /** Abort a request that takes longer (ms); uploads get 20× as long. */
  timeoutMs?: number;
}

export function httpServer(options: HttpOptions = {}): ShareServer {
  const base = options.base ?? '';
  const doFetch: Fetch = options.fetch ?? ((i, r) => fetch(i, r));
  const timeoutMs = options.timeoutMs ?? 10_000;

  async function call(path: string, init: RequestInit = {}, timeout = timeoutMs): Promise<Response> {
    const ctl = new AbortController();
    const timer = setTimeout(() => ctl.abort(), timeout);
    try {
      return await doFetch(base + path, { ...init, signal: ctl.signal, cache: 'no-store' });
    } catch (e) {
      throw new OfflineError(e instanceof Error && e.name === 'AbortError' ? 'the server did not answer in time' : 'the server cannot be reached');
    } finally {
      clearTimeout(timer);
    }
  }

  async function json(res: Response): Promise<Record<string, unknown>> {
    try {
      return (await res.json()) as Record<string, unknown>;
    } catch {
      // A proxy's or the browser's own error page: the server is not really there.
      throw new OfflineError(`the server answered ${res.status} without JSON`);
    }
  }

  async function fail(res: Response): Promise<never> {
    const body = await json(res);
    const message = typeof body.error === 'string' ? body.error : `HTTP ${res.status}`;
    if (res.status === 409) throw new ConflictError(Number(body.revision), body.scene, message);
    if (res.status >= 500) throw new OfflineError(`server error: ${message}`);
    throw new ApiError(res.status, message, body);
  }

  return {
    async hasFragment(hash) {
      const res = await call(`/api/fragments/${hash}`, { method: 'HEAD' });
      if (res.status === 200) return true;
      if (res.status === 404) return false;
      if (res.status >= 500) throw new OfflineError(`server error ${res.status}`);
      throw new ApiError(res.status, `HEAD fragment: HTTP ${res.status}`);
    },
    async uploadFragment(bytes) {
      const res = await call(
        '/api/fragments',
        { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: bytes as Uint8Array<ArrayBuffer> | Blob },
        timeoutMs * 20,
      );
      if (!res.ok) return fail(res);
      const b = await json(res);
      return { id: String(b.id), points: Number(b.points) };
    },
    async fragment(hash) {
      const res = await call(`/api/fragments/${hash}`, {}, timeoutMs * 20);
      if (!res.ok) return fail(res);
      return new Uint8Array(await res.arrayBuffer());
    },
    async createScene(body) {
      const res = await call('/api/scenes', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
      if (!res.ok) return fail(res);
      const b = await json(res);
      return { id: String(b.id), editKey: String(b.editKey), revision: Number(b.revision) };
    },
    async scene(id) {
      const res = await call(`/api/scenes/${encodeURIComponent(id)}`);
      if (!res.ok) return fail(res);
      const b = await json(res);
      return { id: String(b.id), revision: Number(b.revision), scene: b.scene };
    },
    async updateScene(id, editKey, baseRevision, body) {
      const res = await call(`/api/scenes/${encodeURIComponent(id)}`, {
        method: 'PUT',
        headers: { 'Content-Type': 'application/json', Authorization: `Bearer ${editKey}`, 'If-Match': `"${baseRevision}"` },
        body,
      });
      if (!res.ok) return fail(res);
      return Number((await json(res)).revision);
    },
  };
}
