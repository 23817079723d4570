// The engine worker: the only place that loads the wasm package (gls-wasm, built into
// ./pkg by scripts/build.sh). Posts `ready` (or `failed`) once, then answers requests.
import init, * as wasm from './pkg/gls_wasm.js';
import wasmUrl from './pkg/gls_wasm_bg.wasm?url';
import { transferables, type EngineReply, type EngineRequest } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;

function post(reply: EngineReply): void {
  scope.postMessage(reply, transferables(reply));
}

function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

/** `analyze` exists once gls-wasm exports it (see crates/gls-wasm/src/lib.rs). */
type Analyze = (positions: Float64Array, normals: Float64Array, dim: number, scales: Float64Array) => Float64Array;

function handle(req: EngineRequest): EngineReply {
  switch (req.type) {
    case 'version':
      return { id: req.id, type: 'version', version: wasm.version() };
    case 'analyze': {
      const analyze = Reflect.get(wasm, 'analyze') as Analyze | undefined;
      if (typeof analyze !== 'function') return { id: req.id, type: 'error', error: 'analyze is not in gls-wasm yet' };
      return { id: req.id, type: 'analyze', values: analyze(req.positions, req.normals, req.dim, req.scales) };
    }
  }
}

const started = init({ module_or_path: wasmUrl }).then(
  () => {
    post({ type: 'ready', version: wasm.version() });
    return true;
  },
  (e: unknown) => {
    post({ type: 'failed', error: `wasm: ${message(e)}` });
    return false;
  },
);

scope.onmessage = async (ev: MessageEvent<EngineRequest>) => {
  const req = ev.data;
  if (!(await started)) {
    post({ id: req.id, type: 'error', error: 'engine failed to start' });
    return;
  }
  try {
    post(handle(req));
  } catch (e) {
    post({ id: req.id, type: 'error', error: message(e) });
  }
};
