// An evaluation worker: holds its own gls-wasm Analyzer over the same cloud and scales, in the same
// mode (exact or level of detail: `Analyzer.with_mode`), as the engine worker, and evaluates the point ranges it is given (gls-wasm `evaluate_range`). The
// engine worker stores the rows; this worker keeps nothing else.
import { initSync, Analyzer } from '../pkg/gls_wasm.js';
import { transferables, type PoolReply, type PoolRequest } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
let analyzer: Analyzer | null = null;

function post(reply: PoolReply): void {
  scope.postMessage(reply, transferables(reply));
}

scope.onmessage = (ev: MessageEvent<PoolRequest>) => {
  const req = ev.data;
  try {
    if (req.type === 'init') {
      initSync({ module: req.module });
      analyzer = Analyzer.with_mode(req.positions, req.normals, req.scales, req.mode === 'lod');
      post({ type: 'ready' });
    } else {
      if (!analyzer) throw new Error('evaluation worker: not initialised');
      const rows = analyzer.evaluate_range(req.start, req.end);
      post({ type: 'rows', start: req.start, count: Math.max(0, Math.min(req.end, analyzer.len) - req.start), rows });
    }
  } catch (e) {
    post({ type: 'error', error: e instanceof Error ? e.message : String(e) });
  }
};
