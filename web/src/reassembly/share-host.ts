// The adapter between the reassembly page and the share layer (share/session.ts `ShareHost`):
// the page's fragments (their float32 points as PLY, written into a Blob part by part so a large
// fragment is not held twice in the page; their current poses) and the mapping of
// its record and view to the scene document (share/reassembly/document.ts); restoring a
// document loads its fragments into the page (parsed in the aligner worker) and replaces the
// record, with an empty undo history.
import { shownFragments, type ReassemblyState } from '../app/reassembly/state';
import type { ReassemblyPage } from './main';
import type { SceneDocument } from '../share/document';
import { encodePlyBlob } from '../share/ply';
import { documentPose, fragmentInfo, reassemblyFromDocument, reassemblyRest, referencePoses } from '../share/reassembly/document';
import type { HostContent, ShareHost } from '../share/session';

export function createReassemblyShareHost(page: ReassemblyPage, defaultTitle: string): ShareHost {
  const { store } = page;
  /** Fragment id -> content hash, for fragments restored from a document. */
  const hashes = new Map<string, string>();
  let title = defaultTitle;
  let restoring = false;

  return {
    capture(): HostContent | null {
      const s = store.getState();
      const shown = shownFragments(s);
      if (restoring || s.status !== 'ready' || shown.length === 0) return null;
      return {
        fragments: shown.map((f) => ({
          id: f.id,
          name: f.name,
          points: f.count,
          hasColor: false,
          hasNormals: true,
          pose: documentPose(s, f.id),
          hash: hashes.get(f.id),
          bytes: () => {
            const b = page.points(f.id);
            if (!b) throw new Error(`fragment ${f.id} has no points loaded`);
            return encodePlyBlob({ positions: b.positions, normals: b.normals, colors: null, triangles: b.triangles });
          },
        })),
        rest: reassemblyRest(s, title),
      };
    },

    async restore(doc: SceneDocument, blobs: Map<string, Uint8Array>): Promise<void> {
      restoring = true;
      try {
        const reference = referencePoses(doc);
        const info = fragmentInfo(doc);
        const files = doc.fragments.map((f) => {
          const bytes = blobs.get(f.hash);
          if (!bytes) throw new Error(`fragment ${f.name || f.id} is missing`);
          return { id: f.id, name: f.name, points: f.points, bytes, pose: f.pose, referencePose: reference[f.id] ?? null, ...info[f.id] };
        });
        const { doc: record, view } = reassemblyFromDocument(doc);
        await page.openScene(files, record, view);
        for (const f of doc.fragments) hashes.set(f.id, f.hash);
        title = doc.title || defaultTitle;
      } finally {
        restoring = false;
      }
    },

    subscribe(listener: () => void): () => void {
      const watched = (s: ReassemblyState) => [s.status, s.fragments, s.doc, s.selectedPair, s.cameras, s.transparent, s.training, s.curvature];
      return store.subscribe((s, prev) => {
        const a = watched(s);
        const b = watched(prev);
        if (a.some((v, k) => v !== b[k])) listener();
      });
    },
  };
}
