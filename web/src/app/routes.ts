// URL paths <-> routes. Two pages: the analysis view at /analyze (its state's route) and the
// reassembly workflow at / and every other path. A share link (/s/{id}, share/links.ts) opens
// in the page its scene names (share/scene-page.ts).
import type { Route } from './state';

/** The page a path shows; 'scene': a share link, whose scene says which page. */
export type Page = 'reassemble' | 'analyze' | 'scene';

export function pageFromPath(pathname: string): Page {
  const first = pathname.split('/').filter((s) => s.length > 0)[0] ?? '';
  return first === 'analyze' ? 'analyze' : first === 's' ? 'scene' : 'reassemble';
}

export function routeFromPath(_pathname: string): Route {
  return 'analyze';
}

export function pathFromRoute(route: Route): string {
  return route === 'analyze' ? '/analyze' : '/';
}

export const ROUTE_TITLES: Record<Route, string> = {
  analyze: 'Multi-scale analysis',
};
