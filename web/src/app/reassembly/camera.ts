// The cameras of the reassembly panes: an orbit around a target (world z up) at a distance in
// units of the shown object's radius; framing a pane's object, orbit limits and the pan that
// keeps the content under the finger.
import { membersOf, type Doc } from './doc';
import { apply, type Matrix, type Vec3 } from './math';
import type { FragmentMeta, PaneView, ReassemblyState, Side } from './state';

export interface CameraState {
  /** Orbit angles around the target (world z is up), radians. */
  yaw: number;
  pitch: number;
  /** Distance from the target as a multiple of the shown object's radius. */
  distance: number;
  /** The orbit centre in world coordinates. */
  target: Vec3;
}

/** The panes' vertical field of view, degrees (render uses the same). */
export const FOV_DEG = 40;
export const PITCH_LIMIT = Math.PI / 2 - 0.02;

export function defaultCamera(target: Vec3 = [0, 0, 0]): CameraState {
  return { yaw: -Math.PI / 2, pitch: 0.3, distance: 2.8, target };
}

/** Centre (world) and radius of the fragments `members` at their current poses. */
export function bounds(state: ReassemblyState, members: string[], poses: Record<string, Matrix> = state.doc.poses): { center: Vec3; radius: number } {
  const metas = members.map((m) => state.fragments.find((f) => f.id === m)).filter((f): f is FragmentMeta => f !== undefined);
  if (metas.length === 0) return { center: [0, 0, 0], radius: 1 };
  const centres = metas.map((f) => apply(poses[f.id] ?? f.startPose, f.centroid));
  let total = 0;
  const c: Vec3 = [0, 0, 0];
  metas.forEach((f, k) => {
    for (let i = 0; i < 3; i++) c[i] += centres[k][i] * f.count;
    total += f.count;
  });
  for (let i = 0; i < 3; i++) c[i] /= Math.max(total, 1);
  let radius = 0;
  metas.forEach((f, k) => {
    radius = Math.max(radius, Math.hypot(centres[k][0] - c[0], centres[k][1] - c[1], centres[k][2] - c[2]) + f.diag / 2);
  });
  return { center: c, radius: Math.max(radius, 1e-6) };
}

/** The camera framing a pane's object: target on its centre. */
export function frameView(state: ReassemblyState, view: PaneView, doc: Doc): CameraState {
  const side: Side = view === 'result' ? 'left' : view;
  const f = doc.panes[side];
  const prev = state.cameras[view];
  if (f === null) return prev;
  return { ...defaultCamera(bounds(state, membersOf(doc, f), doc.poses).center), yaw: prev.yaw, pitch: prev.pitch };
}

/** The state with view `view`'s camera replaced by `f` of it. */
export function withCamera(state: ReassemblyState, view: PaneView, f: (c: CameraState) => CameraState): ReassemblyState {
  return { ...state, cameras: { ...state.cameras, [view]: f(state.cameras[view]) } };
}

/** The radius of the object a view shows (what camera distances are multiples of). */
export function viewRadius(state: ReassemblyState, view: PaneView): number {
  const side: Side = view === 'result' ? 'left' : view;
  const f = state.doc.panes[side];
  if (f === null) return 1;
  return bounds(state, membersOf(state.doc, f)).radius;
}

/** Pans view `view` by a drag of `fx`, `fy` (fractions of the view's height). */
export function pan(state: ReassemblyState, view: PaneView, fx: number, fy: number): ReassemblyState {
  if (!Number.isFinite(fx) || !Number.isFinite(fy)) return state;
  const radius = viewRadius(state, view);
  return withCamera(state, view, (c) => {
    const h = 2 * c.distance * radius * Math.tan((FOV_DEG * Math.PI) / 360);
    const right: Vec3 = [-Math.sin(c.yaw), Math.cos(c.yaw), 0];
    const up: Vec3 = [-Math.sin(c.pitch) * Math.cos(c.yaw), -Math.sin(c.pitch) * Math.sin(c.yaw), Math.cos(c.pitch)];
    // Content follows the finger: the target moves the other way.
    const t: Vec3 = [0, 1, 2].map((i) => c.target[i] - fx * h * right[i] + fy * h * up[i]) as Vec3;
    return { ...c, target: t };
  });
}
