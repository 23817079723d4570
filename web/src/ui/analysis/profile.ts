// The profile panel of the picked point: κ·t, τ/t, φ, v and μ(t) against log t (small multiples
// sharing the scale axis), its pertinent scales marked and listed with their μ; choosing one
// sets the scale slider and shows the fitted sphere there.
import type { AppState, PickedState } from '../../app/analysis/state';
import type { AnalysisStore } from '../../app/analysis/commands';
import { fmt, h } from '../dom';

const SVG = 'http://www.w3.org/2000/svg';
const W = 300;
const ROW = 44;
const LEFT = 44;
const RIGHT = 6;

function svg<K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string | number>, text?: string): SVGElementTagNameMap[K] {
  const el = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (text !== undefined) el.textContent = text;
  return el;
}

interface Curve {
  name: string;
  values: (number | null)[];
  color: string;
  /** Fixed y range, or null to fit the values. */
  range: [number, number] | null;
}

function curves(p: PickedState): Curve[] {
  const r = p.profile;
  const mul = (a: number | null, b: number) => (a === null ? null : a * b);
  return [
    { name: 'κ·t', values: r.map((x) => mul(x.kappa, x.t)), color: '#58a6ff', range: null },
    { name: 'τ/t', values: r.map((x) => mul(x.tau, 1 / x.t)), color: '#c9a0ff', range: null },
    { name: 'φ', values: r.map((x) => x.phi), color: '#7ee0c0', range: null },
    { name: 'v', values: r.map((x) => x.v), color: '#ffb454', range: null },
    { name: 'μ', values: p.mu, color: '#3ee86a', range: [0, 1] },
  ];
}

function plot(s: AppState, p: PickedState): SVGSVGElement {
  const scales = p.profile.map((r) => r.t);
  const cs = curves(p);
  const height = ROW * cs.length + 16;
  const root = svg('svg', { viewBox: `0 0 ${W} ${height}`, class: 'plot', id: 'profile-plot', role: 'img', 'aria-label': 'Profile of the picked point against log t' });
  const l0 = Math.log(scales[0]);
  const l1 = Math.log(scales[scales.length - 1]);
  const x = (t: number) => LEFT + ((Math.log(t) - l0) / Math.max(1e-12, l1 - l0)) * (W - LEFT - RIGHT);
  // Pertinent scales and the current scale, across every row.
  for (const ps of p.pertinent) {
    root.append(svg('line', { x1: x(ps.t), x2: x(ps.t), y1: 2, y2: height - 14, stroke: '#3ee86a', 'stroke-dasharray': '3 2', 'stroke-opacity': 0.4 + 0.6 * ps.mu }));
  }
  const cur = scales[s.view.scaleIndex];
  if (cur !== undefined) root.append(svg('line', { x1: x(cur), x2: x(cur), y1: 2, y2: height - 14, stroke: '#e8edf2', 'stroke-opacity': 0.5 }));
  cs.forEach((c, row) => {
    const top = row * ROW + 4;
    const bottom = top + ROW - 8;
    const finite = c.values.filter((v): v is number => v !== null && Number.isFinite(v));
    let [lo, hi] = c.range ?? [Math.min(...finite), Math.max(...finite)];
    if (!(hi > lo)) [lo, hi] = [lo - 0.5 * (Math.abs(lo) || 1), hi + 0.5 * (Math.abs(hi) || 1)];
    const y = (v: number) => bottom - ((v - lo) / (hi - lo)) * (bottom - top);
    root.append(
      svg('line', { x1: LEFT, x2: W - RIGHT, y1: bottom, y2: bottom, stroke: '#2f3d4c' }),
      svg('text', { x: 2, y: top + 10 }, c.name),
      svg('text', { x: 2, y: top + 20 }, finite.length ? fmt(hi, 2) : ''),
      svg('text', { x: 2, y: bottom }, finite.length ? fmt(lo, 2) : ''),
    );
    let d = '';
    c.values.forEach((v, k) => {
      if (v === null || !Number.isFinite(v)) return;
      d += `${d === '' || c.values[k - 1] === null ? 'M' : 'L'}${x(scales[k]).toFixed(1)},${y(v).toFixed(1)}`;
    });
    root.append(svg('path', { d, fill: 'none', stroke: c.color, 'stroke-width': 1.5, 'data-curve': c.name }));
  });
  root.append(
    svg('text', { x: LEFT, y: height - 3 }, `t ${fmt(scales[0])}`),
    svg('text', { x: W - RIGHT, y: height - 3, 'text-anchor': 'end' }, `${fmt(scales[scales.length - 1])} (log scale)`),
  );
  return root;
}

export function mountProfile(el: HTMLElement, store: AnalysisStore): () => void {
  const paint = () => {
    const s = store.getState();
    const p = s.picked;
    el.hidden = p === null;
    el.replaceChildren();
    if (!p) return;
    const close = h('button', { type: 'button', 'aria-label': 'Close the profile' }, '×');
    close.addEventListener('click', () => store.dispatch({ type: 'pick/clear' }));
    el.append(h('h2', {}, `Point #${p.index}`, close));
    if (p.status === 'loading') {
      el.append(h('p', { class: 'muted' }, 'Computing its profile…'));
      return;
    }
    if (p.status === 'error' || p.profile.length === 0) {
      el.append(h('p', { class: 'muted' }, 'No profile.'));
      return;
    }
    el.append(h('p', { class: 'numbers muted', id: 'profile-feature' }, `f_v = ${fmt(p.feature)} (∫ tanh v d ln t)`), plot(s, p));
    el.append(h('h2', {}, 'Pertinent scales'));
    if (p.pertinent.length === 0) {
      el.append(h('p', { class: 'muted', id: 'pertinent-none' }, 'None: no stable stretch of v ends inside the analysed range.'));
      return;
    }
    const list = h('ul', { class: 'pertinent', id: 'pertinent-list' });
    for (const ps of p.pertinent) {
      const b = h(
        'button',
        { type: 'button', 'data-scale-index': ps.scaleIndex, 'aria-pressed': s.view.showSphere && s.view.scaleIndex === ps.scaleIndex ? 'true' : 'false' },
        `t = ${fmt(ps.t)} · μ = ${fmt(ps.mu, 2)}`,
      );
      b.addEventListener('click', () => store.dispatch({ type: 'pick/choose-scale', scaleIndex: ps.scaleIndex }));
      list.append(h('li', {}, b));
    }
    el.append(list, h('p', { class: 'muted' }, 'The feature itself is about 0.6 t to t across.'));
  };
  paint();
  return store.subscribe((s, prev) => {
    if (s.picked !== prev.picked || (s.picked && s.view !== prev.view)) paint();
  });
}
