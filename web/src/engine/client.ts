// The main-thread side of the engine: starts the worker and turns requests into promises.
import { transferables, type EngineReply, type EngineRequest } from './protocol';

type Pending = { resolve: (r: EngineReply) => void; reject: (e: Error) => void };

/** Distributes `Omit` over a union (keeps each variant's own fields). */
type WithoutId<T> = T extends unknown ? Omit<T, 'id'> : never;

export interface Engine {
  /** Resolves with the wasm version once the worker has loaded it; rejects if it failed. */
  readonly ready: Promise<string>;
  version(): Promise<string>;
  /** Flat descriptor values (layout decided by gls-wasm). The input buffers are transferred. */
  analyze(positions: Float64Array, normals: Float64Array, dim: 2 | 3, scales: Float64Array): Promise<Float64Array>;
  terminate(): void;
}

export function startEngine(): Engine {
  const worker = new Worker(new URL('./worker.ts', import.meta.url), { type: 'module', name: 'pharos-engine' });
  const pending = new Map<number, Pending>();
  let nextId = 1;
  let settle!: { resolve: (v: string) => void; reject: (e: Error) => void };
  const ready = new Promise<string>((resolve, reject) => (settle = { resolve, reject }));

  worker.onmessage = (ev: MessageEvent<EngineReply>) => {
    const reply = ev.data;
    if (reply.type === 'ready') return settle.resolve(reply.version);
    if (reply.type === 'failed') return settle.reject(new Error(reply.error));
    const p = pending.get(reply.id);
    if (!p) return;
    pending.delete(reply.id);
    if (reply.type === 'error') p.reject(new Error(reply.error));
    else p.resolve(reply);
  };
  worker.onerror = (ev: ErrorEvent) => {
    const err = new Error(`engine worker: ${ev.message || 'failed to load'}`);
    settle.reject(err);
    for (const p of pending.values()) p.reject(err);
    pending.clear();
  };

  function call(req: WithoutId<EngineRequest>): Promise<EngineReply> {
    const msg = { ...req, id: nextId++ } as EngineRequest;
    return new Promise((resolve, reject) => {
      pending.set(msg.id, { resolve, reject });
      worker.postMessage(msg, transferables(msg));
    });
  }

  return {
    ready,
    async version() {
      const r = await call({ type: 'version' });
      if (r.type !== 'version') throw new Error(`unexpected reply ${r.type}`);
      return r.version;
    },
    async analyze(positions, normals, dim, scales) {
      const r = await call({ type: 'analyze', positions, normals, dim, scales });
      if (r.type !== 'analyze') throw new Error(`unexpected reply ${r.type}`);
      return r.values;
    },
    terminate: () => worker.terminate(),
  };
}
