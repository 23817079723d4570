// The progress bar of loading and analysis, with its cancel button.
import type { Actions } from '../../app/analysis/ports';
import type { AnalysisStore } from '../../app/analysis/commands';
import { byId } from '../dom';

const PHASES: Record<string, string> = {
  reading: 'Reading',
  parsing: 'Parsing',
  normals: 'Estimating normals (PCA + MST) for',
  generating: 'Generating',
};

export function mountProgress(store: AnalysisStore, actions: Actions): () => void {
  const box = byId('progress');
  const text = byId('progress-text');
  const bar = byId<HTMLProgressElement>('progress-bar');
  const cancel = byId<HTMLButtonElement>('cancel-analysis');
  cancel.addEventListener('click', () => actions.cancelAnalysis());
  const paint = () => {
    const s = store.getState();
    if (s.content.status === 'loading') {
      box.hidden = false;
      cancel.hidden = true;
      text.textContent = `${PHASES[s.content.phase ?? ''] ?? 'Loading'} ${s.content.name ?? ''}…`;
      bar.removeAttribute('value');
      return;
    }
    const a = s.analysis;
    if (a.status === 'running') {
      box.hidden = false;
      cancel.hidden = false;
      const pct = a.total > 0 ? Math.floor((100 * a.done) / a.total) : 0;
      text.textContent = `Analysing ${a.total.toLocaleString('en')} points × ${a.scales.length} scales: ${pct}%`;
      bar.max = Math.max(1, a.total);
      bar.value = a.done;
      return;
    }
    box.hidden = true;
  };
  paint();
  return store.subscribe((s, prev) => {
    if (s.content !== prev.content || s.analysis !== prev.analysis) paint();
  });
}
