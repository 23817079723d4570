// The sharing panel: the Share button, the two links as text, the sync status, "Save",
// "Save a copy" on a view link, and the conflict choices. It only draws the session's status
// and calls the session; all decisions are in session.ts.
import type { ShareSession, ShareStatus } from './session';
import './share.css';

function el<K extends keyof HTMLElementTagNameMap>(tag: K, props: Partial<HTMLElementTagNameMap[K]> = {}, ...children: (Node | string)[]): HTMLElementTagNameMap[K] {
  const e = Object.assign(document.createElement(tag), props);
  e.append(...children);
  return e;
}

export function mountSharePanel(parent: HTMLElement, session: ShareSession): HTMLElement {
  const status = el('p', { id: 'share-status', className: 'share-status' });
  status.setAttribute('role', 'status');
  const error = el('p', { id: 'share-error', className: 'share-error', hidden: true });
  const viewA = el('a', { id: 'share-view-link' });
  const editA = el('a', { id: 'share-edit-link' });
  const viewRow = el('p', { className: 'share-link', hidden: true }, 'View link: ', viewA);
  const editRow = el('p', { className: 'share-link', hidden: true }, 'Edit link: ', editA);
  const share = el('button', { type: 'button', textContent: 'Share' });
  const save = el('button', { type: 'button', textContent: 'Save' });
  const copy = el('button', { type: 'button', textContent: 'Save a copy' });
  const mine = el('button', { type: 'button', textContent: 'Keep mine' });
  const theirs = el('button', { type: 'button', textContent: 'Use theirs' });
  const both = el('button', { type: 'button', textContent: 'Save mine as a copy' });
  const conflict = el('div', { id: 'share-conflict', className: 'share-conflict', hidden: true }, mine, theirs, both);
  const buttons = el('div', { className: 'share-buttons' }, share, save, copy);
  const section = el('section', { id: 'share', className: 'share' }, el('h2', { textContent: 'Sharing' }), status, error, viewRow, editRow, buttons, conflict);
  section.setAttribute('aria-label', 'Sharing');

  share.addEventListener('click', () => void session.share());
  copy.addEventListener('click', () => void session.saveCopy());
  save.addEventListener('click', () => void session.save());
  mine.addEventListener('click', () => void session.resolve('mine'));
  theirs.addEventListener('click', () => void session.resolve('theirs'));
  both.addEventListener('click', () => void session.resolve('copy'));

  function paint(s: ShareStatus): void {
    section.dataset.state = s.state;
    section.dataset.mode = s.mode;
    section.dataset.revision = s.revision === null ? '' : String(s.revision);
    section.dataset.pending = String(s.pending);
    status.textContent = s.message;
    error.hidden = !s.error;
    error.textContent = s.error ?? '';
    viewRow.hidden = !s.viewLink;
    viewA.textContent = s.viewLink ?? '';
    viewA.href = s.viewLink ?? '';
    editRow.hidden = !s.editLink;
    editA.textContent = s.editLink ?? '';
    editA.href = s.editLink ?? '';
    share.hidden = s.mode !== 'local';
    save.hidden = s.mode !== 'edit';
    copy.hidden = s.mode !== 'view';
    conflict.hidden = !s.conflict;
    for (const b of [share, save, copy, mine, theirs, both]) b.disabled = s.busy || s.state === 'opening';
  }
  session.subscribe(paint);
  paint(session.status());
  parent.append(section);
  return section;
}
