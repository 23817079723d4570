// The reassembly workflow (`/`, and share links of reassembly scenes): builds the workflow's
// store, its views and gestures, starts the reassembly engine (an aligner worker and helpers
// that generate the demo statue's fragments), loads the demo or a shared scene's fragments
// (`openScene`), sends every change of the pairs to the aligner (coalesced) and shows the
// answers. reassembly/page.ts installs it with the sharing panel and `window.pharos`.
import { alignRequest } from '../app/reassembly/align';
import { assemblyFiles, zipStored, type ExportFragment } from '../app/reassembly/export';
import type { Matrix, Vec3 } from '../app/reassembly/math';
import { quantile } from '../app/quantile';
import { membersOf, paneObject, type Anchor, type Doc } from '../app/reassembly/doc';
import type { RestoredView } from '../app/reassembly/restore';
import type { ReassemblySnapshot } from '../app/reassembly/snapshot';
import { curvatureSize, type FragmentMeta, type PaneView, type Side } from '../app/reassembly/state';
import { similarMask, similarScales, similarThreshold } from '../app/reassembly/similar';
import { createReassemblyStore, type ReassemblyStore } from '../app/reassembly/commands';
import type { GeneratedFragment } from '../engine/reassembly/protocol';
import { startReassemblyEngine, type AlignAnswer } from '../engine/reassembly/client';
import type { Delivery } from '../engine/coalesce';
import type { AlignRequest } from '../app/reassembly/align';
import { attachClutchMargins, attachPaneGestures, attachStripWheel, attachThumbnail, attachToolbar } from '../input/reassembly/gestures';
import { createReassemblyViews, type FrameStats } from '../render/reassembly/views';
import { createThumbnailer, type Thumbnailer } from '../render/reassembly/thumbnails';
import { createReassemblyLayout, sliderToScale } from '../ui/reassembly/layout';
import { mountFragmentImport } from '../ui/reassembly/import';
import { DEFAULT_POINT_BUDGET, drawOrder, gather, seedOf } from '../app/reassembly/decimate';
import { SPLAT_NEIGHBOURS } from '../render/reassembly/points-material';
import { removalTarget } from '../app/reassembly/assembly';
import { fetchBuiltDemo } from './built-demo';
import { createPropHost, type PropState } from './prop-host';
import './reassembly.css';

/** The alternatives: starts refined and verified once the input settles, and the settling time. */
const HYPOTHESIS_STARTS = 7;
const VERIFY_AFTER_MS = 250;

/** Points per demo fragment: `pharos demo reassembly`'s default, so point indices match it. */
export const DEMO_POINTS = 60_000;

/** What `window.pharos.state()` returns on the reassembly page. */
export interface ReassemblyPageState extends ReassemblySnapshot {
  route: 'reassemble';
  engine: { status: 'starting' | 'ready' | 'error'; version: string | null; error: string | null };
  /** p50 / p95 of the measured result latencies (ms), null before any, and the median of each
   * part: waiting for the aligner (a request in flight), the round trip to the worker, the
   * alignment itself in the worker, and from the reply to the drawn frame. */
  /** The user's session kept on this device (share/device.ts; page.ts adds it), null when none is kept. */
  device?: { state: 'off' | 'saved' | 'error'; saves: number; fragments: number; groups: number; error: string | null } | null;
  /** The point budget per pane (`?budget=N`). */
  budget: number;
  /** The fragments drawn with each point's own splat radius (computed after they open; until
   * then their splats take the fragment's typical spacing). */
  splatRadii: string[];
  /** How the demo statue was last loaded: from the files built with the app (`pharos demo
   * reassembly`) or generated in the browser, and when it was ready (ms since the page's
   * navigation started, the first frame drawn); null before it is ready and once another
   * session replaces it. */
  demo: { from: 'files' | 'generated'; readyMs: number } | null;
  /** The fragments drawn as their mesh's triangles (files with faces whose points fit the budget). */
  meshes: string[];
  /** The fragments whose κ·t at the curvature scale is attached (the curvature colouring and
   * object-space Radiance Scaling show it). */
  curvatureReady: string[];
  /** The frames drawn lately (render/reassembly/views.ts FrameStats): frame times p50 / p95 of
   * the last seconds, points drawn per view, frames drawn. */
  frame: FrameStats;
  /** Every file opened on this page: its fragment (null when it failed), points, and the time
   * from the start of reading it to its fragment prepared for matching (ms). */
  imports: { file: string; fragment: string | null; points: number; normals: 'file' | 'estimated' | null; ms: number; error: string | null }[];
  /** The phone prop (prop-host.ts): the session's code, the phones in it, the latency from a
   * phone's reading to the result pane's frame that drew it. */
  prop: PropState;
  latency: {
    count: number;
    p50: number | null;
    p95: number | null;
    parts: { queueMs: number | null; roundTripMs: number | null; alignMs: number | null; drawMs: number | null; workerWaitMs: number | null };
  };
}

export type ReassemblyViewName = PaneView | 'selection';

/** A fragment loaded into the page: its own coordinates, its pose, its reference pose. */
interface LoadedFragment {
  id: string;
  name: string;
  positions: Float64Array;
  normals: Float64Array;
  pose: Matrix;
  referencePose: Matrix | null;
  source: 'demo' | 'file';
  normalsSource: 'exact' | 'file' | 'estimated';
  format?: string;
  /** A mesh's triangles (3 point indices each), when the file has faces. */
  triangles?: Uint32Array;
}

/** Files larger than this are refused before they are read (the tab must not run out of memory). */
export const MAX_FILE_BYTES = 1 << 30;

/** A file name without its folder and its extension (the fragment's name). */
export function fragmentName(fileName: string): string {
  const base = fileName.split(/[\\/]/).pop() ?? fileName;
  const dot = base.lastIndexOf('.');
  return dot > 0 ? base.slice(0, dot) : base;
}

/** A fragment id from its name (the scene document's id characters), unique among `taken`. */
export function fragmentId(name: string, taken: (id: string) => boolean): string {
  const base = name.replace(/[^A-Za-z0-9._-]+/g, '_').replace(/^[._-]+/, '').slice(0, 60) || 'fragment';
  let id = base;
  for (let k = 2; taken(id); k++) id = `${base}-${k}`;
  return id;
}

/** A shared scene's fragment as a point file. */
export interface SceneFragmentFile {
  id: string;
  name: string;
  points: number;
  /** Given to the parser worker (transferred: detached once opened). */
  bytes: Uint8Array;
  pose: Matrix;
  referencePose: Matrix | null;
  source?: 'demo' | 'file';
  normals?: 'exact' | 'file' | 'estimated';
}

export interface ReassemblyPage {
  /** The workflow's store (the share host captures and restores through it). */
  readonly store: ReassemblyStore;
  /** The scene loaded (the demo or a shared scene) and a first frame drawn. */
  ready(): Promise<void>;
  /** The points of a loaded fragment (float32) and its mesh's triangles (null: none), or null. */
  points(id: string): { positions: Float32Array; normals: Float32Array; triangles: Uint32Array | null } | null;
  /** Loads a shared scene's fragments (a page started with `demo: false`) and its record. */
  openScene(fragments: SceneFragmentFile[], doc: Doc, view: RestoredView): Promise<void>;
  /** Opens files as fragments (replacing the demo when only the demo is shown); resolves when all are loaded or failed. */
  openFiles(files: File[]): Promise<void>;
  /** Shows the demo statue again (the session shown is replaced). */
  showDemo(): void;
  /** Called when the session is replaced by the demo ("Demo"). */
  onDemo(listener: () => void): void;
  /** Reports a problem in the page's alert region. */
  alert(message: string): void;
  /** Says why the scene could not be loaded (a share link that could not be opened). */
  fail(error: string): void;
  /** Where the sharing panel goes. */
  readonly shareParent: HTMLElement;
  state(): ReassemblyPageState;
  screenPosition(view: ReassemblyViewName, fragmentId: string, pointIndex: number): { x: number; y: number } | null;
}

function centroidAndDiag(p: Float64Array): { centroid: Vec3; diag: number } {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  const c = [0, 0, 0];
  const n = p.length / 3;
  for (let i = 0; i < p.length; i += 3)
    for (let k = 0; k < 3; k++) {
      const v = p[i + k];
      c[k] += v;
      if (v < lo[k]) lo[k] = v;
      if (v > hi[k]) hi[k] = v;
    }
  return { centroid: [c[0] / n, c[1] / n, c[2] / n], diag: Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) };
}

const IDENTITY_POSE: Matrix = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

function download(name: string, data: Uint8Array, type: string): void {
  const url = URL.createObjectURL(new Blob([data as BlobPart], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  a.hidden = true;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

export interface ReassemblyPageOptions {
  points?: number;
  workers?: number;
  /** False: no demo, a shared scene is coming (`openScene`). */
  demo?: boolean;
  /** Points drawn per pane (`?budget=N`; app/reassembly/decimate.ts). */
  budget?: number;
}

export function startReassemblyPage(host: HTMLElement, options: ReassemblyPageOptions = {}): ReassemblyPage {
  const store = createReassemblyStore();
  const layout = createReassemblyLayout(host, store);
  const budget = options.budget ?? DEFAULT_POINT_BUDGET;
  const views = createReassemblyViews(layout.panes, store, budget);
  const buffers = new Map<string, { positions: Float32Array; normals: Float32Array; triangles: Uint32Array | null }>();
  const engineState: ReassemblyPageState['engine'] = { status: 'starting', version: null, error: null };
  const imports: ReassemblyPageState['imports'] = [];
  /** Bumped when the session is replaced: work for an older session is dropped. */
  let epoch = 0;
  let demoLoad: ReassemblyPageState['demo'] = null;

  for (const view of ['left', 'right', 'result'] as PaneView[]) attachPaneGestures(layout.panes[view], view, store, views, (side, anchor) => similarQuery(side, anchor));
  layout.onThumbnail((fragment, button) => attachThumbnail(button, fragment, store, layout.strip));
  attachStripWheel(layout.strip);

  // alignment: every change of the input is sent (coalesced); answers are shown if still valid
  const changedAt = new Map<number, { changedAt: number; sentAt: number; repliedAt: number; alignMs: number; waitMs: number }>();
  const parts: { queueMs: number[]; roundTripMs: number[]; alignMs: number[]; drawMs: number[]; workerWaitMs: number[] } = { queueMs: [], roundTripMs: [], alignMs: [], drawMs: [], workerWaitMs: [] };
  const keep = (list: number[], v: number) => {
    list.push(v);
    if (list.length > 1000) list.shift();
  };
  function onAnswer(d: Delivery<AlignRequest, AlignAnswer>): void {
    const { ticket } = d.request;
    if (d.error || !d.result) {
      store.dispatch({ type: 'result/failed', ticket, error: d.error?.message ?? 'no answer' });
      return;
    }
    changedAt.set(ticket.input, { changedAt: d.changedAt, sentAt: d.result.sentAt, repliedAt: d.result.repliedAt, alignMs: d.result.outcome.ms, waitMs: d.result.waitMs });
    store.dispatch({ type: 'result/arrived', ticket, outcome: d.result.outcome });
    if (store.getState().result?.input === ticket.input) views.setContact(ticket.input, d.result.contactA, d.result.contactB);
    // the alternatives are starts of the ICP, verified by contact: not for the continuity path,
    // whose eroded breaks do not touch
    if (!d.request.continuity) verifySoon(d.request);
  }
  // The alternatives (several starts around the taps' pose, each refined and verified,
  // pharos_registration::hypotheses): computed once the input has settled for VERIFY_AFTER_MS,
  // so they never delay the live result of a drag (they take several alignments' time).
  let verifyTimer: ReturnType<typeof setTimeout> | null = null;
  function verifySoon(req: AlignRequest): void {
    if (verifyTimer !== null) clearTimeout(verifyTimer);
    verifyTimer = setTimeout(() => {
      verifyTimer = null;
      const s = store.getState();
      if (s.input !== req.ticket.input || s.result?.input !== req.ticket.input || s.result.hypotheses) return;
      engine.hypotheses(req, HYPOTHESIS_STARTS).then(
        (h) => store.dispatch({ type: 'result/hypotheses', ticket: req.ticket, hypotheses: h }),
        () => undefined,
      );
    }, VERIFY_AFTER_MS);
  }
  const engine = startReassemblyEngine(
    onAnswer,
    () => store.dispatch({ type: 'engine/superseded' }),
    (d) => {
      if (d.result) store.dispatch({ type: 'direct/snapped', seq: d.request.seq, objects: d.request.objects, outcome: d.result });
      else store.dispatch({ type: 'direct/snapped', seq: d.request.seq, objects: d.request.objects, outcome: { transform: d.request.hand, rms: -1, support: 0, snapped: false, dT: 0 } });
    },
  );
  // Direct: every move of the hand goes to the magnet (coalesced like the alignments)
  store.subscribe((s, prev) => {
    const d = s.direct;
    if (!d.on || d.handPose === null || d.seq === prev.direct.seq || d.answered >= d.seq || d.objects === null) return;
    const a = paneObject(s.doc, 'left');
    const b = paneObject(s.doc, 'right');
    if (!a || !b) return;
    engine.snap({ seq: d.seq, objects: d.objects, left: { key: a.key, members: a.members, toFrame: a.toFrame }, right: { key: b.key, members: b.members, toFrame: b.toFrame }, hand: d.handPose }, performance.now());
  });
  attachClutchMargins(layout.clutchMargins, store);
  const prop = createPropHost(store, layout.share);
  views.onHandDrawn((seq) => prop.drawn(seq));
  views.onResultDrawn((input) => {
    const t = changedAt.get(input);
    if (t === undefined) return;
    changedAt.delete(input);
    const now = performance.now();
    keep(parts.queueMs, t.sentAt - t.changedAt);
    keep(parts.roundTripMs, t.repliedAt - t.sentAt);
    keep(parts.alignMs, t.alignMs);
    keep(parts.drawMs, now - t.repliedAt);
    keep(parts.workerWaitMs, t.waitMs);
    store.dispatch({ type: 'result/shown', input, latencyMs: now - t.changedAt });
  });
  // A group that appears in a pane is prepared for matching at once (merging and downsampling
  // its members takes longer than an alignment), not at its first pair.
  const prepared = new Set<string>();
  store.subscribe((s, prev) => {
    if (s.doc === prev.doc || s.status === 'error') return;
    for (const side of ['left', 'right'] as const) {
      const o = paneObject(s.doc, side);
      if (!o || o.members.length < 2 || prepared.has(o.key)) continue;
      prepared.add(o.key);
      engine.prepare({ key: o.key, members: o.members, toFrame: o.toFrame }).catch(() => prepared.delete(o.key));
    }
  });
  store.subscribe((s, prev) => {
    if (s.input === prev.input || s.status === 'error') return;
    const req = alignRequest(s, (f) => buffers.get(f));
    if (req) engine.align(req, performance.now());
  });

  // GLS aid: κ·t at the chosen scale for the fragments in the panes, one request at a time
  // (they share the aligner worker), the latest scale wins.
  const curvatureOf = new Map<string, number>();
  let curvatureBusy = false;
  function updateCurvature(): void {
    const s = store.getState();
    const needed = s.curvature.on || (s.radianceScaling.on && s.radianceScaling.mode === 'object');
    if (curvatureBusy || !needed || s.status !== 'ready') return;
    const shown = (['left', 'right'] as const).flatMap((side) => (s.doc.panes[side] === null ? [] : membersOf(s.doc, s.doc.panes[side] as string)));
    const next = shown.find((f) => curvatureOf.get(f) !== s.curvature.scale);
    if (next === undefined) {
      layout.setCurvatureStatus('');
      return;
    }
    const t = s.curvature.scale;
    curvatureBusy = true;
    layout.setCurvatureStatus(`computing ${next}…`);
    engine.curvature(next, t).then(
      (r) => {
        curvatureOf.set(next, t);
        views.setCurvature(next, r.values);
        curvatureBusy = false;
        updateCurvature();
      },
      (e: unknown) => {
        curvatureBusy = false;
        layout.setCurvatureStatus(`failed: ${e instanceof Error ? e.message : String(e)}`);
      },
    );
  }
  store.subscribe((s, prev) => {
    if (s.curvature !== prev.curvature || s.radianceScaling !== prev.radianceScaling || s.doc.panes !== prev.doc.panes || s.doc.groups !== prev.doc.groups) updateCurvature();
  });

  // GLS aid: the similarity query across fragments. D (gls_core::similarity, box prior over the
  // curvature scale and its neighbours) from the pressed point to every point of both panes'
  // fragments, in the aligner worker; the closest SIMILAR_FRACTION are highlighted in magenta.
  let similarTicket = 0;
  const highlighted = new Set<string>();
  function clearHighlights(): void {
    for (const f of highlighted) views.setSimilar(f, null);
    highlighted.clear();
  }
  function similarQuery(pane: Side, anchor: Anchor): void {
    const s = store.getState();
    if (s.status !== 'ready') return;
    const sides = (['left', 'right'] as const).map((side) => (s.doc.panes[side] === null ? [] : membersOf(s.doc, s.doc.panes[side] as string)));
    const all = [...sides[0], ...sides[1]];
    const ticket = ++similarTicket;
    const base = { pane, fragment: anchor.fragment, point: anchor.point };
    store.dispatch({ type: 'view/similar', similar: { ...base, status: 'computing', count: null, threshold: null, ms: null } });
    engine.similar(anchor.fragment, anchor.point, all, similarScales(s.curvature.scale)).then(
      (r) => {
        const now = store.getState().similar;
        if (ticket !== similarTicket || !now || now.fragment !== anchor.fragment || now.point !== anchor.point) return;
        const threshold = similarThreshold(r.values);
        const count = { left: 0, right: 0 };
        clearHighlights();
        all.forEach((f, k) => {
          const m = similarMask(r.values[k], threshold);
          views.setSimilar(f, m.mask);
          highlighted.add(f);
          count[k < sides[0].length ? 'left' : 'right'] += m.count;
        });
        store.dispatch({ type: 'view/similar', similar: { ...base, status: 'done', count, threshold, ms: r.ms } });
      },
      () => {
        if (ticket === similarTicket && store.getState().similar) store.dispatch({ type: 'view/similar', similar: { ...base, status: 'failed', count: null, threshold: null, ms: null } });
      },
    );
  }
  store.subscribe((s, prev) => {
    if (s.similar === prev.similar) return;
    if (s.similar === null || s.similar.status === 'computing') {
      if (s.similar === null) similarTicket++;
      clearHighlights();
    }
  });

  attachToolbar(layout.buttons, store, {
    sliderToScale: (v) => sliderToScale(v, curvatureSize(store.getState())),
    demo: () => showDemo(),
    pairPhone: () => prop.pair(),
    remove() {
      const f = removalTarget(store.getState().doc);
      if (f !== null) store.dispatch({ type: 'fragment/remove', fragment: f });
    },
    export() {
      const snap = store.snapshot();
      const fragments: ExportFragment[] = snap.fragments.map((f) => ({
        id: f.id,
        name: f.name,
        pose: f.pose,
        referencePose: f.referencePose,
        group: f.group,
        positions: buffers.get(f.id)?.positions ?? new Float32Array(0),
        normals: buffers.get(f.id)?.normals ?? null,
      }));
      download('pharos-assembly.zip', zipStored(assemblyFiles(fragments, snap.groups)), 'application/zip');
    },
  }, layout.curvatureScale);

  /** Resolves once the scene is not loading any more (now, or when it is loaded or failed). */
  function whenLoaded(): Promise<void> {
    return new Promise((resolve) => {
      if (store.getState().status !== 'loading') return resolve();
      const off = store.subscribe((s) => {
        if (s.status === 'loading') return;
        off();
        resolve();
      });
    });
  }

  /** A fragment into the views, the aligner and the strip (the f64 buffers go to the worker). */
  function addFragment(f: LoadedFragment, thumbnailer: Thumbnailer, session = epoch): Promise<void> {
    if (session !== epoch) return Promise.resolve();
    const positions = Float32Array.from(f.positions);
    const normals = Float32Array.from(f.normals);
    buffers.set(f.id, { positions, normals, triangles: f.triangles && f.triangles.length >= 3 ? f.triangles : null });
    const { centroid, diag } = centroidAndDiag(f.positions);
    const count = positions.length / 3;
    const meta: FragmentMeta = { id: f.id, name: f.name, count, centroid, diag, startPose: f.pose, referencePose: f.referencePose, source: f.source, normals: f.normalsSource, format: f.format };
    // a mesh whose points fit the budget is drawn as its triangles (every point, in file order);
    // else a pane draws at most `budget` points (imported files in random order: a prefix is uniform)
    const mesh = f.triangles !== undefined && f.triangles.length >= 3 && count <= budget;
    const drawn = drawOrder(count, budget, f.source === 'file' && !mesh, seedOf(f.id));
    views.addFragment({ id: f.id, positions, normals, drawn, triangles: mesh ? f.triangles : undefined });
    // each drawn point's splat radius, in a worker of its own once the scene has loaded (it would
    // slow the loading down); the views redraw when it comes
    if (!mesh) whenLoaded()
      .then(() => (session === epoch ? engine.splatRadii(gather(positions, drawn, 3), SPLAT_NEIGHBOURS) : null))
      .then(
        (radii) => {
          if (radii !== null && session === epoch) views.setSplatRadii(f.id, radii);
        },
        (e: unknown) => console.warn(`splat radii of ${f.id}: ${e instanceof Error ? e.message : String(e)}`),
      );
    return engine.addFragment(f.id, f.positions, f.normals).then(() => {
      if (session !== epoch) return;
      store.dispatch({ type: 'scene/fragment', fragment: meta });
      const canvas = layout.thumbnailCanvas(f.id);
      if (canvas) thumbnailer.draw(canvas, positions, normals);
    });
  }
  function failed(e: unknown): never {
    store.dispatch({ type: 'scene/failed', error: e instanceof Error ? e.message : String(e) });
    throw e;
  }
  const started = engine.ready.then(
    ({ version, fragments }) => {
      engineState.status = 'ready';
      engineState.version = version;
      return fragments;
    },
    (e: unknown) => {
      engineState.status = 'error';
      engineState.error = e instanceof Error ? e.message : String(e);
      store.dispatch({ type: 'scene/failed', error: engineState.error });
      throw e;
    },
  );
  started.catch(() => undefined);

  /** Forgets every fragment shown (views, buffers, the aligner's): the session is replaced. */
  function clearSession(): void {
    epoch++;
    demoLoad = null;
    for (const f of store.getState().fragments) {
      views.removeFragment(f.id);
      buffers.delete(f.id);
    }
    prepared.clear();
    curvatureOf.clear();
    clearHighlights();
    void engine.reset().catch(() => undefined);
  }

  // the demo statue, fragment by fragment (unless the page opens a shared scene)
  function startDemo(): void {
    const points = options.points ?? DEMO_POINTS;
    const workers = options.workers ?? Math.max(1, Math.min(3, navigator.hardwareConcurrency || 2));
    const session = epoch;
    // The files built with the app at the default size (fetched while the engine starts);
    // generated here otherwise.
    const fetched = points === DEMO_POINTS ? fetchBuiltDemo().catch((e: unknown) => {
      console.warn(`the built demo's scene.json: ${e instanceof Error ? e.message : String(e)}; generating the demo instead`);
      return null;
    }) : Promise.resolve(null);
    started
      .then(async (count) => {
        const built = await fetched;
        if (session !== epoch) return;
        store.dispatch({ type: 'scene/loading', total: built?.fragments.length ?? count });
        const thumbnailer = createThumbnailer();
        const added: Promise<void>[] = [];
        const add = (f: GeneratedFragment) => added.push(addFragment({ id: f.id, name: f.id, positions: f.positions, normals: f.normals, pose: f.pose, referencePose: f.referencePose, source: 'demo', normalsSource: 'exact' }, thumbnailer, session));
        if (built) {
          for (const [k, f] of built.fragments.entries()) {
            const { positions, normals } = await engine.parse(f.file, await built.files[k]);
            if (positions.length !== 3 * points) throw new Error(`the built demo's ${f.file} has ${positions.length / 3} points, not ${points}`);
            add({ id: f.id, positions, normals, pose: f.pose, referencePose: f.referencePose });
          }
          engine.releaseParser();
        } else {
          await engine.generateDemo(count, points, workers, add);
        }
        await Promise.all(added);
        thumbnailer.dispose();
        if (session !== epoch) return;
        store.dispatch({ type: 'scene/ready' });
        await views.firstFrame;
        if (session === epoch) demoLoad = { from: built ? 'files' : 'generated', readyMs: performance.now() };
      })
      .catch((e: unknown) => {
        if (session === epoch) failed(e);
      })
      .catch(() => undefined);
  }
  if (options.demo !== false) startDemo();
  const demoListeners: (() => void)[] = [];
  function showDemo(): void {
    clearSession();
    layout.alert(null);
    startDemo();
    for (const l of demoListeners) l();
  }

  // the user's own files: one fragment per file, parsed in the parser worker one at a time
  let importing: Promise<void> = Promise.resolve();
  function openFiles(files: File[]): Promise<void> {
    importing = importing.then(() => importBatch(files)).catch(() => undefined);
    return importing;
  }
  async function importBatch(files: File[]): Promise<void> {
    await started.catch(() => undefined);
    if (engineState.status !== 'ready') return;
    const onlyDemo = () => store.getState().fragments.every((f) => (f.source ?? 'demo') === 'demo');
    let replace = onlyDemo();
    let session = epoch;
    store.dispatch({ type: 'scene/adding', count: files.length });
    layout.alert(null);
    const errors: string[] = [];
    const thumbnailer = createThumbnailer();
    let left = files.length;
    for (const [k, file] of files.entries()) {
      const key = `${session}:${k}:${file.name}`;
      const t0 = performance.now();
      left--;
      try {
        if (file.size === 0) throw new Error('the file is empty');
        if (file.size > MAX_FILE_BYTES) throw new Error(`${(file.size / 2 ** 30).toFixed(1)} GiB: larger than the ${MAX_FILE_BYTES / 2 ** 30} GiB a fragment file may have here`);
        layout.setProgress(key, `${file.name}: reading`);
        const bytes = new Uint8Array(await file.arrayBuffer());
        layout.setProgress(key, `${file.name}: parsing`);
        const parsed = await engine.parse(file.name, bytes, (stage) => layout.setProgress(key, `${file.name}: ${stage}`));
        const n = parsed.positions.length / 3;
        if (replace) {
          // the first file that opens replaces the demo (a file that fails keeps it)
          clearSession();
          session = epoch;
          replace = false;
          store.dispatch({ type: 'scene/loading', total: left + 1 });
        }
        if (session !== epoch) break;
        layout.setProgress(key, `${file.name}: ${n.toLocaleString('en')} points, preparing for matching`);
        const id = fragmentId(fragmentName(file.name), (x) => store.getState().fragments.some((f) => f.id === x));
        await addFragment(
          { id, name: fragmentName(file.name), positions: parsed.positions, normals: parsed.normals, pose: IDENTITY_POSE, referencePose: null, source: 'file', normalsSource: parsed.normalsSource, format: parsed.format, triangles: parsed.triangles },
          thumbnailer,
          session,
        );
        const ms = performance.now() - t0;
        imports.push({ file: file.name, fragment: id, points: n, normals: parsed.normalsSource, ms, error: null });
        layout.setProgress(key, null);
      } catch (e) {
        const m = e instanceof Error ? e.message : String(e);
        const error = m.startsWith(file.name) ? m : `${file.name}: ${m}`;
        errors.push(error);
        imports.push({ file: file.name, fragment: null, points: 0, normals: null, ms: performance.now() - t0, error });
        layout.setProgress(key, `${file.name}: not opened`, true);
        store.dispatch({ type: 'scene/skipped' });
      }
    }
    thumbnailer.dispose();
    engine.releaseParser();
    if (errors.length > 0) layout.alert(`Could not open ${errors.length === 1 ? 'a file' : `${errors.length} files`}: ${errors.join(' · ')}`);
    if (session === epoch) store.dispatch({ type: 'scene/ready' });
  }
  mountFragmentImport(layout.fileInput, (files) => void openFiles(files));

  async function openScene(fragments: SceneFragmentFile[], doc: Doc, view: RestoredView): Promise<void> {
    await started;
    const have = store.getState().fragments;
    if (have.length > 0) {
      // The same scene again (a conflict resolved with their version): only the record changes.
      const same = have.length === fragments.length && fragments.every((f) => have.some((h) => h.id === f.id && h.count === f.points));
      if (!same) throw new Error('this page already shows other fragments: open the link in a new tab');
      store.dispatch({ type: 'scene/restore', doc, view });
      return;
    }
    try {
      store.dispatch({ type: 'scene/loading', total: fragments.length });
      const thumbnailer = createThumbnailer();
      // the bytes go to the parser (transferred); a copy only for bytes that serve two fragments
      for (const f of fragments) {
        const bytes = fragments.filter((g) => g.bytes === f.bytes).length > 1 ? f.bytes.slice() : f.bytes;
        const { positions, normals, normalsSource, triangles } = await engine.parse(/\.[a-z]+$/i.test(f.name) ? f.name : `${f.id}.ply`, bytes);
        if (positions.length / 3 !== f.points) throw new Error(`fragment ${f.name || f.id} has ${positions.length / 3} points, the scene says ${f.points}`);
        const source = f.source ?? (f.referencePose ? 'demo' : 'file');
        await addFragment({ id: f.id, name: f.name, positions, normals, pose: f.pose, referencePose: f.referencePose, source, normalsSource: f.normals ?? (source === 'demo' ? 'exact' : normalsSource), triangles }, thumbnailer);
      }
      thumbnailer.dispose();
      engine.releaseParser();
      store.dispatch({ type: 'scene/restore', doc, view });
      store.dispatch({ type: 'scene/ready' });
    } catch (e) {
      failed(e);
    }
  }

  // ready: the scene (the demo or a shared one) loaded and a frame drawn
  const loaded = new Promise<void>((resolve, reject) => {
    const check = (s: ReturnType<typeof store.getState>) => {
      if (s.status === 'loading') return;
      off();
      if (s.status === 'ready') resolve();
      else reject(new Error(s.error ?? 'the scene failed to load'));
    };
    const off = store.subscribe((s) => check(s));
    check(store.getState());
  });
  loaded.catch(() => undefined);
  const ready = Promise.all([loaded, views.firstFrame]).then(() => undefined);
  ready.catch(() => undefined);

  return {
    store,
    ready: () => ready,
    points: (id) => buffers.get(id) ?? null,
    openScene,
    openFiles,
    showDemo,
    onDemo: (l) => void demoListeners.push(l),
    alert: (m) => layout.alert(m),
    shareParent: layout.share,
    fail: (error) => {
      if (store.getState().status === 'loading') store.dispatch({ type: 'scene/failed', error });
    },
    state() {
      const snap = store.snapshot();
      const p50 = quantile(snap.latencies, 0.5);
      const p95 = quantile(snap.latencies, 0.95);
      const median = (v: number[]) => (v.length ? quantile(v, 0.5) : null);
      return {
        route: 'reassemble',
        engine: { ...engineState },
        ...snap,
        budget,
        splatRadii: snap.fragments.filter((f) => views.hasSplatRadii(f.id)).map((f) => f.id),
        meshes: snap.fragments.filter((f) => views.isMesh(f.id)).map((f) => f.id),
        curvatureReady: snap.fragments.filter((f) => curvatureOf.get(f.id) === snap.curvature.scale).map((f) => f.id),
        frame: views.frameStats(),
        demo: demoLoad && { ...demoLoad },
        imports: imports.map((x) => ({ ...x })),
        prop: prop.state(),
        latency: {
          count: snap.latencies.length,
          p50: Number.isFinite(p50) ? p50 : null,
          p95: Number.isFinite(p95) ? p95 : null,
          parts: { queueMs: median(parts.queueMs), roundTripMs: median(parts.roundTripMs), alignMs: median(parts.alignMs), drawMs: median(parts.drawMs), workerWaitMs: median(parts.workerWaitMs) },
        },
      };
    },
    screenPosition(view, fragmentId, pointIndex) {
      if (view === 'selection') {
        const b = layout.thumbnail(fragmentId);
        if (!b) return null;
        const r = b.getBoundingClientRect();
        const strip = layout.strip.getBoundingClientRect();
        const x = r.left + r.width / 2;
        const y = r.top + r.height / 2;
        // hidden when scrolled out of the strip
        if (r.width === 0 || x < strip.left || x > strip.right) return null;
        return { x, y };
      }
      if (view !== 'left' && view !== 'right' && view !== 'result') return null;
      return views.screenPosition(view, fragmentId, pointIndex);
    },
  };
}
