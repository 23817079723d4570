// The surface materials of the reassembly views: a mesh's triangles (meshMaterial: a fragment
// opened from a file with faces, drawn when all its points fit the budget) and splats (discs in each point's tangent plane, or
// squares where speed matters) shaded by a head light from the per-point normals (two-sided),
// tinted per role, sized so the surface stays closed at any zoom: a disc's radius is its point's
// distance to its SPLAT_NEIGHBOURS-th neighbour once the engine has it (gls_core::splat_radius;
// the sampling of a scan varies too much over a fragment for one size), about one typical point
// spacing until then, never less than `minSize` pixels; the shading optionally scaled by
// Radiance Scaling (render/radiance-glsl.ts: object space from κ·t here, screen space through
// radiance-pass.ts's normal pass). The curvature colouring is app/colormap.ts's diverging map, as the
// analysis view's legend shows it (render/colormap-glsl.ts).
import * as THREE from 'three';
import { GLSL_DIVERGING } from '../colormap-glsl';
import { GLSL_RADIANCE } from '../radiance-glsl';
import { GLSL_NORMAL_PASS_OUTPUT, radianceUniforms } from '../radiance-pass';

const vertexShader = /* glsl */ `
uniform float spacing;
uniform float pxScale;
uniform float minSize;
uniform float maxSize;
uniform float useKt;
uniform float ktRange;
uniform float useRadius;
uniform float radiusScale;
attribute float kt;
attribute float radius;
attribute float hl;
attribute float mk;
uniform float useMarks;
uniform float rsMode;
uniform float rsGamma;
varying float vShade;
varying vec3 vColor;
varying float vUseColor;
varying vec3 vNormal;
varying float vDepth;
varying float vScale;
varying float vHalf;
${GLSL_DIVERGING}
${GLSL_RADIANCE}
void main() {
  // GLS aid: κ·t on the diverging map (blue convex, orange concave), ±ktRange at its ends,
  // the undefined colour where there is no fit
  vUseColor = useKt;
  if (useKt > 0.5) {
    if (abs(kt) > 1e6) {
      vColor = UNDEFINED_COLOR;
    } else {
      vColor = divergingColor(0.5 + 0.5 * clamp(kt / ktRange, -1.0, 1.0));
    }
  }
  // the similarity query's highlighted points (magenta, over either colouring)
  if (hl > 0.5) {
    vUseColor = 1.0;
    vColor = vec3(0.95, 0.1, 0.85);
  }
  // the continuity marks (the manipulation panes): a line's points orange, the skin patch cyan
  if (useMarks > 0.5 && mk > 0.5) {
    vUseColor = 1.0;
    vColor = mk < 1.5 ? vec3(1.0, 0.5, 0.05) : vec3(0.1, 0.85, 0.95);
  }
  vec4 mv = modelViewMatrix * vec4(position, 1.0);
  vec3 n = normalize(normalMatrix * normal);
  vNormal = n;
  float d = dot(n, normalize(-mv.xyz));
  vShade = d >= 0.0 ? 0.35 + 0.65 * d : 0.22 + 0.25 * (-d);
  // Radiance Scaling in object space: κ·t of the fragment's descriptors at the curvature scale
  vScale = rsMode > 0.5 && abs(kt) < 1e6 ? radianceScale(kt, vShade, rsGamma) : 1.0;
  vDepth = -mv.z;
  gl_Position = projectionMatrix * mv;
  #ifndef MESH
  // a disc of the point's own radius (its k-th neighbour's distance) once known, else of the
  // fragment's typical spacing
  float size = useRadius > 0.5 ? 2.0 * RADIUS_FACTOR * radius * radiusScale : SPLAT * spacing;
  gl_PointSize = clamp(size * pxScale / max(-mv.z, 1e-6), minSize, maxSize);
  // a drawn line's points larger (a line is one point wide)
  if (useMarks > 0.5 && mk > 0.5 && mk < 1.5) gl_PointSize = min(max(2.0 * gl_PointSize, 4.0), maxSize);
  // the drawn disc's radius in view units (the pixel clamps included)
  vHalf = 0.5 * gl_PointSize * max(-mv.z, 1e-6) / pxScale;
  #endif
}
`;

const fragmentShader = /* glsl */ `
uniform mat4 projectionMatrix;
uniform vec3 tint;
uniform float opacity;
uniform float rsPass;
varying float vShade;
varying vec3 vColor;
varying float vUseColor;
varying vec3 vNormal;
varying float vDepth;
varying float vScale;
varying float vHalf;
${GLSL_NORMAL_PASS_OUTPUT}
void main() {
  float depth = vDepth;
  #ifdef ROUND
  vec2 c = 2.0 * gl_PointCoord - 1.0;
  // The disc lies in the point's tangent plane: the sprite's pixel at c (view x right, y up)
  // sits at depth offset -(n.x c.x + n.y c.y) / n.z on it, and is kept while inside the disc
  // (an ellipse on screen, flattened as the surface turns away; at most 4:1).
  c.y = -c.y;
  float along = (vNormal.x * c.x + vNormal.y * c.y) / max(abs(vNormal.z), 0.25);
  if (dot(c, c) + along * along > 1.0) discard;
  // depth-correct: the pixel's depth is its tangent-plane point's, so that two surfaces that
  // meet (A and B at their contact) cross where they really do, not where the discs' centres lie
  float nz = vNormal.z >= 0.0 ? max(vNormal.z, 0.25) : min(vNormal.z, -0.25);
  float z = -vDepth - vHalf * (vNormal.x * c.x + vNormal.y * c.y) / nz;
  gl_FragDepth = 0.5 * (projectionMatrix[2][2] * z + projectionMatrix[3][2]) / -z + 0.5;
  depth = -z;
  #endif
  // the screen-space Radiance Scaling's normal pass (render/radiance-pass.ts)
  if (rsPass > 0.5) {
    gl_FragColor = rsNormalOutput(vNormal, vShade, depth);
    return;
  }
  gl_FragColor = vec4((vUseColor > 0.5 ? vColor : tint) * vShade * vScale, opacity);
}
`;

/** Shadow splats: the points dropped vertically onto the ground plane `z = ground`. */
const shadowVertexShader = /* glsl */ `
uniform float ground;
uniform float size;
void main() {
  vec4 w = modelMatrix * vec4(position, 1.0);
  w.z = ground;
  gl_Position = projectionMatrix * viewMatrix * w;
  gl_PointSize = size;
}
`;

const shadowFragmentShader = /* glsl */ `
uniform float opacity;
void main() {
  vec2 c = 2.0 * gl_PointCoord - 1.0;
  float r = dot(c, c);
  if (r > 1.0) discard;
  gl_FragColor = vec4(0.0, 0.0, 0.0, opacity * (1.0 - r));
}
`;

/** |κ·t| at which the curvature colours saturate. */
export const KT_RANGE = 0.3;

/** Neighbours whose farthest sets a point's splat radius (gls_core::splat_radius). */
export const SPLAT_NEIGHBOURS = 6;
/** A splat's radius over its point's radius: a little more than its k-th neighbour's distance. */
const RADIUS_FACTOR = 1.0;

export interface SplatOptions {
  tint: THREE.ColorRepresentation;
  spacing: number;
  opacity?: number;
  minSize?: number;
  /** Round splats (a discard per fragment outside the disc); squares are cheaper. Default true. */
  round?: boolean;
  /** Per-point radii are scaled by this (a pane drawing a uniform subset of the drawn points). */
  radiusScale?: number;
}

export function splatMaterial(o: SplatOptions): THREE.ShaderMaterial {
  const opacity = o.opacity ?? 1;
  return new THREE.ShaderMaterial({
    uniforms: {
      tint: { value: new THREE.Color(o.tint) },
      opacity: { value: opacity },
      spacing: { value: o.spacing },
      pxScale: { value: 500 },
      minSize: { value: o.minSize ?? 2 },
      maxSize: { value: 64 },
      useKt: { value: 0 },
      ktRange: { value: KT_RANGE },
      useRadius: { value: 0 },
      radiusScale: { value: o.radiusScale ?? 1 },
      useMarks: { value: 0 },
      ...radianceUniforms(),
    },
    vertexShader,
    fragmentShader,
    defines: { ...(o.round === false ? {} : { ROUND: 1 }), SPLAT: (o.round === false ? 1.2 : 1.5).toFixed(2), RADIUS_FACTOR: RADIUS_FACTOR.toFixed(2) },
    transparent: opacity < 1,
    depthWrite: opacity >= 1,
  });
}

/** A mesh's triangles, shaded and coloured as the splats are (per vertex, both sides); it
 * takes the splat material's uniforms, so a pane sets both alike. */
export function meshMaterial(o: { tint: THREE.ColorRepresentation; opacity?: number }): THREE.ShaderMaterial {
  const m = splatMaterial({ tint: o.tint, spacing: 1, opacity: o.opacity, round: false });
  m.defines = { MESH: 1 };
  m.side = THREE.DoubleSide;
  return m;
}

/** Sets a splat material's opacity (and the blending that goes with it). */
export function setOpacity(m: THREE.ShaderMaterial, opacity: number): void {
  if (m.uniforms.opacity.value === opacity) return;
  m.uniforms.opacity.value = opacity;
  m.transparent = opacity < 1;
  m.depthWrite = opacity >= 1;
  m.needsUpdate = true;
}

/** Pixels per world unit at distance 1 for a view `heightPx` tall with vertical field of view `fovDeg`. */
export function pixelScale(heightPx: number, fovDeg: number): number {
  return heightPx / (2 * Math.tan((fovDeg * Math.PI) / 360));
}

export function shadowMaterial(): THREE.ShaderMaterial {
  return new THREE.ShaderMaterial({
    uniforms: { ground: { value: 0 }, size: { value: 4 }, opacity: { value: 0.28 } },
    vertexShader: shadowVertexShader,
    fragmentShader: shadowFragmentShader,
    transparent: true,
    depthWrite: false,
  });
}
