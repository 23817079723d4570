// A reassembly worker: loads the wasm package (gls-wasm) and answers two kinds of work: the
// built-in demo fragments (generated one at a time, so several workers can share them), and
// alignments on the fragments added to its Aligner (fragments prepared once; groups prepared
// when first matched and kept in a small cache).
import init, * as wasm from '../pkg/gls_wasm.js';
import wasmUrl from '../pkg/gls_wasm_bg.wasm?url';
import { reassemblyTransferables, type ReassemblyReply, type ReassemblyRequest } from './protocol';
import { tapResidual, TAP_STRIDE, type AlignObject, type ContinuityBuffers } from '../../app/reassembly/align';
import { descriptorOf, dissimilarityFrom, scaleFree } from '../../app/reassembly/similar';

const scope = self as unknown as DedicatedWorkerGlobalScope;
/** Groups kept prepared (each is a merged, downsampled fragment of ~30k points). */
const GROUP_CACHE = 6;
/** Neighbours of the normal estimation of a file without normals (as the analysis engine). */
const NORMAL_K = 16;

function post(reply: ReassemblyReply): void {
  scope.postMessage(reply, reassemblyTransferables(reply));
}

function message(e: unknown): string {
  return e instanceof Error ? e.message : String(e);
}

let aligner: wasm.Aligner | null = null;
/** The points of every fragment added (for the GLS analysis), kept as float32: half the memory
 * of the f64 arrays the aligner is given (30 fragments of 1M points: 690 MiB instead of 1.4 GiB),
 * widened again only while a fragment is analysed. */
const sources = new Map<string, { positions: Float32Array; normals: Float32Array }>();

/** A fragment's points for the GLS analyzer (f64, for the time of one analysis). */
function analyzer(fragment: string, scales: number[]): wasm.Analyzer {
  const src = sources.get(fragment);
  if (!src) throw new Error(`no fragment ${fragment}`);
  return new wasm.Analyzer(Float64Array.from(src.positions), Float64Array.from(src.normals), new Float64Array(scales));
}
const groups: string[] = [];
/** Scale-free descriptors (τ/t, tκ, φ) per fragment for the latest similarity scales. */
const descriptors = new Map<string, { key: string; table: Float32Array }>();

function descriptorTable(fragment: string, scales: number[]): Float32Array {
  const key = scales.join(',');
  const have = descriptors.get(fragment);
  if (have && have.key === key) return have.table;
  const an = analyzer(fragment, scales);
  const table = scaleFree(an.evaluate_range(0, an.len), scales);
  an.free();
  descriptors.set(fragment, { key, table });
  return table;
}

function prepare(obj: AlignObject): number {
  const al = aligner as wasm.Aligner;
  if (obj.members.length === 1 || al.has(obj.key)) {
    const at = groups.indexOf(obj.key);
    if (at >= 0) groups.push(...groups.splice(at, 1));
    return 0;
  }
  const t0 = performance.now();
  al.add_group(obj.key, obj.members.join('\n'), new Float64Array(obj.toFrame.flat()));
  groups.push(obj.key);
  while (groups.length > GROUP_CACHE) al.remove_group(groups.shift() as string);
  return performance.now() - t0;
}

function handle(req: ReassemblyRequest): ReassemblyReply {
  switch (req.type) {
    case 'generate': {
      const t0 = performance.now();
      const f = wasm.demo_reassembly_fragment(req.index, req.points);
      const fragment = { id: f.id, positions: f.positions, normals: f.normals, pose: Array.from(f.pose), referencePose: Array.from(f.reference_pose) };
      f.free();
      return { id: req.id, type: 'generated', fragment, ms: performance.now() - t0 };
    }
    case 'parse': {
      const t0 = performance.now();
      const cloud = wasm.parse_point_cloud(req.bytes, req.name);
      try {
        const estimated = cloud.normals_source === 'none';
        if (estimated) {
          post({ id: req.id, type: 'progress', stage: `${cloud.len.toLocaleString('en')} points, estimating normals` });
          cloud.estimate_normals(NORMAL_K);
        }
        return {
          id: req.id,
          type: 'parsed',
          positions: new Float64Array(cloud.positions),
          normals: new Float64Array(cloud.normals),
          normalsSource: estimated ? 'estimated' : 'file',
          format: cloud.format,
          triangles: cloud.take_triangles(),
          ms: performance.now() - t0,
        };
      } finally {
        cloud.free();
      }
    }
    case 'reset':
      aligner?.free();
      aligner = null;
      sources.clear();
      descriptors.clear();
      groups.length = 0;
      return { id: req.id, type: 'reset' };
    case 'add-fragment': {
      const t0 = performance.now();
      aligner ??= new wasm.Aligner(0);
      const kept = aligner.add_fragment(req.fragment, req.positions, req.normals);
      sources.set(req.fragment, { positions: Float32Array.from(req.positions), normals: Float32Array.from(req.normals) });
      return { id: req.id, type: 'added', kept, ms: performance.now() - t0 };
    }
    case 'splat-radii': {
      const t0 = performance.now();
      const radii = wasm.splat_radii(req.positions, req.k);
      return { id: req.id, type: 'splat-radii', radii, ms: performance.now() - t0 };
    }
    case 'curvature': {
      const t0 = performance.now();
      const an = analyzer(req.fragment, [req.t]);
      const rows = an.evaluate_range(0, an.len);
      an.free();
      // rows: tau, kappa, phi, v per point (one scale); κ·t, NaN where the fit is undefined
      const values = new Float32Array(rows.length / 4);
      for (let i = 0; i < values.length; i++) values[i] = rows[4 * i + 1] * req.t;
      return { id: req.id, type: 'curvature', fragment: req.fragment, t: req.t, values, ms: performance.now() - t0 };
    }
    case 'similar': {
      const t0 = performance.now();
      const s = req.scales.length;
      const query = descriptorOf(descriptorTable(req.fragment, req.scales), s, req.point);
      const values = req.fragments.map((f) => dissimilarityFrom(query, descriptorTable(f, req.scales), s));
      return { id: req.id, type: 'similar', values, ms: performance.now() - t0 };
    }
    case 'prepare':
      if (!aligner) throw new Error('no fragments were added');
      return { id: req.id, type: 'prepared', ms: prepare(req.object) };
    case 'hypotheses': {
      if (!aligner) throw new Error('no fragments were added');
      prepare(req.left);
      prepare(req.right);
      const t0 = performance.now();
      const h = aligner.hypotheses(req.left.key, req.right.key, req.taps, req.starts);
      const [t, contact, penetration, score] = [h.transforms, h.contact, h.penetration, h.score];
      const poses = Array.from(score, (sc, k) => ({ transform: Array.from(t.subarray(16 * k, 16 * k + 16)), contact: contact[k], penetration: penetration[k], score: sc }));
      const reply: ReassemblyReply = { id: req.id, type: 'hypotheses', poses, uncertain: h.uncertain, starts: h.starts, ms: performance.now() - t0 };
      h.free();
      return reply;
    }
    case 'snap': {
      if (!aligner) throw new Error('no fragments were added');
      prepare(req.left);
      prepare(req.right);
      const t0 = performance.now();
      const r = aligner.snap(req.left.key, req.right.key, new Float64Array(req.hand));
      const outcome = { transform: Array.from(r.transform), rms: r.rms, support: r.support, penetration: r.penetration, snapped: r.snapped, dT: r.d_t, ms: performance.now() - t0 };
      r.free();
      return { id: req.id, type: 'snapped', outcome };
    }
    case 'align': {
      if (!aligner) throw new Error('no fragments were added');
      const waitMs = performance.timeOrigin + performance.now() - req.sentAt;
      const prepareMs = prepare(req.left) + prepare(req.right);
      if (req.continuity) return alignContinuity(aligner, req as typeof req & { continuity: ContinuityBuffers }, prepareMs, waitMs);
      const t0 = performance.now();
      const r = aligner.align(req.left.key, req.right.key, req.taps);
      const ms = performance.now() - t0;
      const reply: ReassemblyReply = {
        id: req.id,
        type: 'aligned',
        outcome: { transform: Array.from(r.transform), rms: r.rms, iterations: r.iterations, pairsUsed: r.pairs_used, method: r.method, ms, dT: r.d_t, contact: r.contact_share, penetration: r.penetration },
        contactA: r.contact_a,
        contactB: r.contact_b,
        prepareMs,
        waitMs,
      };
      r.free();
      return reply;
    }
  }
}

/**
 * The continuity path (pharos_registration::continuity): the pose from the marks of both panes
 * and the taps. Its RMS is the taps' (their residual at the pose, in the objects' units); the
 * solver's own figures (units of the larger diagonal) go with it. No contact surface: the
 * eroded breaks it is for do not touch.
 */
function alignContinuity(al: wasm.Aligner, req: Extract<ReassemblyRequest, { type: 'align' }> & { continuity: ContinuityBuffers }, prepareMs: number, waitMs: number): ReassemblyReply {
  const c = req.continuity;
  const t0 = performance.now();
  const r = al.align_continuity(req.left.key, req.right.key, req.taps, c.skinA, c.skinB, c.linesA, c.linesB, c.lineCounts);
  const ms = performance.now() - t0;
  const transform = Array.from(r.transform);
  const continuity = { tapRms: r.tap_rms, skinRms: r.skin_rms, lineRms: r.line_rms, faceGap: r.face_gap, faceRms: r.face_rms, facePairs: r.face_pairs, marksUsed: r.marks_used };
  const iterations = r.iterations;
  r.free();
  const pairs = req.taps.length / TAP_STRIDE;
  return {
    id: req.id,
    type: 'aligned',
    outcome: { transform, rms: tapResidual(transform, req.taps), iterations, pairsUsed: pairs, method: 'continuity', ms, dT: 0, contact: 0, penetration: 0, continuity },
    contactA: new Float32Array(0),
    contactB: new Float32Array(0),
    prepareMs,
    waitMs,
  };
}

const started = init({ module_or_path: wasmUrl }).then(
  () => {
    post({ type: 'ready', version: wasm.version(), fragments: wasm.demo_reassembly_fragments() });
    return true;
  },
  (e: unknown) => {
    post({ type: 'failed', error: `wasm: ${message(e)}` });
    return false;
  },
);

scope.onmessage = async (ev: MessageEvent<ReassemblyRequest>) => {
  const req = ev.data;
  if (!(await started)) {
    post({ id: req.id, type: 'error', error: 'engine failed to start' });
    return;
  }
  try {
    post(handle(req));
  } catch (e) {
    post({ id: req.id, type: 'error', error: message(e) });
  }
};
