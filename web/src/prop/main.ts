// The phone page of the tangible mode (`/prop/{session}`): the phone is the fragment in the
// user's hand. It reads the phone's orientation (DeviceOrientation, asking for permission where
// the browser requires it, as iOS does) and sends each reading to the tablet through the
// server's relay (share/prop-link.ts); the tablet turns B (the first phone) or A (the second)
// by the turn between readings. Touching and holding the screen is the clutch, as a hold on
// the tablet's pane margin: while held, turning the phone does nothing (the hand re-grips), and
// the press lets go of the fragment (the tablet accepts the snap, as when fingers leave its
// screen); lifting the finger engages again from the phone's orientation then.
//
// `window.pharosProp.state()`: {connected, sensor, hand, held, sent, session, error}. The
// sensor: 'waiting' (no reading yet), 'active', 'needs-permission' (no reading, and the browser
// asks for a permission: "Enable motion sensor"), 'denied' (permission refused), 'missing' (no
// sensor, or not a secure context: the page must be opened over https, `pharos serve --https`).
import { orientationQuaternion, type Quaternion } from '../app/orientation';
import { openPropLink, propUrl, type PropLinkStatus } from '../share/prop-link';
import './prop.css';

type Sensor = 'waiting' | 'active' | 'denied' | 'missing' | 'needs-permission';

export interface PropPageState {
  session: string;
  connected: boolean;
  sensor: Sensor;
  /** 0: this phone drives B, 1: A; null until the relay says. */
  hand: number | null;
  held: boolean;
  /** Messages that reached the relay (readings, and the clutch's). */
  sent: number;
  error: string | null;
}

declare global {
  interface Window {
    pharosProp: { state(): PropPageState };
  }
}

/** Without a first reading this long after listening, the phone has no orientation sensor. */
const NO_READING_MS = 3000;

const session = decodeURIComponent(location.pathname.split('/').filter(Boolean)[1] ?? '');
document.title = 'Pharos · phone prop';
document.body.className = 'page-prop';
document.body.replaceChildren();
const root = document.createElement('main');
root.className = 'prop';
const title = document.createElement('h1');
title.textContent = `Pharos prop · ${session || 'no session'}`;
const lines = document.createElement('p');
lines.className = 'prop-status';
lines.setAttribute('role', 'status');
const sensorLine = document.createElement('p');
sensorLine.className = 'prop-sensor';
sensorLine.setAttribute('role', 'alert');
const enable = document.createElement('button');
enable.type = 'button';
enable.textContent = 'Enable motion sensor';
enable.hidden = true;
const hold = document.createElement('div');
hold.className = 'prop-hold';
hold.setAttribute('role', 'button');
hold.setAttribute('aria-label', 'Hold to let go');
root.append(title, lines, sensorLine, enable, hold);
document.body.append(root);

const state: PropPageState = { session, connected: false, sensor: 'waiting', hand: null, held: false, sent: 0, error: null };
let last: Quaternion | null = null;
let seq = 0;

function paint(): void {
  const who = state.hand === null ? '' : state.hand === 0 ? ' · this phone turns B (the moved fragment)' : ' · this phone turns A';
  lines.textContent = `${state.connected ? 'connected to the tablet' : (state.error ?? 'connecting…')}${who}`;
  sensorLine.textContent =
    state.sensor === 'active'
      ? ''
      : state.sensor === 'waiting'
        ? 'waiting for the motion sensor…'
        : state.sensor === 'denied'
          ? 'The motion sensor was refused: allow motion and orientation access for this site, then reload.'
          : state.sensor === 'needs-permission'
            ? 'No orientation readings yet: tap “Enable motion sensor”.'
            : window.isSecureContext
            ? 'This device has no orientation sensor.'
            : 'The motion sensor needs a secure page: open this page over https (pharos serve --https).';
  sensorLine.hidden = state.sensor === 'active';
  // asking for a permission helps only while no reading said there is no sensor
  if (state.sensor === 'missing' || state.sensor === 'active') enable.hidden = true;
  hold.classList.toggle('held', state.held);
  hold.textContent = state.held ? 'Let go · turn the phone freely, lift to grip again' : 'Turn the phone: the fragment turns with it · hold here to let go';
}

const link = session
  ? openPropLink(
      propUrl(session, 'phone'),
      () => undefined,
      (s: PropLinkStatus) => {
        state.connected = s.connected;
        state.hand = s.hand;
        state.error = s.error;
        paint();
      },
    )
  : null;
if (!session) state.error = 'no session in the address (/prop/{session})';

function send(clutch: boolean): void {
  if (!link || last === null) return;
  if (link.send({ type: 'orientation', q: last, at: link.serverNow(), seq: ++seq, clutch })) state.sent++;
}

/** Every orientation reading, from the sensor or dispatched by a test, comes here. */
function onOrientation(e: DeviceOrientationEvent): void {
  const q = orientationQuaternion(e.alpha, e.beta, e.gamma);
  if (e.alpha === null && e.beta === null && e.gamma === null) {
    // Chromium on a machine without the sensor fires one reading of nulls
    if (state.sensor === 'waiting') state.sensor = 'missing';
    paint();
    return;
  }
  if (!q) return;
  last = q;
  if (state.sensor !== 'active') {
    state.sensor = 'active';
    paint();
  }
  if (!state.held) send(true);
}

/** Listens from the start (where no permission is needed, readings simply come); waits
 * NO_READING_MS for the first one before saying there is none. */
function waitForReadings(ifNone: Sensor): void {
  setTimeout(() => {
    if (state.sensor === 'waiting') {
      state.sensor = ifNone;
      paint();
    }
  }, NO_READING_MS);
}

type WithPermission = typeof DeviceOrientationEvent & { requestPermission?: () => Promise<'granted' | 'denied'> };
const Orientation = (window as { DeviceOrientationEvent?: WithPermission }).DeviceOrientationEvent;
if (!Orientation) state.sensor = 'missing';
else {
  window.addEventListener('deviceorientation', onOrientation);
  const ask = Orientation.requestPermission;
  if (typeof ask === 'function') {
    // iOS (and recent Chromium): only a user gesture may ask
    enable.hidden = false;
    waitForReadings('needs-permission');
    enable.addEventListener('click', () => {
      ask.call(Orientation).then(
        (answer) => {
          enable.hidden = true;
          if (answer !== 'granted') state.sensor = 'denied';
          else if (state.sensor !== 'active') {
            state.sensor = 'waiting';
            waitForReadings('missing');
          }
          paint();
        },
        () => {
          state.sensor = 'denied';
          paint();
        },
      );
    });
  } else waitForReadings('missing');
}

// the clutch: touching and holding the screen releases it
const press = (e: PointerEvent) => {
  e.preventDefault();
  hold.setPointerCapture?.(e.pointerId);
  if (state.held) return;
  state.held = true;
  send(false);
  paint();
};
const lift = () => {
  if (!state.held) return;
  state.held = false;
  send(true);
  paint();
};
hold.addEventListener('pointerdown', press);
hold.addEventListener('pointerup', lift);
hold.addEventListener('pointercancel', lift);
paint();

window.pharosProp = { state: () => ({ ...state }) };
