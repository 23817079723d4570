// The tablet's side of the phone prop (tangible mode): "Pair a phone" opens a session on the
// server's relay (a short code; the panel shows it, the phone page's address and its QR code)
// and joins it as the tablet. Each reading a phone sends with its clutch engaged turns B (the
// first phone) or A (the second) by the turn since its previous reading, mapped into the result
// pane's view (app/orientation.ts); Direct turns on at the first one; a reading with the clutch
// released (the phone's screen held) lets go of the fragment (the snap is accepted) and the
// next engaged reading is a new start. The latency from a reading (the phone's time,
// on the server's clock) to the result pane's frame that drew it (the tablet's time, on the
// server's clock) is measured per reading.
import type { ReassemblyStore } from '../app/reassembly/commands';
import { viewRadius } from '../app/reassembly/camera';
import { frameCentre, handCentre } from '../app/reassembly/direct';
import { viewBasis } from '../app/reassembly/hand-motion';
import { turnInView, type Quaternion } from '../app/orientation';
import { quantile } from '../app/quantile';
import { openPropLink, propUrl, type PropLink, type PropMessage } from '../share/prop-link';
import { createPropPanel } from '../ui/reassembly/prop-panel';

export interface PropState {
  session: string | null;
  phones: number;
  latencyMs: { p50: number | null; p95: number | null };
  /** Medians of the parts: from the reading to its arrival on the tablet (the phone, the
   * relay, the network), and from its arrival to the drawn frame. */
  parts: { relayMs: number | null; drawMs: number | null };
  /** Readings applied, and latency samples kept. */
  readings: number;
  samples: number;
}

export interface PropHost {
  /** "Pair a phone": opens (or shows again) the session and its panel. */
  pair(): void;
  state(): PropState;
  /** The result pane drew Direct's hand pose `seq` (views.onHandDrawn). */
  drawn(seq: number): void;
}

const SAMPLES = 500;
/** Letters and digits that read unambiguously aloud and on a small screen. */
const CODE_CHARS = 'abcdefghjkmnpqrstuvwxyz23456789';

function newCode(): string {
  const r = new Uint32Array(6);
  crypto.getRandomValues(r);
  return Array.from(r, (v) => CODE_CHARS[v % CODE_CHARS.length]).join('');
}

export function createPropHost(store: ReassemblyStore, parent: HTMLElement): PropHost {
  let session: string | null = null;
  let link: PropLink | null = null;
  let phones = 0;
  let readings = 0;
  const latencies: number[] = [];
  /** The previous reading of each hand while its phone is held. */
  const previous = new Map<number, Quaternion>();
  /** Readings applied but not drawn yet: the hand pose number they made, and their time. */
  const pending: { seq: number; at: number; arrived: number }[] = [];
  const relayMs: number[] = [];
  const drawMs: number[] = [];
  const panel = createPropPanel(parent);

  function onMessage(m: PropMessage): void {
    if (m.type !== 'orientation' || m.role !== 'phone') return;
    const hand = m.hand === 1 ? 1 : 0;
    const q = m.q as Quaternion;
    if (!Array.isArray(q) || q.length !== 4 || !q.every(Number.isFinite)) return;
    if (m.clutch !== true) {
      if (previous.delete(hand)) store.dispatch({ type: 'direct/release' });
      return;
    }
    if (!store.getState().direct.on) store.dispatch({ type: 'direct/toggle', on: true });
    const from = previous.get(hand);
    previous.set(hand, q);
    if (!from) return;
    const s = store.getState();
    const centre = hand === 0 ? handCentre(s) : frameCentre(s);
    if (!centre) return;
    const before = s.direct.seq;
    store.dispatch({ type: 'direct/move', world: turnInView(from, q, viewBasis(s.cameras.result, viewRadius(s, 'result')), centre), hand });
    const after = store.getState().direct.seq;
    if (after === before) return;
    readings++;
    if (typeof m.at === 'number' && link) pending.push({ seq: after, at: m.at, arrived: link.serverNow() });
  }

  function paint(): void {
    const p = state();
    panel.show(session, session ? `${location.origin}/prop/${session}` : null, p.phones, p.latencyMs, link?.status.connected ?? false);
  }

  function state(): PropState {
    const p50 = quantile(latencies, 0.5);
    const p95 = quantile(latencies, 0.95);
    const finite = (v: number) => (Number.isFinite(v) ? v : null);
    return {
      session,
      phones,
      latencyMs: { p50: finite(p50), p95: finite(p95) },
      parts: { relayMs: finite(quantile(relayMs, 0.5)), drawMs: finite(quantile(drawMs, 0.5)) },
      readings,
      samples: latencies.length,
    };
  }

  return {
    pair() {
      if (session === null) {
        session = newCode();
        link = openPropLink(propUrl(session, 'tablet'), onMessage, (s) => {
          phones = s.phones;
          paint();
        });
      }
      panel.open();
      paint();
    },
    state,
    drawn(seq) {
      if (!link || pending.length === 0) return;
      const now = link.serverNow();
      const keep = (list: number[], v: number) => {
        list.push(v);
        if (list.length > SAMPLES) list.shift();
      };
      while (pending.length > 0 && pending[0].seq <= seq) {
        const r = pending.shift() as (typeof pending)[number];
        keep(latencies, now - r.at);
        keep(relayMs, r.arrived - r.at);
        keep(drawMs, now - r.arrived);
      }
      if (panel.isOpen()) paint();
    },
  };
}
