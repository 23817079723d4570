// Radiance Scaling (Vergne, Pacanowski, Barla, Granier, Schlick, I3D 2010; the thesis's detail
// enhancement, fig. 5.12): the setting both pages share. The shading is scaled per pixel by a
// function of the surface curvature (render/radiance-glsl.ts), either the GLS κ·t at a chosen
// scale ('object': the analysis's, or the reassembly page's curvature scale) or a curvature
// measured on the screen over a neighbourhood of a fixed size in pixels ('screen': zooming in
// reveals finer features). Plain data; no DOM, no three.js.

export type RadianceMode = 'object' | 'screen';

export interface RadianceScaling {
  on: boolean;
  /** The enhancement γ of the scaling function: 0 (none) to RADIANCE_STRENGTH_MAX. */
  strength: number;
  mode: RadianceMode;
}

export const RADIANCE_STRENGTH_MAX = 3;
export const RADIANCE_STRENGTH_DEFAULT = 0.6;

export function initialRadiance(): RadianceScaling {
  return { on: false, strength: RADIANCE_STRENGTH_DEFAULT, mode: 'object' };
}

/** A change of the setting (fields left out keep their value; a strength out of range is
 * clamped, a NaN one or an unknown mode ignored); the same object when nothing changes. */
export function changeRadiance(rs: RadianceScaling, change: Partial<RadianceScaling>): RadianceScaling {
  const on = typeof change.on === 'boolean' ? change.on : rs.on;
  const strength = typeof change.strength === 'number' && Number.isFinite(change.strength) ? Math.min(RADIANCE_STRENGTH_MAX, Math.max(0, change.strength)) : rs.strength;
  const mode = change.mode === 'object' || change.mode === 'screen' ? change.mode : rs.mode;
  return on === rs.on && strength === rs.strength && mode === rs.mode ? rs : { on, strength, mode };
}
