// The page of the reassembly workflow: the selection strip along the top (a rendered thumbnail
// per fragment with its name, point count and whether it is placed), the left manipulation
// pane, the result pane and the right manipulation pane, the toolbar (buttons with accessible
// names), the RMS gauge (or the continuity figures) and the training panel. Builds the DOM and keeps it in step with the
// store; the input layer attaches the handlers. Each view's element carries `data-view`.
import { createRadianceControls, EYE_DOME_LABEL, EYE_DOME_TITLE } from '../radiance-controls';
import { groupOf, membersOf } from '../../app/reassembly/doc';
import { paneMarkCounts } from '../../app/reassembly/marks';
import { canValidate } from '../../app/reassembly/result';
import { reassemblySnapshot } from '../../app/reassembly/snapshot';
import { CURVATURE_FRACTION_MAX, CURVATURE_FRACTION_MIN, curvatureSize, hasReference, shownFragments, type FragmentMeta, type PaneView, type ReassemblyState, type Side } from '../../app/reassembly/state';
import { removalTarget } from '../../app/reassembly/assembly';

/** Steps of the curvature scale slider. */
export const SLIDER_STEPS = 40;

/** The slider's position to the curvature scale: a fraction of the fragments' size `size`
 * (app/reassembly/state.ts curvatureSize), geometric between the app's bounds. */
export function sliderToScale(v: number, size: number): number {
  return size * CURVATURE_FRACTION_MIN * (CURVATURE_FRACTION_MAX / CURVATURE_FRACTION_MIN) ** (v / SLIDER_STEPS);
}

export function scaleToSlider(t: number, size: number): number {
  const v = Math.round((SLIDER_STEPS * Math.log(t / (size * CURVATURE_FRACTION_MIN))) / Math.log(CURVATURE_FRACTION_MAX / CURVATURE_FRACTION_MIN));
  return Math.min(SLIDER_STEPS, Math.max(0, v));
}

/** A scale for the page: two significant digits, never an exponent for the sizes scans have. */
export function scaleText(t: number): string {
  return String(Number(t.toPrecision(2)));
}
import type { ReassemblyStore } from '../../app/reassembly/commands';

export interface ReassemblyLayout {
  root: HTMLElement;
  strip: HTMLElement;
  panes: Record<PaneView, HTMLElement>;
  buttons: Record<ButtonName, HTMLButtonElement>;
  /** The result pane's margins that release the clutch while held (Direct). */
  clutchMargins: HTMLElement[];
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
  /** "Open fragments…": the page's file input (several files) and the button that opens it. */
  fileInput: HTMLInputElement;
  /** The strip's filter (by name or group). */
  filter: HTMLInputElement;
  /** Shows a message in the page's alert region (role="alert"), or clears it (null). */
  alert(message: string | null): void;
  /** One progress line per file being opened (null removes the line). */
  setProgress(key: string, text: string | null, failed?: boolean): void;
  /** Called with each new thumbnail button (for the input layer). */
  onThumbnail(listener: (fragment: string, button: HTMLButtonElement) => void): void;
  dispose(): void;
}

export type ButtonName =
  | 'open'
  | 'demo'
  | 'undo'
  | 'redo'
  | 'validate'
  | 'deletePair'
  | 'ungroup'
  | 'remove'
  | 'transparent'
  | 'training'
  | 'curvature'
  | 'eyeDome'
  | 'clearSimilar'
  | 'export'
  | 'direct'
  | 'acceptSnap'
  | 'clutch'
  | 'pairPhone'
  | 'nextAlternative'
  | 'drawLine'
  | 'markSkin'
  | 'clearMarks';

/** The files the page opens (the file input's accept list). */
export const FRAGMENT_FILES = '.ply,.obj,.stl,.xyz,.txt,.pts,.asc,.xyzn,.xyzrgb,.csv';

/** Buttons of the strip's bar (before the strip). */
const BAR_BUTTONS: { name: ButtonName; label: string; title: string }[] = [
  { name: 'open', label: 'Open fragments…', title: 'Open point files or meshes as fragments (PLY, OBJ, STL, XYZ text); or drop files or a folder on the page' },
  { name: 'demo', label: 'Demo', title: 'Show the demo statue again (your fragments stay on this device)' },
];

const BUTTONS: { name: ButtonName; label: string; title: string; toggle?: boolean }[] = [
  { name: 'undo', label: 'Undo', title: 'Undo the last action' },
  { name: 'redo', label: 'Redo', title: 'Redo' },
  { name: 'deletePair', label: 'Delete pair', title: 'Delete the selected pair (or long-press a marker)' },
  { name: 'validate', label: 'Validate', title: 'Accept the match: join B to A’s group' },
  { name: 'ungroup', label: 'Ungroup', title: 'Split the left pane’s group into its fragments' },
  { name: 'remove', label: 'Remove fragment', title: 'Remove the last-used pane’s fragment from the session (Undo brings it back)' },
  { name: 'transparent', label: 'Semi-transparent', title: 'Show the result semi-transparent', toggle: true },
  { name: 'training', label: 'Training', title: 'Show the error against the reference assembly', toggle: true },
  { name: 'curvature', label: 'Curvature', title: 'Colour the fragments by curvature (GLS κ·t) at the chosen scale', toggle: true },
  { name: 'eyeDome', label: EYE_DOME_LABEL, title: EYE_DOME_TITLE, toggle: true },
  { name: 'clearSimilar', label: 'Clear similar', title: 'Clear the points highlighted by the similarity query (long-press a fragment’s surface to run one)' },
  { name: 'nextAlternative', label: 'Next alternative', title: 'Show the next of the verified alternative poses (when the match is uncertain, look at each)' },
  { name: 'direct', label: 'Direct', title: 'Move B by hand in the result pane (drag, twist, two-finger drag, pinch; mouse: drag, shift-drag, wheel); it snaps where it fits', toggle: true },
  { name: 'acceptSnap', label: 'Accept snap', title: 'Put B at the snapped pose shown semi-transparent (Undo takes it back)' },
  { name: 'clutch', label: 'Clutch', title: 'Engaged: moves drive B; released: re-grip without moving it (or hold a pane margin with the other hand)', toggle: true },
  { name: 'pairPhone', label: 'Pair a phone', title: 'Use a phone as the fragment in your hand: it turns B as you turn it' },
  { name: 'export', label: 'Export', title: 'Download the assembly: a 4×4 matrix per fragment, a JSON, a merged PLY (one ZIP)' },
  { name: 'drawLine', label: 'Draw line', title: 'Eroded breaks: drag along a feature line (a ridge, a rim, a band’s edge) on each fragment; the k-th line on A continues into the k-th on B', toggle: true },
  { name: 'markSkin', label: 'Mark skin', title: 'Eroded breaks: brush the outer surface that continues across the gap, on each fragment', toggle: true },
  { name: 'clearMarks', label: 'Clear marks', title: 'Remove the lines and skin marked on the two fragments in the panes (Undo brings them back)' },
];

/** The continuity gauge's full scale: the larger of the skin's and the lines' RMS at 3 % of the diagonal. */
const CONTINUITY_GAUGE = 0.03;

/** A figure in units of the diagonal, as a percentage with 2 significant digits. */
function pctText(x: number): string {
  return `${Number((100 * x).toPrecision(2))} %`;
}

/** An RMS in the file's own unit: 3 significant digits at every scale (metres or millimetres). */
export function rmsText(rms: number): string {
  return rms === 0 ? '0' : rms.toPrecision(3);
}

/** The unit the gauge states: the files' own (imported fragments) or the demo scene's. */
function unit(s: ReassemblyState): string {
  return s.fragments.some((f) => f.source === 'file') ? 'file units' : 'scene units';
}

function el<K extends keyof HTMLElementTagNameMap>(tag: K, cls: string, attrs: Record<string, string> = {}): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

export function createReassemblyLayout(host: HTMLElement, store: ReassemblyStore): ReassemblyLayout {
  const root = el('section', 'reassembly', { 'aria-label': 'Reassembly' });
  const bar = el('div', 'strip-bar');
  const fileInput = el('input', 'visually-hidden', { type: 'file', multiple: '', accept: FRAGMENT_FILES, 'aria-label': 'Open fragments (PLY, OBJ, STL or XYZ text)' });
  const filter = el('input', 'strip-filter', { type: 'search', placeholder: 'Filter by name', 'aria-label': 'Filter fragments' });
  const progress = el('ul', 'import-progress', { role: 'status', 'aria-label': 'Opening fragments' });
  bar.append(fileInput);
  const buttons = {} as Record<ButtonName, HTMLButtonElement>;
  for (const b of BAR_BUTTONS) {
    const button = el('button', `tool tool-${b.name}`, { type: 'button', title: b.title });
    button.textContent = b.label;
    buttons[b.name] = button;
    bar.append(button);
  }
  buttons.open.addEventListener('click', () => fileInput.click());
  bar.append(filter, progress);
  const progressLines = new Map<string, HTMLLIElement>();
  const alertRegion = document.getElementById('alert') ?? el('div', 'reassembly-alert', { role: 'alert', 'aria-live': 'assertive' });
  if (!alertRegion.isConnected) root.append(alertRegion);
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
  // Direct: the magnet's state, and the margins a second hand holds to release the clutch
  const snapLine = el('div', 'snap-line', { role: 'status', 'aria-label': 'Snap' });
  const margins = [el('div', 'clutch-margin clutch-margin-left', { 'aria-hidden': 'true' }), el('div', 'clutch-margin clutch-margin-right', { 'aria-hidden': 'true' })];
  panes.result.append(snapLine, ...margins);
  // the verification's word on the result: "uncertain" when an alternative scores alike
  const badge = el('div', 'uncertain-badge', { role: 'status', 'aria-label': 'Match certainty' });
  panes.result.append(badge);

  const toolbar = el('div', 'toolbar', { role: 'toolbar', 'aria-label': 'Reassembly controls' });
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
  const radiance = createRadianceControls((c) => store.dispatch({ type: 'view/radiance', ...c }));
  for (const e of radiance.elements) toolbar.insertBefore(e, buttons.export);
  let curvatureStatus = '';
  const training = el('div', 'training-panel', { 'aria-live': 'polite', 'aria-label': 'Error against the reference' });

  const share = el('div', 'reassembly-share');
  root.append(bar, strip, paneRow, toolbar, training, share);
  host.append(root);

  const thumbs = new Map<string, { item: HTMLElement; button: HTMLButtonElement; canvas: HTMLCanvasElement; info: HTMLElement; placed: HTMLElement }>();
  const thumbListeners: ((fragment: string, button: HTMLButtonElement) => void)[] = [];

  function ensureThumbs(s: ReassemblyState): void {
    for (const [id, t] of thumbs) {
      if (s.fragments.some((f) => f.id === id)) continue;
      t.item.remove();
      thumbs.delete(id);
    }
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

  function visible(f: FragmentMeta, s: ReassemblyState, q: string): boolean {
    if (s.doc.removed?.includes(f.id)) return false;
    if (!q) return true;
    const g = groupOf(s.doc, f.id);
    return f.name.toLowerCase().includes(q) || f.id.toLowerCase().includes(q) || !!g?.id.toLowerCase().includes(q);
  }

  function paint(s: ReassemblyState): void {
    ensureThumbs(s);
    const q = filter.value.trim().toLowerCase();
    for (const f of s.fragments) {
      const t = thumbs.get(f.id);
      if (t) t.item.hidden = !visible(f, s, q);
    }
    status.textContent =
      s.status === 'loading' ? `Loading the fragments: ${s.loaded} of ${s.total || '…'}` : s.status === 'error' ? `Could not load the scene: ${s.error}` : '';
    status.hidden = s.status === 'ready';
    for (const f of s.fragments) {
      const t = thumbs.get(f.id);
      if (!t) continue;
      const g = groupOf(s.doc, f.id);
      const where = s.doc.panes.left !== null && membersOf(s.doc, s.doc.panes.left).includes(f.id) ? 'left' : s.doc.panes.right !== null && membersOf(s.doc, s.doc.panes.right).includes(f.id) ? 'right' : null;
      t.info.textContent = `${f.count.toLocaleString('en')} points${f.normals === 'estimated' ? ' · normals estimated' : ''}`;
      t.placed.textContent = g ? `${g.id} (${g.fragments.length})` : 'not placed';
      t.button.classList.toggle('placed', g !== null);
      t.button.dataset.pane = where ?? '';
      t.button.setAttribute('aria-label', `${f.name}: ${f.count} points${f.normals === 'estimated' ? ', normals estimated' : ''}, ${g ? `placed in ${g.id}` : 'not placed'}${where ? `, in the ${where} pane` : ''}`);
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
    labels.result.textContent = s.direct.on ? 'Result · Direct: B in your hand' : r?.continuity ? 'Result · continuity' : r ? `Result · ${r.method === 'horn' ? 'Horn' : 'normals'} + ICP` : 'Result';
    // Direct with a snap: the gauge shows the snap's RMS (the thesis's indicator of the magnet)
    const p = s.direct.on ? s.direct.preview : null;
    if (p && p.dT > 0) {
      const frac = p.rms < 0 ? 1 : Math.min(1, p.rms / (2 * p.dT));
      gauge.hidden = false;
      gauge.setAttribute('aria-valuemax', (2 * p.dT).toPrecision(3));
      gauge.setAttribute('aria-valuenow', Math.max(p.rms, 0).toPrecision(3));
      gauge.setAttribute('aria-valuetext', `snap RMS ${p.rms < 0 ? 'none' : `${rmsText(p.rms)} ${unit(s)}`}`);
      gaugeFill.style.width = `${(100 * frac).toFixed(1)}%`;
      gaugeFill.style.background = `hsl(${Math.round(120 * (1 - frac))}, 75%, 48%)`;
      gaugeText.textContent = `snap · RMS ${p.rms < 0 ? '—' : `${rmsText(p.rms)} ${unit(s)}`} · contact ${(100 * p.support).toFixed(1)} %`;
    } else if (r?.continuity) {
      // the continuity path: what its terms leave, in % of the larger diagonal
      const c = r.continuity;
      const worst = Math.max(c.skinRms, c.lineRms);
      const frac = Math.min(1, worst / CONTINUITY_GAUGE);
      gauge.hidden = false;
      gauge.setAttribute('aria-valuemax', String(CONTINUITY_GAUGE));
      gauge.setAttribute('aria-valuenow', worst.toPrecision(3));
      // a term without marks (skin or lines on one side only) leaves 0: shown as none
      const term = (x: number) => (x > 0 ? pctText(x) : '—');
      const figures = `continuity: skin ${term(c.skinRms)}, line ${term(c.lineRms)}, gap ${pctText(c.faceGap)}`;
      gauge.setAttribute('aria-valuetext', `${figures} of the diagonal, ${c.marksUsed} marks used`);
      gaugeFill.style.width = `${(100 * frac).toFixed(1)}%`;
      gaugeFill.style.background = `hsl(${Math.round(120 * (1 - frac))}, 75%, 48%)`;
      const err = s.training && snap?.error ? ` · vs reference ${snap.error.rotationDeg.toFixed(2)}° ${snap.error.translationPct.toFixed(2)}%` : '';
      gaugeText.textContent = `${figures} · taps ${pctText(c.tapRms)} · ${c.marksUsed} mark${c.marksUsed === 1 ? '' : 's'} · ${r.iterations} it · ${r.ms.toFixed(0)} ms${r.input === s.input ? '' : ' …'}${err}`;
    } else if (r) {
      const scale = 2 * r.dT;
      const frac = r.rms < 0 ? 1 : Math.min(1, r.rms / scale);
      gauge.hidden = false;
      gauge.setAttribute('aria-valuemax', scale.toPrecision(3));
      gauge.setAttribute('aria-valuenow', Math.max(r.rms, 0).toPrecision(3));
      gauge.setAttribute('aria-valuetext', `RMS ${r.rms < 0 ? 'none' : `${rmsText(r.rms)} ${unit(s)}`}, ${r.iterations} iterations`);
      gaugeFill.style.width = `${(100 * frac).toFixed(1)}%`;
      gaugeFill.style.background = `hsl(${Math.round(120 * (1 - frac))}, 75%, 48%)`;
      const err = s.training && snap?.error ? ` · vs reference ${snap.error.rotationDeg.toFixed(2)}° ${snap.error.translationPct.toFixed(2)}%` : '';
      const diag = s.fragments.find((f) => f.id === r.left)?.diag ?? 0;
      const pct = r.rms >= 0 && diag > 0 ? ` (${((100 * r.rms) / diag).toPrecision(2)} % of A)` : '';
      const h = r.hypotheses;
      const score = h ? ` · score ${h.poses[h.shown].score.toFixed(3)}${h.poses.length > 1 ? ` (${h.shown + 1} of ${h.poses.length})` : ''}` : '';
      gaugeText.textContent = `RMS ${r.rms < 0 ? '—' : `${rmsText(r.rms)} ${unit(s)}${pct}`} · ${r.iterations} it · ${r.ms.toFixed(0)} ms · contact ${(100 * r.contact).toFixed(1)} %${r.penetration > 0.005 ? `, ${(100 * r.penetration).toFixed(1)} % inside A` : ''}${score}${r.input === s.input ? '' : ' …'}${err}`;
    } else {
      gauge.hidden = s.resultError === null;
      gaugeFill.style.width = '0%';
      gaugeText.textContent = s.resultError ?? '';
    }
    const h = r?.hypotheses ?? null;
    badge.hidden = !h?.uncertain || s.direct.on;
    badge.textContent = h?.uncertain ? `Uncertain: ${h.poses.length - 1} other pose${h.poses.length > 2 ? 's' : ''} fit about as well — check them with “Next alternative”` : '';
    buttons.nextAlternative.disabled = !h || h.poses.length < 2;
    buttons.undo.disabled = s.past.length === 0;
    buttons.redo.disabled = s.future.length === 0;
    buttons.validate.disabled = !canValidate(s);
    buttons.deletePair.disabled = s.selectedPair === null;
    buttons.ungroup.disabled = s.doc.panes.left === null || groupOf(s.doc, s.doc.panes.left) === null;
    buttons.remove.disabled = removalTarget(s.doc) === null;
    buttons.demo.hidden = !s.fragments.some((f) => f.source === 'file') || s.fragments.some((f) => (f.source ?? 'demo') === 'demo');
    buttons.training.hidden = !hasReference(s);
    buttons.transparent.setAttribute('aria-pressed', String(s.transparent));
    buttons.training.setAttribute('aria-pressed', String(s.training));
    buttons.export.disabled = s.status !== 'ready';
    buttons.curvature.setAttribute('aria-pressed', String(s.curvature.on));
    buttons.eyeDome.setAttribute('aria-pressed', String(s.eyeDome));
    buttons.drawLine.setAttribute('aria-pressed', String(s.markMode === 'line'));
    buttons.markSkin.setAttribute('aria-pressed', String(s.markMode === 'skin'));
    const ml = paneMarkCounts(s.doc, 'left');
    const mr = paneMarkCounts(s.doc, 'right');
    buttons.clearMarks.disabled = ml.lines + ml.skinPoints + mr.lines + mr.skinPoints === 0;
    for (const side of ['left', 'right'] as Side[]) panes[side].dataset.paint = s.markMode ?? '';
    buttons.clearSimilar.hidden = s.similar === null;
    const d = s.direct;
    buttons.direct.setAttribute('aria-pressed', String(d.on));
    buttons.clutch.setAttribute('aria-pressed', String(d.on && d.clutch));
    buttons.clutch.disabled = !d.on;
    buttons.acceptSnap.disabled = !d.on || d.preview === null;
    for (const m of margins) m.hidden = !d.on;
    snapLine.hidden = !d.on;
    if (d.on) {
      const p = d.preview;
      snapLine.textContent = d.handPose === null ? 'Direct · put fragments in both panes' : !d.clutch ? 'Direct · clutch released: moves do not move B' : p ? 'Snap found: let go (or Accept snap) to put B there' : 'Direct · no snap here';
      snapLine.classList.toggle('snapped', p !== null);
    }
    // the scale is the curvature colouring's and object-space Radiance Scaling's
    const rs = s.radianceScaling;
    radiance.paint(rs);
    curvatureBox.hidden = !s.curvature.on && !(rs.on && rs.mode === 'object');
    const size = curvatureSize(s);
    if (document.activeElement !== curvatureScale) curvatureScale.value = String(scaleToSlider(s.curvature.scale, size));
    const pct = (100 * s.curvature.scale) / size;
    curvatureScale.setAttribute('aria-valuetext', `${pct.toPrecision(2)} % of the fragments' size (t = ${scaleText(s.curvature.scale)})`);
    curvatureScale.title = `Scale relative to the fragments' size: ${pct.toPrecision(2)} % of their median diagonal`;
    curvatureText.textContent = `t = ${scaleText(s.curvature.scale)}${curvatureStatus ? ` · ${curvatureStatus}` : ''}`;
    paintTraining(s);
  }

  function paintTraining(s: ReassemblyState): void {
    training.hidden = !s.training || !hasReference(s);
    if (training.hidden) return;
    const snap = reassemblySnapshot(s);
    const rows = snap.fragments.filter((f) => f.error !== null);
    if (rows.length === 0) {
      training.textContent = shownFragments(s).some((f) => f.referencePose) ? 'Training: validate a match to see its error against the reference.' : '';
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
      s.radianceScaling !== prev.radianceScaling ||
      s.eyeDome !== prev.eyeDome ||
      s.similar !== prev.similar ||
      s.direct !== prev.direct ||
      s.markMode !== prev.markMode ||
      s.past !== prev.past
    )
      paint(s);
  });
  paint(store.getState());
  filter.addEventListener('input', () => {
    paint(store.getState());
    // the matches from the first: a strip scrolled far along would show only the last of them
    strip.scrollLeft = 0;
  });

  return {
    root,
    strip,
    panes,
    buttons,
    clutchMargins: margins,
    curvatureScale,
    share,
    fileInput,
    filter,
    alert(message) {
      alertRegion.replaceChildren();
      if (message === null) return;
      const close = el('button', '', { type: 'button', 'aria-label': 'Dismiss' });
      close.textContent = 'Dismiss';
      close.addEventListener('click', () => alertRegion.replaceChildren());
      const text = el('span', '');
      text.textContent = message;
      alertRegion.append(text, close);
    },
    setProgress(key, text, failed = false) {
      let line = progressLines.get(key);
      if (text === null) {
        line?.remove();
        progressLines.delete(key);
        return;
      }
      if (!line) {
        line = el('li', 'import-line');
        progressLines.set(key, line);
        progress.append(line);
      }
      line.textContent = text;
      line.classList.toggle('failed', failed);
    },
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
