// The adapter between the app and the share layer (share/session.ts `ShareHost`): what of the
// app state goes into a scene document, and how a document is put back into the app. It is the
// one place that knows both sides for the analysis view (the reassembly workflow's is
// reassembly/share-host.ts); `view.page: "analyze"` makes its share links open here.
//
// The analysis view shows one fragment at a time: a document's fragments are
// loaded through the controller's import path (PLY bytes, parsed in the engine worker), and the
// view settings are replayed as view commands. Fragment ids and names of a restored document
// are kept, so that capturing right after a restore gives the same document back.
import type { Scene } from '../app/analysis/scene';
import type { AppState, FragmentInfo } from '../app/analysis/state';
import type { AnalysisStore } from '../app/analysis/commands';
import type { Controller } from './controller';
import { matrixFromPose, type SceneDocument } from '../share/document';
import { encodePlyBlob } from '../share/ply';
import type { HostContent, ShareHost } from '../share/session';

/** Rounded so that replaying a view (sums of floats) gives back the same document. */
function round(x: number): number {
  return Number(x.toPrecision(12));
}

function whenState(store: AnalysisStore, ok: (s: AppState) => boolean, fail: (s: AppState) => string | null): Promise<AppState> {
  return new Promise((resolve, reject) => {
    const check = (s: AppState): boolean => {
      const why = fail(s);
      if (why) {
        off();
        reject(new Error(why));
        return true;
      }
      if (!ok(s)) return false;
      off();
      resolve(s);
      return true;
    };
    const off = store.subscribe((s) => void check(s));
    check(store.getState());
  });
}

export function createShareHost(store: AnalysisStore, scene: Scene, controller: Controller): ShareHost {
  /** App fragment id -> the document's id, name and hash (fragments restored from a document). */
  const restored = new Map<string, { id: string; name: string; hash: string }>();
  let restoring = false;

  function fragmentOf(f: FragmentInfo) {
    const m = restored.get(f.id);
    return {
      id: m?.id ?? f.id,
      name: m?.name ?? f.name,
      points: f.count,
      hasColor: f.hasColors,
      hasNormals: true,
      pose: matrixFromPose(f.pose.rotation, f.pose.translation).map(round),
      hash: m?.hash,
      bytes: () => {
        const b = scene.get(f.id);
        if (!b) throw new Error(`fragment ${f.id} has no points loaded`);
        return encodePlyBlob({ positions: b.positions, normals: b.normals, colors: b.colors });
      },
    };
  }

  return {
    capture(): HostContent | null {
      const s = store.getState();
      if (restoring || s.content.status !== 'ready' || s.fragments.length === 0) return null;
      // Until the analysis of the current content has started its scales are unknown.
      const current = s.fragments[s.fragments.length - 1];
      if (s.analysis.status === 'idle' || s.analysis.fragmentId !== current.id) return null;
      const fragments = s.fragments.map(fragmentOf);
      const v = s.view;
      return {
        fragments,
        rest: {
          title: fragments[0]?.name ?? '',
          analysis: { scales: s.analysis.scales.map(round) },
          view: {
            page: 'analyze',
            yaw: round(v.yaw),
            pitch: round(v.pitch),
            distance: round(v.distance),
            target: v.target ? v.target.map(round) : null,
            colorBy: v.colorBy,
            scaleIndex: v.scaleIndex,
            showSphere: v.showSphere,
          },
        },
      };
    },

    async restore(doc: SceneDocument, blobs: Map<string, Uint8Array>): Promise<void> {
      if (doc.fragments.length === 0) return;
      restoring = true;
      try {
        // One fragment at a time in the analysis view: the last one is shown (as capture
        // reads it back).
        const f = doc.fragments[doc.fragments.length - 1];
        const bytes = blobs.get(f.hash);
        if (!bytes) throw new Error(`fragment ${f.name || f.id} is missing`);
        const before = store.getState().fragments.map((x) => x.id);
        await whenState(store, (s) => s.engine.status === 'ready', (s) => (s.engine.status === 'error' ? `engine failed: ${s.engine.error}` : null));
        controller.importFile({ name: f.name || `${f.id}.ply`, arrayBuffer: async () => bytes.slice().buffer });
        const s = await whenState(
          store,
          (s) => s.content.status === 'ready' && s.fragments.length > 0 && !before.includes(s.fragments[s.fragments.length - 1].id),
          (s) => (s.content.status !== 'loading' && s.notice?.kind === 'error' ? s.notice.message : null),
        );
        const loaded = s.fragments[s.fragments.length - 1];
        restored.set(loaded.id, { id: f.id, name: f.name, hash: f.hash });

        const v = doc.view as Record<string, unknown>;
        const num = (k: string) => (typeof v[k] === 'number' && Number.isFinite(v[k]) ? (v[k] as number) : null);
        const target = Array.isArray(v.target) && v.target.length === 3 && v.target.every((x) => typeof x === 'number') ? (v.target as [number, number, number]) : null;
        if (target) store.dispatch({ type: 'view/focus', target });
        const cur = store.getState().view;
        const yaw = num('yaw');
        const pitch = num('pitch');
        if (yaw !== null || pitch !== null) store.dispatch({ type: 'view/orbit', dYaw: yaw === null ? 0 : yaw - cur.yaw, dPitch: pitch === null ? 0 : pitch - cur.pitch });
        const distance = num('distance');
        if (distance !== null && distance > 0) store.dispatch({ type: 'view/zoom', factor: store.getState().view.distance / distance });
        if (typeof v.colorBy === 'string') store.dispatch({ type: 'view/color-by', colorBy: v.colorBy as AppState['view']['colorBy'] });
        if (typeof v.showSphere === 'boolean') store.dispatch({ type: 'view/sphere', show: v.showSphere });
        const scaleIndex = num('scaleIndex');
        if (scaleIndex !== null) {
          await whenState(
            store,
            (s) => s.analysis.fragmentId === loaded.id && s.analysis.scales.length > 0,
            (s) => (s.analysis.status === 'error' || s.analysis.status === 'cancelled' ? `analysis ${s.analysis.status}` : null),
          ).then(
            () => store.dispatch({ type: 'view/scale', index: scaleIndex }),
            () => undefined,
          );
        }
      } finally {
        restoring = false;
      }
    },

    subscribe(listener: () => void): () => void {
      return store.subscribe((s, prev) => {
        if (s.fragments !== prev.fragments || s.view !== prev.view || s.analysis.scales !== prev.analysis.scales || s.content !== prev.content) listener();
      });
    },
  };
}
