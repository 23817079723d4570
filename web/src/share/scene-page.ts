// Which page a share link opens: the scene's `view.page` ("reassemble" or "analyze", written
// by each page's share host); a document without one (written before pages were named) opens
// in the analysis view when it has at most one fragment and no pairings or groups, else in the
// reassembly workflow. Read from the device's working copy when it has unsynced changes (or
// the server cannot be reached), else from the server: the same order ShareSession.open uses.
import type { ShareServer } from './api';
import type { SceneLink } from './links';
import type { OfflineStore } from './store';

export type ScenePage = 'analyze' | 'reassemble';

export function pageOfDocument(doc: unknown): ScenePage {
  if (typeof doc !== 'object' || doc === null) return 'reassemble';
  const d = doc as { view?: { page?: unknown }; fragments?: unknown; pairings?: unknown; groups?: unknown };
  const page = d.view?.page;
  if (page === 'analyze' || page === 'reassemble') return page;
  const count = (v: unknown) => (Array.isArray(v) ? v.length : 0);
  return count(d.fragments) <= 1 && count(d.pairings) === 0 && count(d.groups) === 0 ? 'analyze' : 'reassemble';
}

export async function pageOfLink(link: SceneLink, server: ShareServer, store: OfflineStore): Promise<ScenePage> {
  const local = await store.getScene(link.id).catch(() => null);
  const parse = (json: string) => {
    try {
      return JSON.parse(json) as unknown;
    } catch {
      return null;
    }
  };
  if (local?.dirty) return pageOfDocument(parse(local.doc));
  try {
    return pageOfDocument((await server.scene(link.id)).scene);
  } catch {
    // unreachable, or no such scene: the page says why when it opens the link
    return local ? pageOfDocument(parse(local.doc)) : 'reassemble';
  }
}
