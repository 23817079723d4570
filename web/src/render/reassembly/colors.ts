// Colours of the reassembly views (the pane chrome in style.css uses the same values).

/** Background of the panes (a touch lighter than the analysis view's, so panes read as tiles). */
export const REASSEMBLY_BACKGROUND = 0x10161e;

export const TINT = {
  /** A, the left pane's object (fixed in the result). */
  a: 0xe3cfa6,
  /** B, the right pane's object (moved onto A). */
  b: 0x9cc3f0,
  /** B's snap preview in Direct mode (semi-transparent). */
  ghost: 0x8fe39a,
  contact: 0xffd400,
  ground: 0x1b2430,
};

/** Touch radius of a marker, CSS pixels (the marker's drawn radius is 13 px). */
export const MARKER_RADIUS_PX = 16;

/** The colour of pair `id`'s markers (the same on both sides): hues spread by the golden angle. */
export function markerColor(id: number): string {
  return `hsl(${Math.round((id * 137.508) % 360)}, 85%, 58%)`;
}
