// Runs one timing in a worker (rayon blocks; a page's main thread may not wait on atomics).
import init, { initThreadPool, Job } from './pkg/wasm_threads_bench.js';
onmessage = async ({ data: [threads, n] }) => {
  await init();
  await initThreadPool(threads);
  const t0 = performance.now();
  const job = new Job(n);
  const t1 = performance.now();
  const sum = job.evaluate();
  const t2 = performance.now();
  postMessage({ threads: job.threads(), scales: job.scales(), isolated: crossOriginIsolated, demoMs: t1 - t0, evaluateMs: t2 - t1, sum });
};
