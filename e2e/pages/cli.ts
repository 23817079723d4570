// The `pharos` command line, for comparing the browser (wasm) with the native batch twins.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
export const SHARED = resolve(ROOT, '../shared');
export const PHAROS = process.env.PHAROS_BIN ?? join(ROOT, 'target/release/pharos');

/** A scratch folder for one test (under test-results/, never committed). */
export function scratch(name: string): string {
  const d = join(ROOT, 'test-results', 'e2e-scratch', name);
  mkdirSync(d, { recursive: true });
  return d;
}

export function pharos(args: string[]): string {
  return execFileSync(PHAROS, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}

/** Rows of a CSV written by pharos, by header name. */
export function readCsv(path: string): Record<string, string>[] {
  const [head, ...lines] = readFileSync(path, 'utf8').trim().split('\n');
  const names = head.split(',');
  return lines.map((l) => Object.fromEntries(l.split(',').map((v, i) => [names[i], v])));
}

/** `pharos analyze` of one point at the given scales (each written in full precision). */
export function analyzePoint(input: string, scales: number[], index: number, dir: string): Record<string, string>[] {
  return analyzePoints(input, scales, [index], dir);
}

/** `pharos analyze` of some points at the given scales: rows point-major, as the points are given;
 * `extra`: more options (e.g. `--mode lod`). */
export function analyzePoints(input: string, scales: number[], indices: number[], dir: string, extra: string[] = []): Record<string, string>[] {
  const scalesFile = join(dir, 'scales.txt');
  const pointsFile = join(dir, 'points.txt');
  const out = join(dir, 'analyze.csv');
  writeFileSync(scalesFile, scales.map((t) => `${t}\n`).join(''));
  writeFileSync(pointsFile, indices.map((i) => `${i}\n`).join(''));
  pharos(['analyze', input, '--scales', scalesFile, '--points', pointsFile, '--out', out, ...extra]);
  return readCsv(out);
}
