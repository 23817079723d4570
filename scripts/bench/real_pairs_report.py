#!/usr/bin/env python3
"""The real-pair benchmark's table: score.py's per-case errors and the contact measure, per pair.

Usage: python3 scripts/bench/real_pairs_report.py CASES_DIR est.json score.json
       (score.json: `score.py CASES_DIR est.json --json score.json`; est.json: `pharos
       align-cases`'s estimates, whose "ms" entries give the alignment time)

Prints a Markdown table, one row per pair (case.json params.shape) and an overall row: cases,
strict and loose success rates (score.py's flags: 2 deg and 1 % of the diagonal; 5 deg and
2 %), median rotation and translation errors, median alignment time, and the contact measure
of contact.py (share of B's points within two point spacings of A, and their RMS distance in
spacings) for the estimates and for the data's solution (the ground truth), medians over the
cases. Then every case that misses the loose threshold with its contact against the
solution's. Needs numpy and scipy.
"""
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from contact import case_contacts, load_estimates  # noqa: E402


def med(xs):
    xs = [x for x in xs if not (isinstance(x, float) and math.isnan(x))]
    return float(np.median(xs)) if xs else float('nan')


def fmt_err(x, digits):
    return 'fail' if math.isinf(x) else f'{x:.{digits}f}'


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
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
    more = 0
    print('Estimates outside the loose threshold (contact: estimate vs solution):')
    for r in bad:
        c = contact[r['case_id']]
        more += c['est']['fraction'] > c['gt']['fraction']
        print(f"- {r['case_id']}: {fmt_err(r['rot_err_deg'], 2)}°, {fmt_err(r['trans_err_pct'], 2)} %; "
              f"contact {100 * c['est']['fraction']:.2f} % vs {100 * c['gt']['fraction']:.2f} %, "
              f"RMS {c['est']['rms_spacings']:.2f} vs {c['gt']['rms_spacings']:.2f} spacings")
    print(f'{more} of {len(bad)} of them touch A more than the solution does.')
    return 0


if __name__ == '__main__':
    sys.exit(main())
