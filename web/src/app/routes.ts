// URL paths <-> pages. Two pages: the reassembly workflow at / (and at every path that names no
// other page) and the analysis view at /analyze; and the phone prop page at /prop/{session}. A share link (/s/{id}, share/links.ts) opens in
// the page its scene names (share/scene-page.ts). main.ts loads the page this decides.

/** A page of the app. */
export type Page = 'reassemble' | 'analyze';

/** What a path shows: a page, 'scene' (a share link, whose scene says which page), or
 * 'prop' (/prop/{session}: the phone page of the tangible mode). */
export type Route = Page | 'scene' | 'prop';

export function routeFromPath(pathname: string): Route {
  const first = pathname.split('/').filter((s) => s.length > 0)[0] ?? '';
  return first === 'analyze' ? 'analyze' : first === 's' ? 'scene' : first === 'prop' ? 'prop' : 'reassemble';
}

/** The canonical path of a page (routeFromPath gives the page back). */
export function pathFromRoute(page: Page): string {
  return page === 'analyze' ? '/analyze' : '/';
}

/** The subtitle of each page (the reassembly page says "Shared reassembly scene" for a share link). */
export const ROUTE_TITLES: Record<Page, string> = {
  analyze: 'Multi-scale analysis',
  reassemble: 'Reassembly of the demo statue',
};
