#!/usr/bin/env python3
"""Contact of fragment B with fragment A at a pose: how much of B lies on A's surface.

Usage: python3 scripts/bench/contact.py CASES_DIR [est.json] [--json contact.json]
       (one case directory or a directory of case directories, the reassembly bench's format)

For a pose T (4x4, maps B's case frame into A's frame, the convention of case.json "gt" and
of the estimates files) the measure is
  fraction  the share of B's points whose distance to the nearest point of A is within
            two point spacings (spacing: the median nearest-neighbour distance in A);
  rms       the RMS of those points' distances (in the fragments' units; also given as a
            multiple of the spacing).
  inside    the share of B's points more than two spacings behind the tangent plane of
            their nearest point of A (within 10 spacings; A's normals point out of its
            material): B inside A's solid.
Only B's break touches A, so the fraction is a few per cent at a right pose; it tells a pose
that fits the break better than the ground truth (larger fraction, smaller RMS, no more inside)
from one that slid off it; `inside` catches a pose sunk into A, which can touch as much.
Printed per case for the ground truth ("gt") and, with est.json, for the estimate.
Importable: `Contact(PA, NA).at(PB, T)` -> dict(fraction, rms, rms_spacings, inside, spacing).
Needs numpy and scipy.
"""
import argparse
import json
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.normpath(os.path.join(HERE, '..', '..', '..', 'shared', 'bench', 'reassembly')))
from score import find_cases, parse_transform, read_ply_points  # noqa: E402

WITHIN_SPACINGS = 2.0


class Contact:
    """A's kd-tree and point spacing, built once per fragment A."""

    def __init__(self, PA, NA):
        self.PA, self.NA = PA, NA
        self.tree = cKDTree(PA)
        d, _ = self.tree.query(PA, k=2)  # k=2: the nearest point other than the point itself
        self.spacing = float(np.median(d[:, 1]))

    def at(self, PB, T):
        """Contact of B (points PB in B's frame) moved by T (B's frame -> A's frame)."""
        if T is None:
            return dict(fraction=0.0, rms=float('nan'), rms_spacings=float('nan'), inside=float('nan'),
                        spacing=self.spacing)
        Q = PB @ T[:3, :3].T + T[:3, 3]
        d, j = self.tree.query(Q)
        near = d < 10 * self.spacing
        behind = np.einsum('ij,ij->i', Q[near] - self.PA[j[near]], self.NA[j[near]]) < -WITHIN_SPACINGS * self.spacing
        close = d[d <= WITHIN_SPACINGS * self.spacing]
        rms = float(np.sqrt(np.mean(close ** 2))) if len(close) else float('nan')
        return dict(fraction=float(len(close) / len(PB)), rms=rms, rms_spacings=rms / self.spacing,
                    inside=float(behind.sum() / len(PB)), spacing=self.spacing)


def case_contacts(cases_dir, estimates=None):
    """{case_id: {"gt": contact, "est": contact or None}} for every case below cases_dir."""
    out = {}
    for cid, (case, cdir) in sorted(find_cases(cases_dir).items()):
        PA, NA = read_ply_points(os.path.join(cdir, case.get('fragA', 'fragA.ply')))
        PB, _ = read_ply_points(os.path.join(cdir, case.get('fragB', 'fragB.ply')))
        c = Contact(PA, NA / np.linalg.norm(NA, axis=1, keepdims=True))
        row = dict(gt=c.at(PB, np.asarray(case['gt'], float)), est=None)
        if estimates is not None:
            row['est'] = c.at(PB, parse_transform(estimates.get(cid)))
        out[cid] = row
    return out


def load_estimates(path):
    with open(path) as fh:
        est = json.load(fh)
    if isinstance(est, dict) and isinstance(est.get('estimates'), dict):
        est = est['estimates']
    return est


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('cases_dir')
    ap.add_argument('estimates', nargs='?')
    ap.add_argument('--json', help='write {case_id: {"gt": ..., "est": ...}} here')
    a = ap.parse_args(argv)
    rows = case_contacts(a.cases_dir, load_estimates(a.estimates) if a.estimates else None)
    print(f"contact: B's points within {WITHIN_SPACINGS:g} spacings of A (spacing: median NN distance in A)")
    print(f"{'case':<28} {'spacing':>10} {'gt frac':>8} {'gt rms/sp':>9} {'gt in':>6}" + (
        f" {'est frac':>8} {'est rms/sp':>10} {'est in':>6}" if a.estimates else ''))
    for cid, r in rows.items():
        g, e = r['gt'], r['est']
        line = (f"{cid:<28} {g['spacing']:>10.4g} {100 * g['fraction']:>7.2f}% {g['rms_spacings']:>9.3f}"
                f" {100 * g['inside']:>5.2f}%")
        if e is not None:
            line += f" {100 * e['fraction']:>7.2f}% {e['rms_spacings']:>10.3f} {100 * e['inside']:>5.2f}%"
        print(line)
    if a.json:
        with open(a.json, 'w') as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
