// The "Pair a phone" panel of the reassembly page: the session's short code, the phone page's
// address as a link and as a QR code (drawn by the server, GET /api/prop/{session}/qr.svg, so
// pairing works offline), the phones connected and the measured latency. Draws what it is
// given (reassembly/prop-host.ts decides).

export interface PropPanel {
  open(): void;
  isOpen(): boolean;
  show(session: string | null, url: string | null, phones: number, latency: { p50: number | null; p95: number | null }, connected: boolean): void;
}

export function createPropPanel(parent: HTMLElement): PropPanel {
  const section = document.createElement('section');
  section.className = 'prop-panel';
  section.setAttribute('aria-label', 'Phone prop');
  section.hidden = true;
  const heading = document.createElement('h2');
  heading.textContent = 'Phone as the fragment in your hand';
  const code = document.createElement('p');
  code.className = 'prop-code';
  const qr = document.createElement('img');
  qr.className = 'prop-qr';
  qr.alt = 'QR code of the phone page';
  qr.width = 160;
  qr.height = 160;
  const link = document.createElement('a');
  link.className = 'prop-link';
  link.target = '_blank';
  const hint = document.createElement('p');
  hint.className = 'prop-hint';
  const status = document.createElement('p');
  status.className = 'prop-phones';
  status.setAttribute('role', 'status');
  const close = document.createElement('button');
  close.type = 'button';
  close.textContent = 'Close';
  close.addEventListener('click', () => {
    section.hidden = true;
  });
  section.append(heading, code, qr, link, hint, status, close);
  parent.append(section);
  let shownUrl: string | null = null;

  return {
    open() {
      section.hidden = false;
    },
    isOpen: () => !section.hidden,
    show(session, url, phones, latency, connected) {
      code.textContent = session ? `Code ${session}` : '';
      if (url && url !== shownUrl && session) {
        shownUrl = url;
        qr.src = `/api/prop/${encodeURIComponent(session)}/qr.svg?url=${encodeURIComponent(url)}`;
        link.href = url;
        link.textContent = url;
        const local = /^(localhost|127\.|\[::1\])/.test(new URL(url).hostname);
        hint.textContent = `${local ? 'This page is open at a local address a phone cannot reach: open it at the laptop’s network address first. ' : ''}Open the address on the phone (or scan the code), then hold its screen and turn it: B turns with it; a second phone turns A. Lift the finger to let go.`;
      }
      const ms = (v: number | null) => (v === null ? '—' : `${v.toFixed(0)} ms`);
      status.textContent = `${connected ? 'relay connected' : 'connecting to the relay…'} · ${phones === 0 ? 'no phone yet' : phones === 1 ? '1 phone' : `${phones} phones`} · latency p50 ${ms(latency.p50)}, p95 ${ms(latency.p95)}`;
    },
  };
}
