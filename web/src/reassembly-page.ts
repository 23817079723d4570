// The reassembly page's bootstrap (/): the page chrome (title, the link to the analysis view),
// the workflow (reassembly-main.ts) in <main>, and `window.pharos`.
//   ?points=N   points per demo fragment (default 60 000, `pharos demo reassembly`'s count)
//   ?workers=N  workers generating the demo (default: the cores, at most 3)
import { startReassemblyPage, DEMO_POINTS } from './reassembly-main';
import type { PharosTestApi } from './test-api';

function intParam(q: URLSearchParams, name: string, lo: number, hi: number): number | undefined {
  const v = Number(q.get(name) ?? NaN);
  return Number.isFinite(v) && (q.get(name) ?? '').trim() !== '' ? Math.min(hi, Math.max(lo, Math.round(v))) : undefined;
}

const q = new URLSearchParams(location.search);
document.body.classList.add('page-reassemble');
document.title = 'Pharos · reassembly';
const subtitle = document.getElementById('subtitle');
if (subtitle) subtitle.textContent = 'Reassembly of the demo statue';
const main = document.querySelector('main') ?? document.body;
const page = startReassemblyPage(main, { points: intParam(q, 'points', 100, 1_000_000) ?? DEMO_POINTS, workers: intParam(q, 'workers', 1, 8) });

const status = document.getElementById('engine-status');
function paintStatus(): void {
  if (!status) return;
  const e = page.state().engine;
  status.dataset.status = e.status;
  status.textContent = e.status === 'ready' ? `engine ${e.version}` : e.status === 'error' ? `engine error: ${e.error}` : 'engine: starting';
}
paintStatus();
void page.ready().then(paintStatus, paintStatus);

const api: PharosTestApi = {
  ready: () => page.ready(),
  state: () => page.state(),
  screenPosition: (view, fragmentId, pointIndex) => (view === 'analysis' ? null : page.screenPosition(view, fragmentId, pointIndex)),
};
window.pharos = api;
