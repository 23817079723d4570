// The page of the reassembly workflow: the selection strip along the top (a rendered thumbnail
// per fragment with its name, point count and whether it is placed), the left manipulation
// pane, the result pane and the right manipulation pane, the toolbar (buttons with accessible
// names), the RMS gauge and the training panel. Builds the DOM and keeps it in step with the
// store; the input layer attaches the handlers. Each view's element carries `data-view`.
import { groupOf, membersOf } from '../../app/reassembly/doc';
import { canValidate } from '../../app/reassembly/result';
import { reassemblySnapshot } from '../../app/reassembly/snapshot';
import { CURVATURE_SCALE_MAX, CURVATURE_SCALE_MIN, type PaneView, type ReassemblyState, type Side } from '../../app/reassembly/state';

/** Steps of the curvature scale slider. */
export const SLIDER_STEPS = 40;

export function sliderToScale(v: number): number {
  return CURVATURE_SCALE_MIN * (CURVATURE_SCALE_MAX / CURVATURE_SCALE_MIN) ** (v / SLIDER_STEPS);
}

export function scaleToSlider(t: number): number {
  return Math.round((SLIDER_STEPS * Math.log(t / CURVATURE_SCALE_MIN)) / Math.log(CURVATURE_SCALE_MAX / CURVATURE_SCALE_MIN));
}
import type { ReassemblyStore } from '../../app/reassembly/commands';

export interface ReassemblyLayout {
  root: HTMLElement;
  strip: HTMLElement;
  panes: Record<PaneView, HTMLElement>;
  buttons: Record<ButtonName, HTMLButtonElement>;
  /** The curvature scale slider (0..SLIDER_STEPS, geometric between the app's bounds). */
  curvatureScale: HTMLInputElement;
  /** A short status next to the slider (e.g. while κ·t is computed). */
  setCurvatureStatus(text: string): void;
  /** The thumbnail button of a fragment (created as fragments load). */
  thumbnail(fragment: string): HTMLButtonElement | null;
  /** The 2D canvas a fragment's thumbnail is drawn into. */
  thumbnailCanvas(fragment: string): HTMLCanvasElement | null;
  /** Where the sharing panel goes (below the toolbar). */
  share: HTMLElement;
  /** Called with each new thumbnail button (for the input layer). */
  onThumbnail(listener: (fragment: string, button: HTMLButtonElement) => void): void;
  dispose(): void;
}

export type ButtonName = 'undo' | 'redo' | 'validate' | 'deletePair' | 'ungroup' | 'transparent' | 'training' | 'curvature' | 'clearSimilar' | 'export';

const BUTTONS: { name: ButtonName; label: string; title: string; toggle?: boolean }[] = [
  { name: 'undo', label: 'Undo', title: 'Undo the last action' },
  { name: 'redo', label: 'Redo', title: 'Redo' },
  { name: 'deletePair', label: 'Delete pair', title: 'Delete the selected pair (or long-press a marker)' },
  { name: 'validate', label: 'Validate', title: 'Accept the match: join B to A’s group' },
  { name: 'ungroup', label: 'Ungroup', title: 'Split the left pane’s group into its fragments' },
  { name: 'transparent', label: 'Semi-transparent', title: 'Show the result semi-transparent', toggle: true },
  { name: 'training', label: 'Training', title: 'Show the error against the reference assembly', toggle: true },
  { name: 'curvature', label: 'Curvature', title: 'Colour the fragments by curvature (GLS κ·t) at the chosen scale', toggle: true },
  { name: 'clearSimilar', label: 'Clear similar', title: 'Clear the points highlighted by the similarity query (long-press a fragment’s surface to run one)' },
  { name: 'export', label: 'Export', title: 'Download the assembly: a 4×4 matrix per fragment, a JSON, a merged PLY (one ZIP)' },
];

function el<K extends keyof HTMLElementTagNameMap>(tag: K, cls: string, attrs: Record<string, string> = {}): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

export function createReassemblyLayout(host: HTMLElement, store: ReassemblyStore): ReassemblyLayout {
  const root = el('section', 'reassembly', { 'aria-label': 'Reassembly' });
  const strip = el('div', 'strip', { 'data-view': 'selection', role: 'list', 'aria-label': 'Fragments' });
  const status = el('p', 'strip-status', { role: 'status' });
  strip.append(status);

  const panes = {} as Record<PaneView, HTMLElement>;
  const labels = {} as Record<PaneView, HTMLElement>;
  const paneRow = el('div', 'panes');
  for (const [view, title] of [
    ['left', 'A (fixed)'],
    ['result', 'Result'],
    ['right', 'B (moved onto A)'],
  ] as [PaneView, string][]) {
    const p = el('div', `pane pane-${view}`, { 'data-view': view, role: 'region', 'aria-label': `${view} pane` });
    const label = el('div', 'pane-label');
    label.textContent = title;
    p.append(label);
    labels[view] = label;
    panes[view] = p;
    paneRow.append(p);
  }
  const hint = {} as Record<Side, HTMLElement>;
  for (const side of ['left', 'right'] as Side[]) {
    hint[side] = el('div', 'pane-hint');
    panes[side].append(hint[side]);
  }

  // the RMS gauge (the thesis's graphical indicator) and the iteration count
  const gauge = el('div', 'gauge', { role: 'meter', 'aria-label': 'RMS error', 'aria-valuemin': '0', 'aria-valuemax': '1', 'aria-valuenow': '0' });
  const gaugeBar = el('div', 'gauge-bar');
  const gaugeFill = el('div', 'gauge-fill');
  gaugeBar.append(gaugeFill);
  const gaugeText = el('div', 'gauge-text');
  gauge.append(gaugeBar, gaugeText);
  panes.result.append(gauge);

  const toolbar = el('div', 'toolbar', { role: 'toolbar', 'aria-label': 'Reassembly controls' });
  const buttons = {} as Record<ButtonName, HTMLButtonElement>;
  for (const b of BUTTONS) {
    const button = el('button', `tool tool-${b.name}`, { type: 'button', title: b.title });
    button.textContent = b.label;
    if (b.toggle) button.setAttribute('aria-pressed', 'false');
    buttons[b.name] = button;
    toolbar.append(button);
  }
  const curvatureBox = el('label', 'curvature-scale');
  const curvatureScale = el('input', '', { type: 'range', min: '0', max: String(SLIDER_STEPS), step: '1', 'aria-label': 'Curvature scale' });
  const curvatureText = el('span', 'curvature-text');
  curvatureBox.append(curvatureScale, curvatureText);
  toolbar.insertBefore(curvatureBox, buttons.export);
  let curvatureStatus = '';
  const training = el('div', 'training-panel', { 'aria-live': 'polite', 'aria-label': 'Error against the reference' });

  const share = el('div', 'reassembly-share');
  root.append(strip, paneRow, toolbar, training, share);
  host.append(root);

  const thumbs = new Map<string, { item: HTMLElement; button: HTMLButtonElement; canvas: HTMLCanvasElement; info: HTMLElement; placed: HTMLElement }>();
  const thumbListeners: ((fragment: string, button: HTMLButtonElement) => void)[] = [];

  function ensureThumbs(s: ReassemblyState): void {
    for (const f of s.fragments) {
      if (thumbs.has(f.id)) continue;
      const item = el('div', 'thumb-item', { role: 'listitem' });
      const button = el('button', 'thumb', { type: 'button', 'data-fragment': f.id });
      const canvas = el('canvas', 'thumb-canvas', { width: '144', height: '96', 'aria-hidden': 'true' });
      const name = el('span', 'thumb-name');
      name.textContent = f.name;
      const info = el('span', 'thumb-info');
      const placed = el('span', 'thumb-placed');
      button.append(canvas, name, info, placed);
      const analyze = el('a', 'thumb-analyze', { href: `/analyze?fragment=${encodeURIComponent(f.id)}`, 'aria-label': `Analyze ${f.name}` });
      analyze.textContent = 'GLS';
      item.append(button, analyze);
      // keep the strip in fragment order
      const after = [...thumbs.keys()].filter((k) => k.localeCompare(f.id, 'en', { numeric: true }) < 0).sort((x, y) => x.localeCompare(y, 'en', { numeric: true })).pop();
      const ref = after ? thumbs.get(after)?.item.nextSibling ?? null : status.nextSibling;
      strip.insertBefore(item, ref);
      thumbs.set(f.id, { item, button, canvas, info, placed });
      for (const l of thumbListeners) l(f.id, button);
    }
  }

  function paint(s: ReassemblyState): void {
    ensureThumbs(s);
    status.textContent =
      s.status === 'loading' ? `Loading the fragments: ${s.loaded} of ${s.total || '…'}` : s.status === 'error' ? `Could not load the scene: ${s.error}` : '';
    status.hidden = s.status === 'ready';
    for (const f of s.fragments) {
      const t = thumbs.get(f.id);
      if (!t) continue;
      const g = groupOf(s.doc, f.id);
      const where = s.doc.panes.left !== null && membersOf(s.doc, s.doc.panes.left).includes(f.id) ? 'left' : s.doc.panes.right !== null && membersOf(s.doc, s.doc.panes.right).includes(f.id) ? 'right' : null;
      t.info.textContent = `${f.count.toLocaleString('en')} points`;
      t.placed.textContent = g ? `placed (${g.fragments.length})` : 'not placed';
      t.button.classList.toggle('placed', g !== null);
      t.button.dataset.pane = where ?? '';
      t.button.setAttribute('aria-label', `${f.name}: ${f.count} points, ${g ? `placed in ${g.id}` : 'not placed'}${where ? `, in the ${where} pane` : ''}`);
    }
    for (const side of ['left', 'right'] as Side[]) {
      const f = s.doc.panes[side];
      const g = f ? groupOf(s.doc, f) : null;
      labels[side].textContent = `${side === 'left' ? 'A' : 'B'} · ${f === null ? 'empty' : g ? `${g.id} (${g.fragments.length} fragments)` : f}`;
      hint[side].textContent = f === null ? (s.status === 'ready' ? 'Tap a fragment above to put it here' : '') : '';
      hint[side].hidden = f !== null;
    }
    const r = s.result;
    const snap = r ? reassemblySnapshot(s).result : null;
    labels.result.textContent = r ? `Result · ${r.method === 'horn' ? 'Horn' : 'normals'} + ICP` : 'Result';
    if (r) {
      const scale = 2 * r.dT;
      const frac = r.rms < 0 ? 1 : Math.min(1, r.rms / scale);
      gauge.hidden = false;
      gauge.setAttribute('aria-valuemax', scale.toPrecision(3));
      gauge.setAttribute('aria-valuenow', Math.max(r.rms, 0).toPrecision(3));
      gauge.setAttribute('aria-valuetext', `RMS ${r.rms < 0 ? 'none' : r.rms.toFixed(3)}, ${r.iterations} iterations`);
      gaugeFill.style.width = `${(100 * frac).toFixed(1)}%`;
      gaugeFill.style.background = `hsl(${Math.round(120 * (1 - frac))}, 75%, 48%)`;
      const err = s.training && snap?.error ? ` · vs reference ${snap.error.rotationDeg.toFixed(2)}° ${snap.error.translationPct.toFixed(2)}%` : '';
      gaugeText.textContent = `RMS ${r.rms < 0 ? '—' : r.rms.toFixed(3)} · ${r.iterations} it · ${r.ms.toFixed(0)} ms${r.input === s.input ? '' : ' …'}${err}`;
    } else {
      gauge.hidden = s.resultError === null;
      gaugeFill.style.width = '0%';
      gaugeText.textContent = s.resultError ?? '';
    }
    buttons.undo.disabled = s.past.length === 0;
    buttons.redo.disabled = s.future.length === 0;
    buttons.validate.disabled = !canValidate(s);
    buttons.deletePair.disabled = s.selectedPair === null;
    buttons.ungroup.disabled = s.doc.panes.left === null || groupOf(s.doc, s.doc.panes.left) === null;
    buttons.transparent.setAttribute('aria-pressed', String(s.transparent));
    buttons.training.setAttribute('aria-pressed', String(s.training));
    buttons.export.disabled = s.status !== 'ready';
    buttons.curvature.setAttribute('aria-pressed', String(s.curvature.on));
    buttons.clearSimilar.hidden = s.similar === null;
    curvatureBox.hidden = !s.curvature.on;
    if (document.activeElement !== curvatureScale) curvatureScale.value = String(scaleToSlider(s.curvature.scale));
    curvatureText.textContent = `t = ${s.curvature.scale.toPrecision(2)}${curvatureStatus ? ` · ${curvatureStatus}` : ''}`;
    paintTraining(s);
  }

  function paintTraining(s: ReassemblyState): void {
    training.hidden = !s.training;
    if (!s.training) return;
    const snap = reassemblySnapshot(s);
    const rows = snap.fragments.filter((f) => f.error !== null);
    if (rows.length === 0) {
      training.textContent = s.fragments.some((f) => f.referencePose) ? 'Training: validate a match to see its error against the reference.' : '';
      return;
    }
    training.textContent = '';
    const list = el('ul', 'training-list');
    for (const f of rows) {
      const e = f.error as NonNullable<typeof f.error>;
      const li = el('li', e.rotationDeg < 2 && e.translationPct < 1 ? 'ok' : 'off');
      li.textContent = f.id === e.relativeTo ? `${f.id}: reference frame of ${f.group}` : `${f.id}: ${e.rotationDeg.toFixed(2)}° · ${e.translation.toFixed(2)} (${e.translationPct.toFixed(2)} % of its size)`;
      list.append(li);
    }
    training.append(list);
  }

  const unsubscribe = store.subscribe((s, prev) => {
    // Camera moves alone change nothing here.
    if (
      s.doc !== prev.doc ||
      s.result !== prev.result ||
      s.resultError !== prev.resultError ||
      s.fragments !== prev.fragments ||
      s.status !== prev.status ||
      s.selectedPair !== prev.selectedPair ||
      s.input !== prev.input ||
      s.transparent !== prev.transparent ||
      s.training !== prev.training ||
      s.curvature !== prev.curvature ||
      s.similar !== prev.similar ||
      s.past !== prev.past
    )
      paint(s);
  });
  paint(store.getState());

  return {
    root,
    strip,
    panes,
    buttons,
    curvatureScale,
    share,
    setCurvatureStatus(text) {
      curvatureStatus = text;
      paint(store.getState());
    },
    thumbnail: (f) => thumbs.get(f)?.button ?? null,
    thumbnailCanvas: (f) => thumbs.get(f)?.canvas ?? null,
    onThumbnail(listener) {
      thumbListeners.push(listener);
      for (const [f, t] of thumbs) listener(f, t.button);
    },
    dispose() {
      unsubscribe();
      root.remove();
    },
  };
}
