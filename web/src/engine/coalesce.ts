// Request coalescing for the engine: at most one request in flight; a request submitted while
// one runs waits, and a newer one replaces it (the latest input wins, the replaced one is never
// sent), so the UI never queues behind old work. Each delivered answer carries the time of the
// earliest change it covers (a superseded change is covered by the request that replaced it),
// which is what a latency from change to result must count from.

export interface Delivery<Req, Res> {
  request: Req;
  /** The answer, or the error the run threw. */
  result?: Res;
  error?: Error;
  /** performance.now() of the earliest change this request covers. */
  changedAt: number;
}

export interface Coalescer<Req> {
  submit(request: Req, changedAt: number): void;
  /** A request is running. */
  readonly busy: boolean;
  /** Requests replaced before they were sent. */
  readonly superseded: number;
}

export function latestWins<Req, Res>(
  run: (request: Req) => Promise<Res>,
  deliver: (d: Delivery<Req, Res>) => void,
  onSuperseded: () => void = () => undefined,
): Coalescer<Req> {
  let busy = false;
  let pending: { request: Req; changedAt: number } | null = null;
  let superseded = 0;

  function start(request: Req, changedAt: number): void {
    busy = true;
    run(request).then(
      (result) => finish({ request, result, changedAt }),
      (e: unknown) => finish({ request, error: e instanceof Error ? e : new Error(String(e)), changedAt }),
    );
  }

  function finish(d: Delivery<Req, Res>): void {
    busy = false;
    try {
      deliver(d);
    } finally {
      if (pending) {
        const next = pending;
        pending = null;
        start(next.request, next.changedAt);
      }
    }
  }

  return {
    submit(request, changedAt) {
      if (!busy) return start(request, changedAt);
      if (pending) {
        superseded++;
        onSuperseded();
      }
      pending = { request, changedAt: pending ? Math.min(pending.changedAt, changedAt) : changedAt };
    },
    get busy() {
      return busy;
    },
    get superseded() {
      return superseded;
    },
  };
}
