// The numbered markers of the constraint pairs: an HTML overlay on each manipulation pane (it
// stays readable at any zoom), one marker per pair side in the pair's colour, and the marker
// nearest a touch.
import type { ReassemblyState, Side } from '../../app/reassembly/state';
import { MARKER_RADIUS_PX, markerColor } from './colors';
import type { FragmentData } from './fragments';
import { type Pane, project, type ScreenPoint, worldOf } from './pane';

export interface Markers {
  /** Brings a pane's markers up to the state (its camera and placements already synced). */
  sync(view: Pane, side: Side, s: ReassemblyState): void;
  /** The marker of the pane nearest a page position, within its touch radius. */
  markerAt(side: Side, clientX: number, clientY: number): { pair: number } | null;
}

export function createMarkers(panes: Record<Side, Pane>, fragments: Map<string, FragmentData>): Markers {
  const overlays = {} as Record<Side, HTMLElement>;
  const markerPositions: Record<Side, Map<number, ScreenPoint>> = { left: new Map(), right: new Map() };
  for (const side of ['left', 'right'] as Side[]) {
    const o = document.createElement('div');
    o.className = 'markers';
    panes[side].element.append(o);
    overlays[side] = o;
  }
  return {
    sync(view, side, s) {
      const overlay = overlays[side];
      const seen = new Set<string>();
      markerPositions[side].clear();
      const rect = view.element.getBoundingClientRect();
      for (const p of s.doc.pairs) {
        const anchor = p[side];
        if (!anchor) continue;
        const w = worldOf(view, fragments.get(anchor.fragment), anchor);
        if (!w) continue;
        const sp = project(view, w);
        const key = String(p.id);
        seen.add(key);
        let el = overlay.querySelector<HTMLElement>(`[data-pair="${key}"]`);
        if (!el) {
          el = document.createElement('div');
          el.className = 'marker';
          el.dataset.pair = key;
          el.dataset.side = side;
          el.textContent = key;
          overlay.append(el);
        }
        const complete = p.left !== null && p.right !== null;
        el.style.setProperty('--marker-color', markerColor(p.id));
        el.classList.toggle('incomplete', !complete);
        el.classList.toggle('selected', s.selectedPair === p.id);
        el.setAttribute('aria-label', `pair ${p.id}${complete ? '' : ' (incomplete)'}`);
        if (sp) {
          el.hidden = false;
          el.style.transform = `translate(${sp.x - rect.left}px, ${sp.y - rect.top}px)`;
          markerPositions[side].set(p.id, sp);
        } else {
          el.hidden = true;
        }
      }
      for (const el of [...overlay.children] as HTMLElement[]) if (!seen.has(el.dataset.pair ?? '')) el.remove();
    },
    markerAt(side, clientX, clientY) {
      let best: { pair: number } | null = null;
      let bestD = MARKER_RADIUS_PX * 1.6;
      for (const [pair, p] of markerPositions[side]) {
        const d = Math.hypot(p.x - clientX, p.y - clientY);
        if (d < bestD) {
          bestD = d;
          best = { pair };
        }
      }
      return best;
    },
  };
}
