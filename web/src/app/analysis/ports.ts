// Interfaces between layers that are not state: implemented by one layer, handed to another by
// the composition root (analysis/main.ts), so that neither imports the other.
import type { Vec3 } from './state';

/** A point of a fragment under a screen position. */
export interface PickHit {
  fragmentId: string;
  index: number;
  position: Vec3;
}

/** Implemented by the renderer; used by the gestures. Client (CSS pixel) coordinates. */
export interface Picker {
  pick(clientX: number, clientY: number): PickHit | null;
  /** World units per CSS pixel at the orbit centre (for panning). */
  worldPerPixel(): number;
}

/** A file chosen or dropped by the user (the subset of the DOM's File the app needs). */
export interface UserFile {
  readonly name: string;
  arrayBuffer(): Promise<ArrayBuffer>;
}

/** Implemented by the controller; used by the DOM panels for what is not a state change. */
export interface Actions {
  importFile(file: UserFile): void;
  cancelAnalysis(): void;
  rerunAnalysis(): void;
}
