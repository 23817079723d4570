// The demo statue's scene.json as `pharos demo reassembly` writes it (the built demo's file
// list): read into flat row-major poses; anything else is refused with the field named.
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBuiltDemoScene } from '../src/reassembly/built-demo';

/** Where scripts/build.sh (run before npm test's suites) has `pharos demo reassembly` write. */
const BUILT = join(__dirname, '../public/demo/reassembly');
const ROWS = [
  [1, 0, 0, 5],
  [0, 0, -1, 0],
  [0, 1, 0, -2],
  [0, 0, 0, 1],
];

describe('the built demo scene', () => {
  it('reads what the build wrote with pharos demo reassembly', () => {
    const dir = BUILT;
    if (!existsSync(join(dir, 'scene.json'))) throw new Error(`${dir}/scene.json is missing: run scripts/build.sh`);
    const fragments = parseBuiltDemoScene(JSON.parse(readFileSync(join(dir, 'scene.json'), 'utf8')));
    expect(fragments.map((f) => f.id)).toEqual(['fragment-01', 'fragment-02', 'fragment-03', 'fragment-04', 'fragment-05', 'fragment-06']);
    for (const f of fragments) {
      expect(f.file).toBe(`${f.id}.ply`);
      // 60,000 points of x y z nx ny nz as doubles, after the header.
      const bytes = readFileSync(join(dir, f.file));
      expect(bytes.subarray(0, 4).toString()).toBe('ply\n');
      expect(bytes.length).toBeGreaterThan(60000 * 48);
      expect(f.pose).toHaveLength(16);
      expect(f.referencePose.slice(12)).toEqual([0, 0, 0, 1]);
    }
  });

  it('flattens the poses row by row', () => {
    const [f] = parseBuiltDemoScene({ fragments: [{ id: 'a', file: 'a.ply', pose: ROWS, referencePose: ROWS }] });
    expect(f.pose).toEqual([1, 0, 0, 5, 0, 0, -1, 0, 0, 1, 0, -2, 0, 0, 0, 1]);
  });

  it('refuses anything else, naming the field', () => {
    const ok = { id: 'a', file: 'a.ply', pose: ROWS, referencePose: ROWS };
    const bad: [unknown, RegExp][] = [
      [null, /no fragments/],
      [{ fragments: [] }, /no fragments/],
      [{ fragments: [{ ...ok, id: '' }] }, /fragments\[0\]\.id/],
      [{ fragments: [ok, { ...ok, file: '../etc/passwd.ply' }] }, /fragments\[1\]\.file/],
      [{ fragments: [{ ...ok, file: 'a.obj' }] }, /\.file: not a PLY/],
      [{ fragments: [{ ...ok, pose: ROWS.slice(0, 3) }] }, /\.pose: not a 4×4/],
      [{ fragments: [{ ...ok, referencePose: [[1, 0, 0], ...ROWS.slice(1)] }] }, /\.referencePose: not a 4×4/],
      [{ fragments: [{ ...ok, pose: [[NaN, 0, 0, 0], ...ROWS.slice(1)] }] }, /\.pose: not a 4×4 matrix of finite/],
    ];
    for (const [json, message] of bad) expect(() => parseBuiltDemoScene(json)).toThrow(message);
  });
});
