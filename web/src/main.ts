// The entry point: picks the page by path (app/routes.ts) and loads its composition root:
// the reassembly workflow at / (reassembly/page.ts), the analysis view at /analyze
// (analysis/main.ts); a share link (/s/{id}) opens in the page its scene names
// (share/scene-page.ts). Each installs `window.pharos` (test-api.ts). /prop/{session} is the
// phone page of the tangible mode (prop/main.ts, `window.pharosProp`).
import { routeFromPath } from './app/routes';
import { httpServer } from './share/api';
import { parseSceneLink } from './share/links';
import { pageOfLink } from './share/scene-page';
import { memoryStore, openIndexedDbStore } from './share/store';

async function page(): Promise<'analyze' | 'reassemble' | 'prop'> {
  const p = routeFromPath(location.pathname);
  if (p !== 'scene') return p;
  const link = parseSceneLink(location.pathname, location.hash);
  if (!link) return 'reassemble';
  const store = await openIndexedDbStore().catch(() => memoryStore());
  return pageOfLink(link, httpServer({ timeoutMs: 4000 }), store);
}

void page().then((p) => (p === 'analyze' ? import('./analysis/main') : p === 'prop' ? import('./prop/main') : import('./reassembly/page')));
