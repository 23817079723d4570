// The similarity query panel: the scale prior as a two-thumb range over the analysed scales, the
// threshold on D (log scale), how many points are highlighted and how long the query took.
import type { AnalysisStore } from '../../app/analysis/commands';
import { fmt, h } from '../dom';

/** The threshold slider runs over log10 D in [LOG_MIN, LOG_MAX]. */
const LOG_MIN = -6;
const LOG_MAX = 0.5;

export function mountQuery(el: HTMLElement, store: AnalysisStore): () => void {
  const title = h('h2', {}, 'Similar points');
  const clear = h('button', { type: 'button', 'aria-label': 'Clear the query' }, '×');
  clear.addEventListener('click', () => store.dispatch({ type: 'query/clear' }));
  title.append(clear);
  const lo = h('input', { type: 'range', id: 'prior-lo', min: 0, max: 0, step: 1, value: 0, 'aria-label': 'Smallest scale of the prior' });
  const hi = h('input', { type: 'range', id: 'prior-hi', min: 0, max: 0, step: 1, value: 0, 'aria-label': 'Largest scale of the prior' });
  const fill = h('div', { class: 'fill' });
  const range = h('div', { class: 'dual-range' }, h('div', { class: 'track' }), fill, lo, hi);
  const rangeLabel = h('span', { id: 'prior-label', class: 'numbers' });
  const thr = h('input', { type: 'range', id: 'threshold', min: LOG_MIN, max: LOG_MAX, step: 0.05, value: -3, 'aria-label': 'Threshold on D (log10)' });
  const thrLabel = h('span', { id: 'threshold-label', class: 'numbers' });
  const status = h('p', { id: 'query-status', class: 'numbers muted' });
  const who = h('p', { class: 'muted', id: 'query-point' });
  el.append(title, who, h('label', {}, 'Scale prior (box) ', rangeLabel), range, h('label', { for: 'threshold' }, 'Highlight D ≤ ', thrLabel), thr, status);

  const onRange = (moved: 'lo' | 'hi') => {
    let a = Number(lo.value);
    let b = Number(hi.value);
    if (a > b) {
      if (moved === 'lo') b = a;
      else a = b;
    }
    store.dispatch({ type: 'query/range', lo: a, hi: b });
  };
  lo.addEventListener('input', () => onRange('lo'));
  hi.addEventListener('input', () => onRange('hi'));
  thr.addEventListener('input', () => store.dispatch({ type: 'query/threshold', threshold: 10 ** Number(thr.value) }));

  const paint = () => {
    const s = store.getState();
    const q = s.query;
    el.hidden = q === null;
    if (!q) return;
    const scales = s.analysis.scales;
    const max = String(Math.max(0, scales.length - 1));
    lo.max = hi.max = max;
    lo.value = String(q.lo);
    hi.value = String(q.hi);
    const n = Math.max(1, scales.length - 1);
    fill.style.left = `${(100 * q.lo) / n}%`;
    fill.style.width = `${(100 * (q.hi - q.lo)) / n}%`;
    rangeLabel.textContent = `t ${fmt(scales[q.lo])} – ${fmt(scales[q.hi])} (${q.hi - q.lo + 1} scales)`;
    who.textContent = `From point #${q.index}: D = Σ d(t) h(t), h a box over the chosen scales.`;
    if (q.threshold > 0) thr.value = String(Math.min(LOG_MAX, Math.max(LOG_MIN, Math.log10(q.threshold))));
    thrLabel.textContent = `${fmt(q.threshold)}${q.autoThreshold ? ' (auto: the closest 5%)' : ''}`;
    const count = s.fragments.find((f) => f.id === q.fragmentId)?.count ?? 0;
    status.textContent =
      q.status === 'error'
        ? `Failed: ${q.error}`
        : q.highlighted === null
          ? 'Computing…'
          : `${q.highlighted.toLocaleString('en')} of ${count.toLocaleString('en')} points highlighted · D in ${fmt(q.computeMs, 2)} ms, shown ${fmt(q.latencyMs, 2)} ms after the change` +
            (q.status === 'running' ? ' · updating…' : '');
  };
  paint();
  return store.subscribe((s, prev) => {
    if (s.query !== prev.query || s.analysis.scales !== prev.analysis.scales) paint();
  });
}
