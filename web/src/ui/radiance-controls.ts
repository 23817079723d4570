// The Radiance Scaling controls both pages show: the toggle button "Radiance scaling", and while
// it is on, its strength (a slider, 0 to RADIANCE_STRENGTH_MAX) and its mode (object space: the
// GLS κ·t; screen space: a neighbourhood of a fixed size in pixels); and the toggle
// "Eye-dome lighting", which composes in the same screen pass (render/radiance-pass.ts).
import { RADIANCE_STRENGTH_MAX, type RadianceScaling } from '../app/radiance';

export interface RadianceControls {
  /** The button and the settings, to place in a toolbar or panel. */
  readonly elements: HTMLElement[];
  paint(rs: RadianceScaling): void;
}

/** `change` receives what the user changed. */
export function createRadianceControls(change: (c: Partial<RadianceScaling>) => void): RadianceControls {
  const button = document.createElement('button');
  button.type = 'button';
  button.className = 'tool tool-radiance';
  button.textContent = 'Radiance scaling';
  button.title = 'Enhance the shading by the surface curvature (Radiance Scaling): ridges, grooves and fracture edges stand out';
  button.setAttribute('aria-pressed', 'false');
  let on = false;
  button.addEventListener('click', () => change({ on: !on }));

  const settings = document.createElement('span');
  settings.className = 'radiance-settings';
  const strength = document.createElement('input');
  Object.assign(strength, { type: 'range', min: '0', max: String(RADIANCE_STRENGTH_MAX), step: '0.1' });
  strength.setAttribute('aria-label', 'Radiance scaling strength');
  strength.addEventListener('input', () => change({ strength: Number(strength.value) }));
  const mode = document.createElement('select');
  mode.setAttribute('aria-label', 'Radiance scaling mode');
  for (const [value, label] of [
    ['object', 'object (GLS κ·t)'],
    ['screen', 'screen (pixels)'],
  ]) {
    const o = document.createElement('option');
    o.value = value;
    o.textContent = label;
    mode.append(o);
  }
  mode.addEventListener('change', () => change({ mode: mode.value as RadianceScaling['mode'] }));
  settings.append(strength, mode);

  return {
    elements: [button, settings],
    paint(rs) {
      on = rs.on;
      button.setAttribute('aria-pressed', String(rs.on));
      settings.hidden = !rs.on;
      if (document.activeElement !== strength) strength.value = String(rs.strength);
      strength.setAttribute('aria-valuetext', `strength ${rs.strength.toFixed(1)}`);
      mode.value = rs.mode;
      mode.title = rs.mode === 'object' ? 'Curvature from the GLS fit (κ·t at the curvature scale)' : 'Curvature measured on the screen over a few pixels: zoom in for finer features';
    },
  };
}

/** The eye-dome lighting toggle's name and tooltip, the same on both pages. */
export const EYE_DOME_LABEL = 'Eye-dome lighting';
export const EYE_DOME_TITLE = 'Outline edges by depth (eye-dome lighting): rims, overlaps and the steps of a break';

export interface EyeDomeControl {
  readonly element: HTMLButtonElement;
  paint(on: boolean): void;
}

/** The toggle button "Eye-dome lighting" (aria-pressed); `change` receives the wanted setting. */
export function createEyeDomeControl(change: (on: boolean) => void): EyeDomeControl {
  const button = document.createElement('button');
  button.type = 'button';
  button.className = 'tool tool-eye-dome';
  button.textContent = EYE_DOME_LABEL;
  button.title = EYE_DOME_TITLE;
  button.setAttribute('aria-pressed', 'false');
  let on = false;
  button.addEventListener('click', () => change(!on));
  return {
    element: button,
    paint(value) {
      on = value;
      button.setAttribute('aria-pressed', String(value));
    },
  };
}
