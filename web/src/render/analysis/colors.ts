// Colours shared by the renderer and the tests (the e2e tests count pixels that differ from
// BACKGROUND, and look for HIGHLIGHT pixels: app/colormap.ts HIGHLIGHT_RGB).
export const BACKGROUND = 0x0b0f14;
export const POINT_BASE = [0.55, 0.78, 0.95] as const;
/** The picked point's marker. */
export const MARKER_PICKED = 0xff2626;
/** The similarity query's point, when it is not the picked one. */
export const MARKER_QUERY = 0xffd21f;
/** The fitted sphere at the current scale. */
export const SPHERE = 0x3ee86a;
/** The neighbourhood ball of radius t. */
export const NEIGHBOURHOOD = 0x58a6ff;
