// GLSL of Radiance Scaling (Vergne et al., "Radiance Scaling for Versatile Surface Enhancement",
// I3D 2010), shared by both pages' point materials and the screen-space pass (radiance-pass.ts).
//
// The reflected radiance L of a pixel is multiplied by σ(k, δ), k ∈ [-1, 1] the curvature
// (> 0 convex) mapped by tanh, δ ∈ [0, 1] the light's incidence term, γ the enhancement:
//
//   σ(k, δ) = (α e + δ (1 − α − α e)) / (α + δ (e − α − α e)),   e = exp(−γ k)
//
// so that σ = 1 on flat parts (k = 0) and where δ = α, σ = e^{γk} where fully lit and e^{−γk}
// where unlit: convex parts get more contrast (lit brighter, grazing darker) and concave ones
// less, which makes ridges, grooves and fracture edges stand out while the lighting stays
// recognisable. α = 1/2 (the paper's usual choice).
//
// The curvature fed to k is dimensionless: κ·t (GLS, scale t) in object space, or in screen
// space (κ in pixels⁻¹) times the neighbourhood's radius in pixels; RS_SATURATION of it maps to
// tanh(1).

/** The dimensionless curvature at which k = tanh(1). */
export const RS_SATURATION = 0.3;

export const GLSL_RADIANCE = /* glsl */ `
#define RS_SATURATION ${RS_SATURATION.toFixed(3)}
float rsTanh(float x) {
  float e = exp(-2.0 * clamp(x, -10.0, 10.0));
  return (1.0 - e) / (1.0 + e);
}
/** σ(k, δ) for a dimensionless curvature c (κ·t) and incidence term delta, enhancement gamma. */
float radianceScale(float c, float delta, float gamma) {
  const float alpha = 0.5;
  float k = rsTanh(c / RS_SATURATION);
  float e = exp(-gamma * k);
  float d = clamp(delta, 0.0, 1.0);
  return (alpha * e + d * (1.0 - alpha - alpha * e)) / (alpha + d * (e - alpha - alpha * e));
}
`;
