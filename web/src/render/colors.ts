// Colours shared by the renderer and the tests (the e2e test counts pixels that differ
// from BACKGROUND).
export const BACKGROUND = 0x0b0f14;
export const POINT_BASE = [0.55, 0.78, 0.95] as const;
