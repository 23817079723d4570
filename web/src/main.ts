// The entry point: picks the page by path (app/routes.ts) and loads its composition root:
// the reassembly workflow at / (reassembly-page.ts), the analysis view at /analyze
// (analysis-main.ts). Each installs `window.pharos` (test-api.ts).
import { pageFromPath } from './app/routes';

if (pageFromPath(location.pathname) === 'analyze') {
  void import('./analysis-main');
} else {
  void import('./reassembly-page');
}
