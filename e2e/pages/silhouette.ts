// Holes in a drawn surface: the background pixels of a picture that the outside cannot reach.
// The outside is the background connected (4-neighbours) to the picture's border; what is left
// is the silhouette, and its background pixels are the holes (the speckle between splats).
import type { PNG } from 'pngjs';

/** Pixel `i` of `png` is within `tolerance` of colour `c` (absolute differences summed over RGB). */
export function nearColour(png: PNG, i: number, c: { r: number; g: number; b: number }, tolerance: number): boolean {
  const d = png.data;
  return Math.abs(d[4 * i] - c.r) + Math.abs(d[4 * i + 1] - c.g) + Math.abs(d[4 * i + 2] - c.b) <= tolerance;
}

export interface Holes {
  /** Background pixels inside the silhouette. */
  holes: number;
  /** Pixels of the silhouette, holes included. */
  silhouette: number;
}

/** The holes of `png` whose background is `bg` (a pixel within `tolerance`, summed over RGB). */
export function silhouetteHoles(png: PNG, bg: { r: number; g: number; b: number }, tolerance = 24): Holes {
  const { width: w, height: h } = png;
  const background = new Uint8Array(w * h);
  for (let i = 0; i < w * h; i++) background[i] = nearColour(png, i, bg, tolerance) ? 1 : 0;
  const outside = new Uint8Array(w * h);
  const stack: number[] = [];
  const push = (i: number) => {
    if (background[i] && !outside[i]) {
      outside[i] = 1;
      stack.push(i);
    }
  };
  for (let x = 0; x < w; x++) {
    push(x);
    push((h - 1) * w + x);
  }
  for (let y = 0; y < h; y++) {
    push(y * w);
    push(y * w + w - 1);
  }
  while (stack.length > 0) {
    const i = stack.pop() as number;
    const x = i % w;
    if (x > 0) push(i - 1);
    if (x < w - 1) push(i + 1);
    if (i >= w) push(i - w);
    if (i < (h - 1) * w) push(i + w);
  }
  let holes = 0;
  let silhouette = 0;
  for (let i = 0; i < w * h; i++) {
    if (outside[i]) continue;
    silhouette++;
    holes += background[i];
  }
  return { holes, silhouette };
}
