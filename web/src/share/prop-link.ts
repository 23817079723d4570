// The WebSocket link of the tangible mode's prop to the server's relay (`/api/prop/{session}`,
// server/src/prop.rs): the tablet page and each phone page hold one. It reconnects after a
// drop, and it keeps an estimate of the offset from this device's clock to the server's (the
// ping with the smallest round trip of the last ones, NTP's idea), so that a phone's event
// time and the tablet's frame time are on one clock: the prop's latency is measured across
// devices.

/** What the relay says of the session (its `welcome` and `peers` messages). */
export interface PropLinkStatus {
  connected: boolean;
  /** This member's number and, for a phone, its hand (0: drives B, 1: drives A). */
  id: number | null;
  hand: number | null;
  phones: number;
  tablets: number;
  error: string | null;
}

/** A relayed message: what a member sent, stamped by the relay with `from`, `role` and `hand`. */
export interface PropMessage {
  type: string;
  from?: number;
  role?: 'tablet' | 'phone';
  hand?: number;
  [key: string]: unknown;
}

export interface PropLink {
  readonly status: PropLinkStatus;
  /** Sends when connected; false when the message could not go (not connected). */
  send(message: { type: string; [key: string]: unknown }): boolean;
  /** The server's clock now (ms since the UNIX epoch), from the estimated offset. */
  serverNow(): number;
  close(): void;
}

/** Pings at the start (to estimate the offset quickly), then one every PING_MS. */
const FIRST_PINGS = 5;
const PING_MS = 5000;
const KEEP_SAMPLES = 8;

function localNow(): number {
  return performance.timeOrigin + performance.now();
}

/** The relay's URL for `session` on this page's server (ws: or wss: like the page). */
export function propUrl(session: string, role: 'tablet' | 'phone', origin: string = location.origin): string {
  return `${origin.replace(/^http/, 'ws')}/api/prop/${encodeURIComponent(session)}?role=${role}`;
}

export function openPropLink(url: string, onMessage: (m: PropMessage) => void, onStatus: (s: PropLinkStatus) => void = () => undefined): PropLink {
  const status: PropLinkStatus = { connected: false, id: null, hand: null, phones: 0, tablets: 0, error: null };
  const samples: { rtt: number; offset: number }[] = [];
  let offset = 0;
  let socket: WebSocket | null = null;
  let closed = false;
  let retry = 500;
  let timers: ReturnType<typeof setTimeout>[] = [];
  const changed = () => onStatus({ ...status });

  function ping(ws: WebSocket): void {
    if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ type: 'ping', t: localNow() }));
  }

  function connect(): void {
    const ws = new WebSocket(url);
    socket = ws;
    ws.onopen = () => {
      retry = 500;
      status.connected = true;
      status.error = null;
      changed();
      for (let k = 0; k < FIRST_PINGS; k++) timers.push(setTimeout(() => ping(ws), 150 * k));
      const every = setInterval(() => (ws.readyState === WebSocket.OPEN ? ping(ws) : clearInterval(every)), PING_MS);
    };
    ws.onmessage = (e) => {
      let m: PropMessage;
      try {
        m = JSON.parse(String(e.data)) as PropMessage;
      } catch {
        return;
      }
      if (m.type === 'pong' && typeof m.t === 'number' && typeof m.server === 'number') {
        const now = localNow();
        samples.push({ rtt: now - m.t, offset: m.server - (m.t + now) / 2 });
        if (samples.length > KEEP_SAMPLES) samples.shift();
        offset = samples.reduce((best, s) => (s.rtt < best.rtt ? s : best)).offset;
        return;
      }
      if (m.type === 'welcome') {
        status.id = typeof m.id === 'number' ? m.id : null;
        status.hand = typeof m.hand === 'number' ? m.hand : null;
        changed();
        return;
      }
      if (m.type === 'peers') {
        status.phones = Number(m.phones) || 0;
        status.tablets = Number(m.tablets) || 0;
        changed();
        return;
      }
      onMessage(m);
    };
    let opened = false;
    ws.addEventListener('open', () => {
      opened = true;
    });
    ws.onclose = (e) => {
      status.connected = false;
      // 1008: the relay refused what this page sent; never opened: the relay refused the join
      // (a session with two phones already) or the server is out of reach; else a drop
      status.error =
        e.code === 1008 ? `refused: ${e.reason}` : closed ? null : opened ? 'connection lost, reconnecting…' : 'cannot join the session (it may have two phones already, or the server is out of reach); trying again…';
      changed();
      if (closed || e.code === 1008) return;
      timers.push(setTimeout(connect, retry));
      retry = Math.min(10_000, retry * 2);
    };
  }
  connect();

  return {
    get status() {
      return { ...status };
    },
    send(message) {
      if (socket?.readyState !== WebSocket.OPEN) return false;
      socket.send(JSON.stringify(message));
      return true;
    },
    serverNow: () => localNow() + offset,
    close() {
      closed = true;
      for (const t of timers) clearTimeout(t);
      timers = [];
      socket?.close();
    },
  };
}
