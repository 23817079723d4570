// What is shown: the fragment's name, size, where its normals come from, and the analysis.
import type { Actions } from '../../app/analysis/ports';
import { backendLabel, currentFragment, modeLabel } from '../../app/analysis/state';
import type { AnalysisStore } from '../../app/analysis/commands';
import { fmt, h } from '../dom';

const NORMALS: Record<string, string> = {
  exact: 'exact normals (analytic)',
  file: 'normals from the file',
  estimated: 'normals estimated (PCA over 16 neighbours, MST orientation)',
};

export function mountInfo(el: HTMLElement, store: AnalysisStore, actions: Actions): () => void {
  const paint = () => {
    const s = store.getState();
    const f = currentFragment(s);
    el.replaceChildren();
    if (!f) {
      el.append(h('p', { class: 'muted' }, s.content.status === 'loading' ? 'Loading…' : 'Nothing loaded.'));
      return;
    }
    el.append(
      h('h2', {}, f.name),
      h('p', { class: 'numbers', id: 'fragment-summary' }, `${f.count.toLocaleString('en')} points · ${NORMALS[f.normals]}${f.hasColors ? ' · colours' : ''}`),
    );
    if (f.normals === 'estimated' && f.normalsNote) el.append(h('p', { class: 'muted' }, `(${f.normalsNote})`));
    const a = s.analysis;
    if (a.status === 'done' && a.fragmentId === f.id) {
      el.append(
        h(
          'p',
          { class: 'muted numbers', id: 'analysis-summary' },
          `Analysed ${a.scales.length} scales (t ${fmt(a.scales[0])} – ${fmt(a.scales[a.scales.length - 1])}) in ${((a.elapsedMs as number) / 1000).toFixed(1)} s`,
        ),
      );
    }
    // Where and how the descriptors are computed: shown from the moment the analysis has chosen.
    if (a.backend && a.fragmentId === f.id && a.status !== 'idle') {
      el.append(h('p', { class: 'muted', id: 'analysis-backend', 'data-backend': a.backend.kind, 'data-mode': a.mode }, backendLabel(a.backend, a.workers) + modeLabel(a.mode)));
      if (a.backend.fallback) el.append(h('p', { class: 'muted', id: 'analysis-fallback' }, `(${a.backend.fallback})`));
    }
    if (a.status === 'cancelled' || a.status === 'error') {
      const again = h('button', { type: 'button' }, 'Analyse again');
      again.addEventListener('click', () => actions.rerunAnalysis());
      el.append(h('p', { class: 'muted' }, a.status === 'cancelled' ? `Analysis cancelled at ${a.done.toLocaleString('en')} of ${a.total.toLocaleString('en')} points. ` : 'Analysis failed. '), again);
    }
  };
  paint();
  return store.subscribe((s, prev) => {
    if (s.fragments !== prev.fragments || s.analysis !== prev.analysis || s.content !== prev.content) paint();
  });
}
