// The controller: the app's effects. It loads content into the engine, runs the analysis with
// progress and cancellation, and answers state changes with engine requests: the values of the
// current colouring, the picked point's profile, similarity queries (latest wins). Results go
// into the scene (buffers) and the state (commands). Knows the engine and the view, by interface.
import { fieldKey, fieldSpec, legendRange, QUANTILE_SAMPLE } from '../app/analysis/fields';
import { quantile } from '../app/quantile';
import type { Actions, UserFile } from '../app/analysis/ports';
import { boundingSphere, type Scene } from '../app/analysis/scene';
import type { AnalysisBackend, AnalysisMode, AppState, BackendRequest, FragmentInfo, ProfileRow, Vec3 } from '../app/analysis/state';
import { IDENTITY_POSE, currentFragment, isAnalysed } from '../app/analysis/state';
import type { AnalysisStore } from '../app/analysis/commands';
import { backendNotice } from '../engine/analysis/backend';
import type { CloudData, Engine, ProfileData } from '../engine/analysis/client';
import type { FieldIndex } from '../engine/analysis/protocol';

export interface ControllerOptions {
  neighbourBudget: number;
  workers: number;
  /** The evaluator to ask the engine for (`?backend=`); default 'auto'. */
  backend?: BackendRequest;
  /** Exact or level of detail for coarse scales (`?mode=`); default 'exact'. */
  mode?: AnalysisMode;
}

export interface Controller extends Actions {
  /** The analysis demo object, or with `fragment` (0-based) a fragment of the demo statue. */
  loadDemo(points: number, fragment?: number): Promise<void>;
  /** Resolves when the current content is loaded, analysed and coloured; rejects when the engine
   * or the analysis failed or the analysis was cancelled. */
  whenReady(): Promise<void>;
}

/** What the controller needs of the view. */
export interface Redraw {
  /** Resolves after the next frame has been drawn. */
  nextFrame(): Promise<void>;
}

/** Fraction of the points highlighted by the automatic threshold. */
export const AUTO_THRESHOLD_QUANTILE = 0.05;

const STATUS = ['stable', 'unstable', 'undefined'] as const;

function num(x: number): number | null {
  return Number.isFinite(x) ? x : null;
}

function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

export function profileRows(d: ProfileData): ProfileRow[] {
  const rows: ProfileRow[] = [];
  for (let k = 0; k < d.scales.length; k++) {
    const r = d.rows.subarray(14 * k, 14 * k + 14);
    const status = STATUS[r[13]] ?? 'undefined';
    const eta: Vec3 | null = Number.isFinite(r[1]) ? [r[1], r[2], r[3]] : null;
    rows.push({ t: d.scales[k], tau: num(r[0]), kappa: num(r[4]), phi: num(r[5]), v: num(r[11]), eta, status });
  }
  return rows;
}

export function createController(store: AnalysisStore, scene: Scene, engine: Engine, view: Redraw, options: ControllerOptions): Controller {
  let contentSeq = 0;
  let analysisGen = 0;
  let loading = false;

  async function setContent(c: CloudData, name: string, source: 'demo' | 'file'): Promise<void> {
    const id = `${source === 'demo' ? 'demo' : 'scan'}-${++contentSeq}`;
    const { center, radius } = boundingSphere(c.positions);
    const info: FragmentInfo = {
      id,
      name,
      source,
      format: c.format,
      count: c.count,
      pose: IDENTITY_POSE,
      normals: c.normalsSource,
      normalsNote: c.normalsNote,
      hasColors: c.colors !== null,
      center,
      radius,
    };
    scene.add({ info, positions: c.positions, normals: c.normals, colors: c.colors });
    scene.keepOnly(id);
    scene.field = null;
    scene.radiance = null;
    scene.query = null;
    store.dispatch({ type: 'content/loaded', fragment: info });
    await runAnalysis();
  }

  async function runAnalysis(): Promise<void> {
    const f = currentFragment(store.getState());
    if (!f) return;
    const gen = ++analysisGen;
    let told: string | null = null;
    const backend = (b: AnalysisBackend, workers: number) => {
      store.dispatch({ type: 'analysis/backend', backend: b, workers });
      const notice = backendNotice(b);
      if (notice && notice.message !== told) {
        told = notice.message;
        store.dispatch({ type: 'notice/show', kind: notice.kind, message: notice.message });
      }
    };
    try {
      const r = await engine.analyze({ neighbourBudget: options.neighbourBudget, workers: options.workers, backend: options.backend ?? 'auto', mode: options.mode ?? 'exact' }, (p) => {
        if (gen !== analysisGen) return;
        if (p.scales) {
          store.dispatch({
            type: 'analysis/started',
            fragmentId: f.id,
            scales: p.scales,
            total: p.total,
            workers: p.workers ?? 0,
            neighbourBudget: options.neighbourBudget,
            mode: p.mode ?? 'exact',
          });
        } else {
          store.dispatch({ type: 'analysis/progress', done: p.done });
        }
        if (p.backend) backend(p.backend, p.workers ?? 0);
      });
      if (gen !== analysisGen || r.superseded) return;
      store.dispatch(r.cancelled ? { type: 'analysis/cancelled' } : { type: 'analysis/finished', elapsedMs: r.elapsedMs });
    } catch (e) {
      if (gen === analysisGen) store.dispatch({ type: 'analysis/failed', error: message(e) });
    }
  }

  // --- The values of the current colouring -------------------------------------------------
  let wantedKey: string | null = null;
  async function refreshField(): Promise<void> {
    const s = store.getState();
    const f = currentFragment(s);
    if (!f || !isAnalysed(s)) return;
    const spec = fieldSpec(s.view.colorBy);
    if (spec.source === null) {
      if (s.legend?.colorBy !== s.view.colorBy) {
        store.dispatch({ type: 'legend/set', legend: { colorBy: s.view.colorBy, scaleIndex: s.view.scaleIndex, label: spec.label, palette: 'none', min: 0, max: 1 } });
      }
      return;
    }
    const key = fieldKey(s.view.colorBy, s.view.scaleIndex);
    if (scene.field && scene.field.fragmentId === f.id && scene.field.key === key && s.legend?.colorBy === s.view.colorBy) return;
    if (wantedKey === `${f.id}/${key}`) return;
    wantedKey = `${f.id}/${key}`;
    try {
      const { values } = spec.source === 'f_v' ? await engine.featureValues() : await engine.field(spec.source as FieldIndex, s.view.scaleIndex);
      if (wantedKey !== `${f.id}/${key}` || currentFragment(store.getState())?.id !== f.id) return;
      scene.field = { fragmentId: f.id, key, values };
      const { min, max } = legendRange(values, spec.palette);
      store.dispatch({ type: 'legend/set', legend: { colorBy: s.view.colorBy, scaleIndex: s.view.scaleIndex, label: spec.label, palette: spec.palette, min, max } });
    } catch (e) {
      store.dispatch({ type: 'notice/show', kind: 'error', message: `Could not read ${spec.label}: ${message(e)}` });
    } finally {
      if (wantedKey === `${f.id}/${key}`) wantedKey = null;
    }
    // The view may have moved on while this was in flight.
    const now = store.getState();
    if (fieldKey(now.view.colorBy, now.view.scaleIndex) !== key) void refreshField();
  }

  // --- κ·t at the view's scale for object-space Radiance Scaling -----------------------------
  let radianceWanted: string | null = null;
  async function refreshRadiance(): Promise<void> {
    const s = store.getState();
    const f = currentFragment(s);
    const rs = s.radianceScaling;
    if (!f || !isAnalysed(s) || !rs.on || rs.mode !== 'object') return;
    const key = fieldKey('kappa_t', s.view.scaleIndex);
    const wanted = `${f.id}/${key}`;
    if ((scene.radiance?.fragmentId === f.id && scene.radiance.key === key) || radianceWanted === wanted) return;
    radianceWanted = wanted;
    try {
      const { values } = await engine.field(1, s.view.scaleIndex);
      if (radianceWanted !== wanted || currentFragment(store.getState())?.id !== f.id) return;
      scene.radiance = { fragmentId: f.id, key, values };
      await view.nextFrame();
    } catch (e) {
      store.dispatch({ type: 'notice/show', kind: 'error', message: `Could not read κ·t for Radiance Scaling: ${message(e)}` });
    } finally {
      if (radianceWanted === wanted) radianceWanted = null;
    }
  }

  // --- The picked point's profile ------------------------------------------------------------
  async function fetchProfile(fragmentId: string, index: number): Promise<void> {
    try {
      const d = await engine.profile(index);
      const rows = profileRows(d);
      const pertinent = Array.from(d.pertinentIndices, (k, j) => ({ scaleIndex: k, t: d.scales[k], mu: d.pertinentMu[j] }));
      store.dispatch({ type: 'pick/profile', fragmentId, index, profile: rows, mu: Array.from(d.mu), feature: num(d.feature), pertinent });
    } catch (e) {
      store.dispatch({ type: 'pick/failed', fragmentId, index, error: `No profile for point ${index}: ${message(e)}` });
    }
  }

  // --- Similarity queries: one in flight, the latest request wins ---------------------------
  let queryBusy = false;
  let queryAgain = false;
  function countBelow(values: Float32Array, thr: number): number {
    let c = 0;
    for (let i = 0; i < values.length; i++) if (values[i] <= thr) c++;
    return c;
  }
  async function runQuery(): Promise<void> {
    if (queryBusy) {
      queryAgain = true;
      return;
    }
    queryBusy = true;
    try {
      do {
        queryAgain = false;
        const s = store.getState();
        const q = s.query;
        if (q?.status !== 'running' || !isAnalysed(s)) break;
        const t0 = performance.now();
        let r: { values: Float32Array; computeMs: number };
        try {
          r = await engine.similarity(q.index, q.lo, q.hi);
        } catch (e) {
          store.dispatch({ type: 'query/failed', seq: q.seq, error: `Similarity query failed: ${message(e)}` });
          continue;
        }
        const cur = store.getState().query;
        if (!cur || cur.seq !== q.seq) continue;
        scene.query = { fragmentId: q.fragmentId, seq: q.seq, values: r.values };
        const threshold = cur.autoThreshold ? quantile(r.values, AUTO_THRESHOLD_QUANTILE, QUANTILE_SAMPLE) : cur.threshold;
        const highlighted = countBelow(r.values, threshold);
        store.dispatch({ type: 'query/result', seq: q.seq, threshold: cur.autoThreshold ? threshold : null, highlighted, computeMs: r.computeMs });
        await view.nextFrame();
        store.dispatch({ type: 'query/latency', seq: q.seq, latencyMs: performance.now() - t0 });
      } while (queryAgain);
    } finally {
      queryBusy = false;
    }
  }

  store.subscribe((s: AppState, prev: AppState) => {
    if (s.view.colorBy !== prev.view.colorBy || s.view.scaleIndex !== prev.view.scaleIndex || s.analysis.status !== prev.analysis.status || s.fragments !== prev.fragments) {
      void refreshField();
    }
    if (s.radianceScaling !== prev.radianceScaling || s.view.scaleIndex !== prev.view.scaleIndex || s.analysis.status !== prev.analysis.status || s.fragments !== prev.fragments) {
      void refreshRadiance();
    }
    const p = s.picked;
    if (p && p.status === 'loading' && (p !== prev.picked || s.analysis.scales !== prev.analysis.scales) && s.analysis.scales.length > 0) {
      void fetchProfile(p.fragmentId, p.index);
    }
    const q = s.query;
    if (q && q.status === 'running' && (q.seq !== prev.query?.seq || (isAnalysed(s) && !isAnalysed(prev)))) void runQuery();
    if (q && prev.query && q.seq === prev.query.seq && q.threshold !== prev.query.threshold && scene.query?.seq === q.seq) {
      store.dispatch({ type: 'query/highlighted', highlighted: countBelow(scene.query.values, q.threshold) });
    }
  });

  // --- Readiness -------------------------------------------------------------------------------
  function readiness(s: AppState): 'ready' | 'waiting' | string {
    if (s.engine.status === 'error') return `engine failed: ${s.engine.error}`;
    if (s.content.status === 'loading' || s.engine.status !== 'ready' || s.frames === 0) return 'waiting';
    if (s.analysis.status === 'cancelled') return 'the analysis was cancelled';
    if (s.analysis.status === 'error') return `the analysis failed: ${s.analysis.error}`;
    if (!isAnalysed(s)) return 'waiting';
    const spec = fieldSpec(s.view.colorBy);
    if (spec.source !== null && (s.legend?.colorBy !== s.view.colorBy || (spec.perScale && s.legend.scaleIndex !== s.view.scaleIndex))) return 'waiting';
    return 'ready';
  }

  return {
    async loadDemo(points, fragment) {
      loading = true;
      const name = fragment === undefined ? 'Demo: PHAROS tablet' : `Demo statue: fragment-${String(fragment + 1).padStart(2, '0')}`;
      store.dispatch({ type: 'content/loading', name: fragment === undefined ? 'demo object' : name, phase: 'generating' });
      try {
        const c = await engine.loadDemo(points, undefined, fragment);
        loading = false;
        await setContent(c, name, 'demo');
      } catch (e) {
        loading = false;
        store.dispatch({ type: 'content/failed', message: `Could not create the demo object: ${message(e)}` });
      }
    },
    importFile(file: UserFile) {
      if (loading) {
        store.dispatch({ type: 'notice/show', kind: 'info', message: `Still loading ${store.getState().content.name}; try ${file.name} again in a moment.` });
        return;
      }
      loading = true;
      void (async () => {
        store.dispatch({ type: 'content/loading', name: file.name, phase: 'reading' });
        store.dispatch({ type: 'notice/dismiss' });
        let c: CloudData;
        try {
          const bytes = new Uint8Array(await file.arrayBuffer());
          c = await engine.importFile(bytes, file.name, (p) => store.dispatch({ type: 'content/phase', phase: p.phase }));
        } catch (e) {
          loading = false;
          store.dispatch({ type: 'content/failed', message: `Could not open ${file.name}: ${message(e)}` });
          return;
        }
        loading = false;
        await setContent(c, file.name, 'file');
      })();
    },
    cancelAnalysis() {
      void engine.cancel();
    },
    rerunAnalysis() {
      void runAnalysis();
    },
    whenReady() {
      return new Promise<void>((resolve, reject) => {
        const check = (s: AppState) => {
          const r = readiness(s);
          if (r === 'waiting') return false;
          off();
          if (r === 'ready') resolve();
          else reject(new Error(r));
          return true;
        };
        const off = store.subscribe((s) => void check(s));
        check(store.getState());
      });
    },
  };
}
