#!/usr/bin/env python3
"""The real-pair benchmark's table: score.py's per-case errors and the contact measure, per pair.

Usage: python3 scripts/bench/real_pairs_report.py CASES_DIR est.json score.json [--polished P.json]
       (score.json: `score.py CASES_DIR est.json --json score.json`; est.json: `pharos
       align-cases`'s estimates, whose "ms" entries give the alignment time; P.json: `pharos
       align-cases` on the cases written by `real_fracture_cases.py --polish`, the ICP run
       from each case's solution: the solution refined on the break)

Prints a Markdown table, one row per pair (case.json params.shape) and an overall row: cases,
strict and loose success rates (score.py's flags: 2 deg and 1 % of the diagonal; 5 deg and
2 %), median rotation and translation errors, median alignment time, and the contact measure
of contact.py (share of B's points within two point spacings of A, and their RMS distance in
spacings) for the estimates and for the data's solution (the ground truth), medians over the
cases. Then every case that misses the loose threshold, with its contact against the
solution's and its verdict. With --polished: "fits better than the solution" when the estimate
is within the loose threshold of the refined solution and that refined pose touches A at least
as much as the solution (fraction), as closely (RMS at most 10 % more) and no deeper inside A
(at most 0.5 points in a hundred more); else "wrong". Then the share of cases within the loose
threshold or fitting better. Needs numpy and scipy.
"""
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from contact import Contact, case_contacts, load_estimates  # noqa: E402
from score import find_cases, parse_transform, pose_errors, read_ply_points  # noqa: E402  (via contact)


def med(xs):
    xs = [x for x in xs if not (isinstance(x, float) and math.isnan(x))]
    return float(np.median(xs)) if xs else float('nan')


def fmt_err(x, digits):
    return 'fail' if math.isinf(x) else f'{x:.{digits}f}'


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    polished = None
    if '--polished' in argv:
        k = argv.index('--polished')
        polished = load_estimates(argv[k + 1])
        argv = argv[:k] + argv[k + 2:]
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    cases_dir, est_path, score_path = argv
    est = load_estimates(est_path)
    with open(score_path) as fh:
        scored = json.load(fh)['cases']  # score.py's rows: rot_err_deg, trans_err_pct, success, ...
    contact = case_contacts(cases_dir, est)
    groups = {}
    for r in scored:
        groups.setdefault(r['shape'], []).append(r)
    order = sorted(groups) + ['all']
    groups['all'] = scored

    print('| pair | cases | strict | loose | median rot ° | median trans % | median ms '
          '| contact est / solution | RMS est / solution (spacings) |')
    print('|---|---|---|---|---|---|---|---|---|')
    for g in order:
        rs = groups[g]
        ids = [r['case_id'] for r in rs]
        ms = [est[c]['ms'] for c in ids if isinstance(est.get(c), dict) and 'ms' in est[c]]
        ce = [contact[c]['est']['fraction'] for c in ids]
        cg = [contact[c]['gt']['fraction'] for c in ids]
        re = [contact[c]['est']['rms_spacings'] for c in ids]
        rg = [contact[c]['gt']['rms_spacings'] for c in ids]
        strict = sum(bool(r['success']) for r in rs)
        loose = sum(bool(r['success_loose']) for r in rs)
        print(f"| {g} | {len(rs)} | {strict}/{len(rs)} ({100 * strict / len(rs):.0f} %) "
              f"| {loose}/{len(rs)} ({100 * loose / len(rs):.0f} %) "
              f"| {fmt_err(med([r['rot_err_deg'] for r in rs]), 2)} "
              f"| {fmt_err(med([r['trans_err_pct'] for r in rs]), 2)} | {med(ms):.1f} "
              f"| {100 * med(ce):.2f} % / {100 * med(cg):.2f} % | {med(re):.2f} / {med(rg):.2f} |")

    bad = [r for r in scored if not r['success_loose']]
    print()
    if not bad:
        print('Every estimate is within the loose threshold.')
        return 0
    cases = find_cases(cases_dir)
    better = 0
    print('Estimates outside the loose threshold (contact, RMS, inside: estimate vs solution):')
    for r in bad:
        cid = r['case_id']
        e, g = contact[cid]['est'], contact[cid]['gt']
        line = (f"- {cid}: {fmt_err(r['rot_err_deg'], 2)}°, {fmt_err(r['trans_err_pct'], 2)} %; "
                f"contact {100 * e['fraction']:.2f} % vs {100 * g['fraction']:.2f} %, "
                f"RMS {e['rms_spacings']:.2f} vs {g['rms_spacings']:.2f} spacings, "
                f"inside {100 * e['inside']:.2f} % vs {100 * g['inside']:.2f} %")
        if polished is not None:
            case, cdir = cases[cid]
            T_ref = parse_transform(polished.get(cid))
            T_est = parse_transform(est.get(cid))
            c_b = np.asarray(case['fragB_centroid'], float)
            rot, tr = pose_errors(T_est, T_ref, c_b, float(case['diag'])) if T_ref is not None else (math.inf, math.inf)
            PA, NA = read_ply_points(os.path.join(cdir, case.get('fragA', 'fragA.ply')))
            PB, _ = read_ply_points(os.path.join(cdir, case.get('fragB', 'fragB.ply')))
            p = Contact(PA, NA / np.linalg.norm(NA, axis=1, keepdims=True)).at(PB, T_ref)
            sol_rot, sol_tr = pose_errors(T_ref, np.asarray(case['gt'], float), c_b, float(case['diag']))
            refined_fits = (p['fraction'] >= g['fraction'] and p['rms_spacings'] <= 1.1 * g['rms_spacings']
                            and p['inside'] <= g['inside'] + 0.005)
            fits = refined_fits and rot < 5.0 and tr < 2.0
            better += fits
            line += (f"; the refined solution ({sol_rot:.2f}°, {sol_tr:.2f} % from the solution; contact "
                     f"{100 * p['fraction']:.2f} %, RMS {p['rms_spacings']:.2f}, inside {100 * p['inside']:.2f} %) "
                     f"is {fmt_err(rot, 2)}°, {fmt_err(tr, 2)} % away: "
                     + ('fits better than the solution' if fits else 'wrong'))
        print(line)
    if polished is not None:
        n = len(scored)
        ok = n - len(bad) + better
        print(f'{better} of {len(bad)} fit the break better than the solution; within the loose threshold '
              f'or fitting better: {ok}/{n} ({100 * ok / n:.0f} %).')
    return 0


if __name__ == '__main__':
    sys.exit(main())
