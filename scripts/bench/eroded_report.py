#!/usr/bin/env python3
"""The eroded benchmark's table: one row per method and source, from score.py's per-case CSVs.

Usage: python3 scripts/bench/eroded_report.py OUT_DIR
       (OUT_DIR as `bash scripts/bench/eroded.sh OUT_DIR` leaves it: <method>.csv (score.py's
       per-case errors) and <method>.json (the estimates) of scripts/bench/baselines.sh)
"""
import csv
import json
import os
import statistics
import sys

METHODS = [('pharos', 'pharos (contact ICP)'), ('pharos-starts7', 'pharos --starts 7'),
           ('thesis-icp', "the thesis's ICP"), ('open3d-p2l', 'Open3D point-to-plane'),
           ('pharos-continuity', 'pharos --continuity')]


def main(out):
    print('| method | source | cases | strict | loose | median rot ° | median trans % | median ms |')
    print('|---|---|---|---|---|---|---|---|')
    for m, label in METHODS:
        path = os.path.join(out, f'{m}.csv')
        if not os.path.exists(path):
            continue
        rows = list(csv.DictReader(open(path)))
        est = json.load(open(os.path.join(out, f'{m}.json')))
        for source in sorted({r['shape'] for r in rows}) + ['all']:
            rs = [r for r in rows if source in ('all', r['shape'])]
            n = len(rs)
            strict = sum(r['success'] == 'True' for r in rs)
            loose = sum(r['success_loose'] == 'True' for r in rs)
            rot = statistics.median(float(r['rot_err_deg']) for r in rs)
            tr = statistics.median(float(r['trans_err_pct']) for r in rs)
            ms = [est[r['case_id']].get('ms', float('nan')) for r in rs if isinstance(est.get(r['case_id']), dict)]
            print(f'| {label} | {source} | {n} | {strict}/{n} ({100 * strict / n:.0f} %) | '
                  f'{loose}/{n} ({100 * loose / n:.0f} %) | {rot:.2f} | {tr:.2f} | '
                  f'{statistics.median(ms) if ms else float("nan"):.1f} |')


if __name__ == '__main__':
    main(sys.argv[1])
