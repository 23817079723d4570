// The alternatives of a match (pharos_registration::hypotheses in the aligner worker, once the
// input settles): on the demo statue, a single tapped pair between fragments 03 and 05 leaves
// the turn about the normal to the ICP, and the seven starts refine to several distinct poses;
// the winner is the reference pose (within 2° and 1 %), its score is on the gauge, and "Next
// alternative" shows each of the others in turn (the gauge says which), then the winner again;
// a new pair drops them until they are verified again.
import { expect, test } from '@playwright/test';
import { correspondences, demoScene, invert, multiply, noise, poseError, ReassemblyPage, tapPairs, visiblePairs, type DemoFragment } from '../pages/reassembly-page';

test.use({ viewport: { width: 1280, height: 800 }, hasTouch: true });

test('a one-pair match shows its verified alternatives and cycles through them', async ({ page }) => {
  test.setTimeout(240_000);
  const demo = demoScene();
  const a = demo.get('fragment-03') as DemoFragment;
  const b = demo.get('fragment-05') as DemoFragment;
  const app = new ReassemblyPage(page);
  await app.goto();
  await app.ready();
  await app.assignByTap('fragment-03', 'fragment-05');
  const cands = await visiblePairs(app, demo, correspondences(a, b), 2);
  await tapPairs(app, cands.slice(0, 1), noise(7));
  let s = await app.until((x) => x.result?.verified === true && x.result.current, 'the alternatives verified');
  const r = s.result!;
  const truth = multiply(invert(a.referencePose), b.referencePose);
  const err = poseError(r.transform, truth, b.centroid, Math.max(a.diag, b.diag));
  console.log(`one pair 03-05: ${r.method}; ${r.alternatives.length} poses, scores ${r.alternatives.map((h) => h.score.toFixed(3)).join(', ')}; winner ${err.rotationDeg.toFixed(2)}° ${err.translationPct.toFixed(2)} %; uncertain ${r.uncertain}; alignment ${r.ms.toFixed(1)} ms, verification of 7 starts ${r.verifyMs?.toFixed(1)} ms in the worker`);
  expect(r.method).toBe('one-pair-and-normal');
  expect(r.alternatives.length).toBeGreaterThan(2);
  expect(err.rotationDeg).toBeLessThan(2);
  expect(err.translationPct).toBeLessThan(1);
  expect(r.alternatives.every((h, k) => k === 0 || h.score <= r.alternatives[0].score)).toBe(true);
  const gauge = page.locator('.gauge-text');
  await expect(gauge).toContainText(`score ${r.alternatives[0].score.toFixed(3)} (1 of ${r.alternatives.length})`);
  await expect(page.locator('.uncertain-badge')).toBeHidden();

  const next = page.getByRole('button', { name: 'Next alternative' });
  for (let k = 1; k <= r.alternatives.length; k++) {
    await next.click();
    const shown = k % r.alternatives.length;
    s = await app.until((x) => x.result?.alternative === shown, `alternative ${shown} shown`);
    expect(s.result!.transform).toEqual(r.alternatives[shown].transform);
    expect(s.result!.score).toBe(r.alternatives[shown].score);
    await expect(gauge).toContainText(`(${shown + 1} of ${r.alternatives.length})`);
  }

  // a second pair: a new result, not verified until the input settles again
  await tapPairs(app, cands.slice(1, 2), noise(8));
  s = await app.until((x) => x.pairs.length === 2 && x.result?.current === true, 'the result of two pairs');
  await app.until((x) => x.result?.verified === true, 'verified again');
  expect(app.errors).toEqual([]);
});
