// Prints each failed or flaky e2e test of the last run (Playwright's JSON report,
// test-results/e2e-report.json): its file, line and title, and the first lines of its error.
// scripts/test.sh calls it under its summary, so that a log's tail says why e2e failed.
import { readFileSync } from 'node:fs';

const path = process.argv[2] ?? 'test-results/e2e-report.json';
let report;
try {
  report = JSON.parse(readFileSync(path, 'utf8'));
} catch (e) {
  console.log(`  (no e2e report at ${path}: ${e.message})`);
  process.exit(0);
}
const strip = (s) => s.replace(/\u001b\[[0-9;]*m/g, '');
function* specs(suite) {
  for (const s of suite.specs ?? []) yield s;
  for (const child of suite.suites ?? []) yield* specs(child);
}
for (const suite of report.suites ?? []) {
  for (const spec of specs(suite)) {
    for (const t of spec.tests ?? []) {
      if (t.status === 'expected' || t.status === 'skipped') continue;
      console.log(`  ${t.status === 'flaky' ? 'flaky ' : 'failed'}  ${spec.file}:${spec.line} › ${spec.title}`);
      const error = (t.results ?? []).map((r) => r.error).find(Boolean);
      if (!error) continue;
      const lines = strip(error.message ?? String(error.value ?? '')).split('\n').filter((l) => l.trim() !== '');
      for (const l of lines.slice(0, 6)) console.log(`          ${l}`);
      if (error.location) console.log(`          at ${error.location.file.split('/').slice(-2).join('/')}:${error.location.line}`);
    }
  }
}
