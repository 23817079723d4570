// URL paths <-> routes. The analysis view lives at /analyze and is also the start page (until
// the reassembly workflow exists): every other path shows it too.
import type { Route } from './state';

export function routeFromPath(_pathname: string): Route {
  return 'analyze';
}

export function pathFromRoute(route: Route): string {
  return route === 'analyze' ? '/analyze' : '/';
}

export const ROUTE_TITLES: Record<Route, string> = {
  analyze: 'Multi-scale analysis',
};
