// The analysis view's point material: discs in each point's tangent plane (an ellipse on
// screen, at most 4:1, as on the reassembly page), about one and a half typical spacings across
// and never under the fixed size the view gives (`minSize` pixels), so the surface reads as
// closed; in their per-point colours passed through unconverted (the colour maps, the legend
// and the pixels the tests read agree), optionally under Radiance Scaling (render/radiance-glsl.ts): object space
// from the `kt` attribute (κ·t at the view's scale, attached by the renderer), or screen space
// through render/radiance-pass.ts's normal pass. The incidence term δ is the shading colouring's
// fixed head light, 0.3 + 0.7 |n·l| (renderer.ts `shade`).
import * as THREE from 'three';
import { GLSL_RADIANCE } from '../radiance-glsl';
import { GLSL_NORMAL_PASS_OUTPUT, radianceUniforms } from '../radiance-pass';

/** The shading colouring's light direction (world space, unit). */
export const HEAD_LIGHT: readonly [number, number, number] = [0.3, 0.55, 0.78];

const vertexShader = /* glsl */ `
uniform float minSize;
uniform float spacing;
uniform float pxScale;
uniform vec3 light;
uniform float rsMode;
uniform float rsGamma;
attribute vec3 color;
attribute float kt;
varying vec3 vColor;
varying vec3 vNormal;
varying float vDelta;
varying float vDepth;
${GLSL_RADIANCE}
void main() {
  vDelta = 0.3 + 0.7 * abs(dot(normal, light));
  float scale = rsMode > 0.5 && abs(kt) < 1e6 ? radianceScale(kt, vDelta, rsGamma) : 1.0;
  vColor = color * scale;
  vNormal = normalize(normalMatrix * normal);
  vec4 mv = modelViewMatrix * vec4(position, 1.0);
  vDepth = -mv.z;
  gl_Position = projectionMatrix * mv;
  gl_PointSize = clamp(1.5 * spacing * pxScale / max(-mv.z, 1e-6), minSize, 64.0);
}
`;

const fragmentShader = /* glsl */ `
uniform float rsPass;
varying vec3 vColor;
varying vec3 vNormal;
varying float vDelta;
varying float vDepth;
${GLSL_NORMAL_PASS_OUTPUT}
void main() {
  // the disc in the point's tangent plane (render/reassembly/points-material.ts)
  vec2 c = 2.0 * gl_PointCoord - 1.0;
  c.y = -c.y;
  float along = (vNormal.x * c.x + vNormal.y * c.y) / max(abs(vNormal.z), 0.25);
  if (dot(c, c) + along * along > 1.0) discard;
  gl_FragColor = rsPass > 0.5 ? rsNormalOutput(vNormal, vDelta, vDepth) : vec4(vColor, 1.0);
}
`;

/** Discs of `spacing` (world units: the fragment's typical spacing), at least `minSize` device
 * pixels; `pxScale` (pixels per world unit at distance 1) is set per frame. */
export function analysisPointsMaterial(minSize: number, spacing: number): THREE.ShaderMaterial {
  return new THREE.ShaderMaterial({
    uniforms: { minSize: { value: minSize }, spacing: { value: spacing }, pxScale: { value: 500 }, light: { value: new THREE.Vector3(...HEAD_LIGHT) }, ...radianceUniforms() },
    vertexShader,
    fragmentShader,
  });
}
