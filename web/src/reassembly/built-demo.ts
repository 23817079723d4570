// The demo statue as files built with the app: `pharos demo reassembly` writes one PLY per
// fragment and scene.json at build time (scripts/build.sh, into web/public/demo/reassembly/, so
// that dist/ serves them and the service worker precaches them), and the page fetches and parses
// them instead of generating the fragments in the browser (seconds of wasm per fragment, against
// milliseconds to parse one: BENCHMARKS.md "The demo statue's start").
//
// scene.json: `{"fragments": [{"id", "file", "pose", "referencePose"}, ...]}`, poses 4×4
// row-major (crates/pharos-cli/src/demo_reassembly.rs).

/** One fragment of the built demo: its file and its poses (row-major, 16 values). */
export interface BuiltDemoFragment {
  id: string;
  file: string;
  pose: number[];
  referencePose: number[];
}

/** Where the build puts the demo (the app's base URL + demo/reassembly/). */
export const BUILT_DEMO_URL = `${import.meta.env?.BASE_URL ?? '/'}demo/reassembly/`;

/** A 4×4 matrix given as rows, flattened row-major; throws naming `what` when it is not one. */
function rows4(m: unknown, what: string): number[] {
  const rows = Array.isArray(m) ? m : [];
  const flat = rows.flatMap((r) => (Array.isArray(r) && r.length === 4 ? r : [NaN]));
  if (rows.length !== 4 || flat.length !== 16 || !flat.every((x) => typeof x === 'number' && Number.isFinite(x))) {
    throw new Error(`${what}: not a 4×4 matrix of finite numbers`);
  }
  return flat as number[];
}

/** The fragments of a scene.json written by `pharos demo reassembly` (throws on anything else). */
export function parseBuiltDemoScene(json: unknown): BuiltDemoFragment[] {
  const fragments = (json as { fragments?: unknown } | null)?.fragments;
  if (!Array.isArray(fragments) || fragments.length === 0) throw new Error('scene.json: no fragments');
  return fragments.map((f: unknown, k) => {
    const e = (f ?? {}) as Record<string, unknown>;
    const at = `scene.json fragments[${k}]`;
    if (typeof e.id !== 'string' || e.id === '') throw new Error(`${at}.id: not a name`);
    if (typeof e.file !== 'string' || !/^[\w.-]+\.ply$/.test(e.file)) throw new Error(`${at}.file: not a PLY file name`);
    return { id: e.id, file: e.file, pose: rows4(e.pose, `${at}.pose`), referencePose: rows4(e.referencePose, `${at}.referencePose`) };
  });
}

/** The built demo's fragments with their bytes on the way (every file is requested at once),
 * or null when this build serves none (a dev server started before `scripts/build.sh`): the
 * page then generates them. Started with the page, while the engine's wasm compiles. */
export async function fetchBuiltDemo(): Promise<{ fragments: BuiltDemoFragment[]; files: Promise<Uint8Array>[] } | null> {
  let res: Response;
  try {
    res = await fetch(`${BUILT_DEMO_URL}scene.json`);
  } catch {
    return null;
  }
  // A build without the files answers with the app's index.html (client routes).
  if (!res.ok || !(res.headers.get('content-type') ?? '').includes('json')) return null;
  const fragments = parseBuiltDemoScene(await res.json());
  const files = fragments.map(async (f) => {
    const r = await fetch(`${BUILT_DEMO_URL}${f.file}`);
    if (!r.ok) throw new Error(`${f.file}: HTTP ${r.status}`);
    return new Uint8Array(await r.arrayBuffer());
  });
  for (const f of files) f.catch(() => undefined);
  return { fragments, files };
}
