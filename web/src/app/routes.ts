// URL paths <-> routes. Two pages: the analysis view at /analyze (its state's route), which
// also opens share links (/s/{id}, share/links.ts), and the reassembly workflow at / and every
// other path.
import type { Route } from './state';

/** The page a path shows. */
export type Page = 'reassemble' | 'analyze';

export function pageFromPath(pathname: string): Page {
  const first = pathname.split('/').filter((s) => s.length > 0)[0] ?? '';
  // Share links (/s/{id}) open in the analysis view until the reassembly page can restore a scene.
  return first === 'analyze' || first === 's' ? 'analyze' : 'reassemble';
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
