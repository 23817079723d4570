// The display controls: what the points are coloured by, the scale slider over the analysed
// scales, the legend with the value range, the fitted-sphere toggle, Radiance Scaling
// (object space at the slider's scale, or screen space) and eye-dome lighting.
import { cssGradient } from '../../app/colormap';
import { FIELDS, fieldSpec } from '../../app/analysis/fields';
import type { ColorBy } from '../../app/analysis/state';
import { currentFragment } from '../../app/analysis/state';
import type { AnalysisStore } from '../../app/analysis/commands';
import { fmt, h } from '../dom';
import { createEyeDomeControl, createRadianceControls } from '../radiance-controls';

export function mountDisplay(el: HTMLElement, store: AnalysisStore): () => void {
  const select = h('select', { id: 'color-by', 'aria-label': 'Colour by' });
  for (const f of FIELDS) select.append(h('option', { value: f.colorBy }, f.label));
  select.addEventListener('change', () => store.dispatch({ type: 'view/color-by', colorBy: select.value as ColorBy }));

  const slider = h('input', { type: 'range', id: 'scale-slider', min: 0, max: 0, step: 1, value: 0, 'aria-label': 'Scale' });
  slider.addEventListener('input', () => store.dispatch({ type: 'view/scale', index: Number(slider.value) }));
  const scaleLabel = h('span', { id: 'scale-label', class: 'numbers' });

  const sphere = h('input', { type: 'checkbox', id: 'show-sphere' });
  sphere.addEventListener('change', () => store.dispatch({ type: 'view/sphere', show: sphere.checked }));

  const legendTitle = h('div', { id: 'legend-title', class: 'muted' });
  const legendBar = h('div', { class: 'legend-bar', id: 'legend-bar' });
  const legendMin = h('span', { id: 'legend-min' });
  const legendMid = h('span', { id: 'legend-mid' });
  const legendMax = h('span', { id: 'legend-max' });
  const legend = h('div', { id: 'legend' }, legendTitle, legendBar, h('div', { class: 'legend-labels' }, legendMin, legendMid, legendMax));

  const radiance = createRadianceControls((c) => store.dispatch({ type: 'view/radiance', ...c }));
  const eyeDome = createEyeDomeControl((on) => store.dispatch({ type: 'view/eye-dome', on }));
  el.append(
    h('label', { for: 'color-by' }, 'Colour by'),
    select,
    h('label', { for: 'scale-slider' }, 'Scale ', scaleLabel),
    slider,
    h('label', {}, sphere, ' show the picked point’s fitted sphere and neighbourhood'),
    h('div', { class: 'radiance-row' }, ...radiance.elements, eyeDome.element),
    legend,
  );

  const paint = () => {
    const s = store.getState();
    const scales = s.analysis.scales;
    select.value = s.view.colorBy;
    const scanOption = select.querySelector<HTMLOptionElement>('option[value="scan"]');
    if (scanOption) scanOption.disabled = !currentFragment(s)?.hasColors;
    slider.max = String(Math.max(0, scales.length - 1));
    slider.value = String(s.view.scaleIndex);
    slider.disabled = scales.length === 0;
    scaleLabel.textContent = scales.length ? `t = ${fmt(scales[s.view.scaleIndex])} (${s.view.scaleIndex + 1} of ${scales.length})` : '';
    sphere.checked = s.view.showSphere;
    const spec = fieldSpec(s.view.colorBy);
    const l = s.legend;
    if (spec.palette === 'none' || !l || l.colorBy !== s.view.colorBy) {
      legend.hidden = spec.palette === 'none';
      legendTitle.textContent = spec.palette === 'none' ? '' : s.analysis.status === 'done' ? 'loading values…' : 'available once analysed';
      legendBar.style.background = 'none';
      legendMin.textContent = legendMid.textContent = legendMax.textContent = '';
      return;
    }
    legend.hidden = false;
    legendTitle.textContent = spec.perScale ? `${l.label} at t = ${fmt(scales[l.scaleIndex])}` : l.label;
    legendBar.style.background = cssGradient(l.palette === 'diverging' ? 'diverging' : 'sequential');
    legendMin.textContent = fmt(l.min);
    legendMid.textContent = l.palette === 'diverging' ? (s.view.colorBy === 'kappa_t' ? '0 · orange concave, blue convex' : '0') : '';
    legendMax.textContent = fmt(l.max);
  };
  paint();
  radiance.paint(store.getState().radianceScaling);
  eyeDome.paint(store.getState().eyeDome);
  return store.subscribe((s, prev) => {
    if (s.radianceScaling !== prev.radianceScaling) radiance.paint(s.radianceScaling);
    if (s.eyeDome !== prev.eyeDome) eyeDome.paint(s.eyeDome);
    if (s.view !== prev.view || s.legend !== prev.legend || s.analysis.scales !== prev.analysis.scales || s.analysis.status !== prev.analysis.status || s.fragments !== prev.fragments) paint();
  });
}
