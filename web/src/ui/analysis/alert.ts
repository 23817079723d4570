// The page's alert region (role="alert"): errors of import, analysis and queries.
import type { AnalysisStore } from '../../app/analysis/commands';
import { h } from '../dom';

export function mountAlert(el: HTMLElement, store: AnalysisStore): () => void {
  const paint = () => {
    const n = store.getState().notice;
    el.replaceChildren();
    el.dataset.kind = n?.kind ?? '';
    if (!n) return;
    const close = h('button', { type: 'button', 'aria-label': 'Dismiss' }, 'Dismiss');
    close.addEventListener('click', () => store.dispatch({ type: 'notice/dismiss' }));
    el.append(h('span', {}, n.message), close);
  };
  paint();
  return store.subscribe((s, prev) => {
    if (s.notice !== prev.notice) paint();
  });
}
