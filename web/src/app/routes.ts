// URL paths <-> routes. Unknown paths show the home page (the server answers every
// non-API path without an extension with index.html).
import type { Route } from './state';

export function routeFromPath(pathname: string): Route {
  const first = pathname.split('/').filter((s) => s.length > 0)[0] ?? '';
  return first === 'analyze' ? 'analyze' : 'home';
}

export function pathFromRoute(route: Route): string {
  return route === 'analyze' ? '/analyze' : '/';
}

export const ROUTE_TITLES: Record<Route, string> = {
  home: 'Multi-scale point-set analysis',
  analyze: 'Analyze a point set',
};
