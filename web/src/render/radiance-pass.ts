// Screen-space Radiance Scaling: draws a scene as usual into a colour target, draws it again
// with its point materials writing the view-space normal, the light's incidence term and the
// depth (`rsPass` = 1, see `radianceUniforms`), then composes on the canvas: each pixel's colour
// times σ(k, δ) (radiance-glsl.ts), k from the divergence of the normal field measured by a Sobel
// stencil of radius RS_RADIUS_PX device pixels, a fixed size on the screen, so zooming in brings
// finer features into it. A neighbour off the surface (the background, or a depth more than
// RS_DEPTH_JUMP of the pixel's own away: another surface) takes the pixel's own normal, so
// silhouettes do not read as creases. Objects whose material has no `rsPass` uniform (markers,
// ground, shadows) are left out of the normal pass and keep their colours.
//
// Eye-dome lighting (Boucheny 2009, as in Potree and CloudCompare) composes in the same pass:
// a surface pixel is darkened by exp(−EDL_K·edl·r), r the mean over 8 neighbours at EDL_RADIUS_PX
// of max(0, log₂ z − log₂ z'), z its depth and z' the neighbour's (the background counts as far):
// edges where a nearer surface passes in front, rims and the fracture's steps, outlined by depth.
//
// The normal target is half-float when the GPU can render to it (EXT_color_buffer_float or
// _half_float, WebGL 2); otherwise bytes, where the depth saturates: no depth test at
// silhouettes then, only the background's.
import * as THREE from 'three';
import type { RadianceScaling } from '../app/radiance';
import { GLSL_RADIANCE } from './radiance-glsl';

/** Radius of the curvature stencil, in device pixels. */
export const RS_RADIUS_PX = 3;
/** A neighbour this much farther or nearer (relative depth) lies on another surface. */
const RS_DEPTH_JUMP = 0.02;
/** Eye-dome lighting's neighbourhood radius (device pixels) and response scale. */
const EDL_RADIUS_PX = 1.5;
const EDL_K = 40;

/** Eye-dome lighting's strength when it is on (the `edl` of RadiancePass.render). */
export const EYE_DOME_STRENGTH = 1;

/**
 * Draws `scene` through `camera` as a view's display settings ask: through the screen pass
 * (`pass()`, made on first use by the caller) when screen-space Radiance Scaling or eye-dome
 * lighting is on, else a plain render; `width` × `height` as RadiancePass.render takes them.
 */
export function drawShaded(
  renderer: THREE.WebGLRenderer,
  pass: () => RadiancePass,
  scene: THREE.Scene,
  camera: THREE.Camera,
  o: { radiance: RadianceScaling; eyeDome: boolean; width?: number; height?: number },
): void {
  const rs = o.radiance;
  const screen = rs.on && rs.mode === 'screen';
  if (!screen && !o.eyeDome) {
    renderer.render(scene, camera);
    return;
  }
  pass().render(scene, camera, { gamma: screen ? rs.strength : 0, edl: o.eyeDome ? EYE_DOME_STRENGTH : 0, width: o.width, height: o.height });
}

/** Uniforms a point material takes to join Radiance Scaling: `rsMode` 0 off, 1 object space
 * (κ·t from its `kt` attribute); `rsGamma` the strength; `rsPass` 1 in the normal pass. */
export function radianceUniforms(): Record<string, THREE.IUniform> {
  return { rsMode: { value: 0 }, rsGamma: { value: 1 }, rsPass: { value: 0 } };
}

/** What a point material's fragment shader writes in the normal pass: the view-space normal
 * turned to the eye (x, y), the incidence term and the depth (0 alpha is the background). */
export const GLSL_NORMAL_PASS_OUTPUT = /* glsl */ `
vec4 rsNormalOutput(vec3 n, float delta, float depth) {
  vec3 f = n.z < 0.0 ? -n : n;
  return vec4(0.5 * f.xy + 0.5, delta, max(depth, 1.0 / 255.0));
}
`;

const composeVertex = /* glsl */ `
varying vec2 vUv;
void main() {
  vUv = uv;
  gl_Position = vec4(position.xy, 0.0, 1.0);
}
`;

const composeFragment = /* glsl */ `
uniform sampler2D colorMap;
uniform sampler2D normalMap;
uniform vec2 stencil;
uniform float gamma;
uniform vec2 edlStep;
uniform float edl;
varying vec2 vUv;
${GLSL_RADIANCE}
vec4 at(vec2 uv) { return texture2D(normalMap, uv); }
vec2 normalAt(vec4 c) { return 2.0 * c.xy - 1.0; }
// a neighbour's normal, or the centre's when it lies off the centre's surface
vec2 near(vec2 uv, vec4 centre) {
  vec4 c = at(uv);
  #ifdef RS_BYTES
  bool same = c.a > 0.0;
  #else
  bool same = c.a > 0.0 && abs(c.a - centre.a) < ${RS_DEPTH_JUMP.toFixed(3)} * centre.a;
  #endif
  return normalAt(same ? c : centre);
}
// eye-dome lighting's shade of a surface pixel (1 without depths: the byte target)
float edlShade(vec4 centre) {
  #ifdef RS_BYTES
  return 1.0;
  #else
  float lc = log2(centre.a);
  float r = 0.0;
  for (int k = 0; k < 8; k++) {
    float a = 0.7853981634 * float(k);
    vec4 q = at(vUv + vec2(cos(a), sin(a)) * edlStep);
    if (q.a > 0.0) r += max(0.0, lc - log2(q.a));
  }
  return exp(-${EDL_K.toFixed(1)} * edl * r / 8.0);
  #endif
}
void main() {
  vec4 colour = texture2D(colorMap, vUv);
  vec4 centre = at(vUv);
  if (centre.a <= 0.0) { gl_FragColor = colour; return; }
  vec2 dx = vec2(stencil.x, 0.0), dy = vec2(0.0, stencil.y);
  vec2 ne = near(vUv + dx + dy, centre), e = near(vUv + dx, centre), se = near(vUv + dx - dy, centre);
  vec2 nw = near(vUv - dx + dy, centre), w = near(vUv - dx, centre), sw = near(vUv - dx - dy, centre);
  vec2 n = near(vUv + dy, centre), s = near(vUv - dy, centre);
  // Sobel sums: 8 R ∂n_x/∂x and 8 R ∂n_y/∂y; the mean curvature in pixels⁻¹ is div n / 2, times
  // the stencil radius R: (Sx + Sy) / 16
  float sx = (ne.x + 2.0 * e.x + se.x) - (nw.x + 2.0 * w.x + sw.x);
  float sy = (nw.y + 2.0 * n.y + ne.y) - (sw.y + 2.0 * s.y + se.y);
  float c = (sx + sy) / 16.0;
  float shade = edl > 0.0 ? edlShade(centre) : 1.0;
  gl_FragColor = vec4(colour.rgb * radianceScale(c, centre.b, gamma) * shade, colour.a);
}
`;

export class RadiancePass {
  private readonly colour: THREE.WebGLRenderTarget;
  private readonly normals: THREE.WebGLRenderTarget;
  private readonly quad: THREE.Mesh;
  private readonly quadScene = new THREE.Scene();
  private readonly quadCamera = new THREE.Camera();
  private readonly material: THREE.ShaderMaterial;
  /** The normal target holds bytes (no float render targets on this GPU). */
  private readonly bytes: boolean;

  constructor(private readonly renderer: THREE.WebGLRenderer) {
    const ext = renderer.extensions;
    this.bytes = !(ext.has('EXT_color_buffer_float') || ext.has('EXT_color_buffer_half_float'));
    this.colour = new THREE.WebGLRenderTarget(1, 1, { depthBuffer: true });
    this.normals = new THREE.WebGLRenderTarget(1, 1, { depthBuffer: true, type: this.bytes ? THREE.UnsignedByteType : THREE.HalfFloatType, minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter });
    this.material = new THREE.ShaderMaterial({
      uniforms: { colorMap: { value: this.colour.texture }, normalMap: { value: this.normals.texture }, stencil: { value: new THREE.Vector2() }, gamma: { value: 1 }, edlStep: { value: new THREE.Vector2() }, edl: { value: 0 } },
      vertexShader: composeVertex,
      fragmentShader: composeFragment,
      defines: this.bytes ? { RS_BYTES: 1 } : {},
      depthTest: false,
      depthWrite: false,
    });
    this.quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), this.material);
    this.quad.frustumCulled = false;
    this.quadScene.add(this.quad);
  }

  /** Draws `scene` through `camera` on the canvas, in the renderer's viewport (and scissor),
   * with screen-space Radiance Scaling of enhancement `gamma` (0: none) and eye-dome lighting
   * of strength `edl` (0: none, the default); `width` × `height` is the viewport's size in
   * device pixels (default: the whole drawing buffer). */
  render(scene: THREE.Scene, camera: THREE.Camera, o: { gamma: number; edl?: number; width?: number; height?: number }): void {
    const { gamma, edl = 0, width, height } = o;
    const r = this.renderer;
    const size = r.getDrawingBufferSize(new THREE.Vector2());
    const w = Math.max(1, width ?? size.x), h = Math.max(1, height ?? size.y);
    if (this.colour.width !== w || this.colour.height !== h) {
      this.colour.setSize(w, h);
      this.normals.setSize(w, h);
    }
    // the clear colour as the canvas shows it (a render target is cleared in the working colour
    // space, the canvas in the output's, and the composition copies the target as is)
    const clear = r.getClearColor(new THREE.Color());
    const alpha = r.getClearAlpha();
    const shown = clear.getRGB({ r: 0, g: 0, b: 0 }, r.outputColorSpace);
    r.setClearColor(new THREE.Color().setRGB(shown.r, shown.g, shown.b, THREE.LinearSRGBColorSpace), alpha);
    r.setRenderTarget(this.colour);
    r.render(scene, camera);

    // the normal pass: only the joined materials, on a transparent black background
    const hidden: THREE.Object3D[] = [];
    const joined: THREE.IUniform[] = [];
    scene.traverseVisible((o) => {
      const m = (o as THREE.Mesh).material as THREE.ShaderMaterial | undefined;
      if (!m || Array.isArray(m)) return;
      if (m.uniforms?.rsPass) joined.push(m.uniforms.rsPass);
      else hidden.push(o);
    });
    for (const o of hidden) o.visible = false;
    for (const u of joined) u.value = 1;
    r.setClearColor(0x000000, 0);
    r.setRenderTarget(this.normals);
    r.render(scene, camera);
    r.setClearColor(clear, alpha);
    for (const u of joined) u.value = 0;
    for (const o of hidden) o.visible = true;

    r.setRenderTarget(null);
    this.material.uniforms.stencil.value.set(RS_RADIUS_PX / w, RS_RADIUS_PX / h);
    this.material.uniforms.gamma.value = gamma;
    this.material.uniforms.edlStep.value.set(EDL_RADIUS_PX / w, EDL_RADIUS_PX / h);
    this.material.uniforms.edl.value = edl;
    r.render(this.quadScene, this.quadCamera);
  }

  dispose(): void {
    this.colour.dispose();
    this.normals.dispose();
    this.material.dispose();
    this.quad.geometry.dispose();
  }
}
