// The scene document as TypeScript sees it. The definition is the Rust crate `pharos-scene`
// (crates/pharos-scene/src/doc.rs); these types mirror it for the compiler only. Every document
// the app reads or writes goes through `SceneFormat.normalize` (the same Rust code, as wasm), so
// the app and the server accept and reject the same documents (tests/scene-docs/).

/** 4×4 rigid transform, row-major, fragment coordinates to the world. */
export type Matrix = number[];

export const IDENTITY: Matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

export interface SceneFragment {
  id: string;
  /** SHA-256 of the PLY bytes (GET /api/fragments/{hash}). */
  hash: string;
  name: string;
  points: number;
  hasColor: boolean;
  hasNormals: boolean;
  pose: Matrix;
}

export interface SceneAnchor {
  fragment: string;
  point: number;
}

export interface ScenePair {
  id: number;
  left: SceneAnchor | null;
  right: SceneAnchor | null;
}

export interface ScenePairing {
  id: string;
  pairs: ScenePair[];
  validated: boolean;
  result?: Matrix;
}

export interface SceneGroup {
  id: string;
  fragments: string[];
}

export interface SceneHistoryEntry {
  op: 'join' | 'ungroup';
  group: string;
  fragments: string[];
  pairing?: string;
}

export interface SceneDocument {
  formatVersion: number;
  title: string;
  fragments: SceneFragment[];
  pairings: ScenePairing[];
  groups: SceneGroup[];
  history: SceneHistoryEntry[];
  analysis: { scales: number[] };
  reference?: { poses: Record<string, Matrix> };
  /** Open object of view settings (camera, colouring, …). */
  view: Record<string, unknown>;
}

/** The wasm side of pharos-scene (engine/scene-format.ts). */
export interface SceneFormat {
  /** The formatVersion this build writes. */
  version: number;
  /** Parse, migrate, validate; the normalised JSON. Throws an Error saying where and what. */
  normalize(json: string): string;
}

/** Parses and normalises a document of any known version; throws on an invalid one. */
export function readDocument(format: SceneFormat, json: string): SceneDocument {
  return JSON.parse(format.normalize(json)) as SceneDocument;
}

/** The normalised JSON text of a document (what is compared, stored and sent). */
export function writeDocument(format: SceneFormat, doc: SceneDocument): string {
  return format.normalize(JSON.stringify(doc));
}

/** Row-major 4×4 from a unit quaternion (x, y, z, w) and a translation. */
export function matrixFromPose(rotation: readonly number[], translation: readonly number[]): Matrix {
  const [x, y, z, w] = rotation;
  const [tx, ty, tz] = translation;
  return [
    1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w), tx,
    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w), ty,
    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y), tz,
    0, 0, 0, 1,
  ];
}

/** Unit quaternion (x, y, z, w) and translation of a row-major rigid 4×4. */
export function poseFromMatrix(m: Matrix): { rotation: [number, number, number, number]; translation: [number, number, number] } {
  const [m00, m01, m02, tx, m10, m11, m12, ty, m20, m21, m22, tz] = m;
  const trace = m00 + m11 + m22;
  let x: number, y: number, z: number, w: number;
  if (trace > 0) {
    const s = Math.sqrt(trace + 1) * 2;
    w = s / 4;
    x = (m21 - m12) / s;
    y = (m02 - m20) / s;
    z = (m10 - m01) / s;
  } else if (m00 > m11 && m00 > m22) {
    const s = Math.sqrt(1 + m00 - m11 - m22) * 2;
    w = (m21 - m12) / s;
    x = s / 4;
    y = (m01 + m10) / s;
    z = (m02 + m20) / s;
  } else if (m11 > m22) {
    const s = Math.sqrt(1 + m11 - m00 - m22) * 2;
    w = (m02 - m20) / s;
    x = (m01 + m10) / s;
    y = s / 4;
    z = (m12 + m21) / s;
  } else {
    const s = Math.sqrt(1 + m22 - m00 - m11) * 2;
    w = (m10 - m01) / s;
    x = (m02 + m20) / s;
    y = (m12 + m21) / s;
    z = s / 4;
  }
  return { rotation: [x, y, z, w], translation: [tx, ty, tz] };
}
