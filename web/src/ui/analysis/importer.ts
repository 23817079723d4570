// Import: the file picker (a plain <input type="file">, visually hidden behind its label, so
// tests and assistive tools can use it) and drag-and-drop anywhere on the page.
import type { Actions } from '../../app/analysis/ports';
import { byId } from '../dom';

export function mountImport(actions: Actions): () => void {
  const input = byId<HTMLInputElement>('file-input');
  const hint = byId('drop-hint');
  const onChange = () => {
    const f = input.files?.[0];
    if (f) actions.importFile(f);
    input.value = '';
  };
  let depth = 0;
  const hasFiles = (e: DragEvent) => Array.from(e.dataTransfer?.types ?? []).includes('Files');
  const onEnter = (e: DragEvent) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    depth++;
    hint.hidden = false;
  };
  const onOver = (e: DragEvent) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  };
  const onLeave = () => {
    depth = Math.max(0, depth - 1);
    if (depth === 0) hint.hidden = true;
  };
  const onDrop = (e: DragEvent) => {
    e.preventDefault();
    depth = 0;
    hint.hidden = true;
    const f = e.dataTransfer?.files?.[0];
    if (f) actions.importFile(f);
  };
  input.addEventListener('change', onChange);
  window.addEventListener('dragenter', onEnter);
  window.addEventListener('dragover', onOver);
  window.addEventListener('dragleave', onLeave);
  window.addEventListener('drop', onDrop);
  return () => {
    input.removeEventListener('change', onChange);
    window.removeEventListener('dragenter', onEnter);
    window.removeEventListener('dragover', onOver);
    window.removeEventListener('dragleave', onLeave);
    window.removeEventListener('drop', onDrop);
  };
}
