// Messages between the main thread (client.ts) and the engine worker (worker.ts).
// Typed arrays cross as transferables: the sender gives up its buffer, nothing is copied.

export type EngineRequest =
  | { id: number; type: 'version' }
  | {
      id: number;
      type: 'analyze';
      /** Flat, `dim` values per point. */
      positions: Float64Array;
      normals: Float64Array;
      dim: 2 | 3;
      scales: Float64Array;
    };

export type EngineReply =
  | { type: 'ready'; version: string }
  | { type: 'failed'; error: string }
  | { id: number; type: 'version'; version: string }
  | { id: number; type: 'analyze'; values: Float64Array }
  | { id: number; type: 'error'; error: string };

/** The buffers of a message, to pass as the transfer list of `postMessage`. */
export function transferables(msg: EngineRequest | EngineReply): ArrayBuffer[] {
  const out: ArrayBuffer[] = [];
  for (const v of Object.values(msg)) {
    if (ArrayBuffer.isView(v) && v.buffer instanceof ArrayBuffer && !out.includes(v.buffer)) out.push(v.buffer);
  }
  return out;
}
