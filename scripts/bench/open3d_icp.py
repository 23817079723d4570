#!/usr/bin/env python3
"""Open3D's ICP from the tapped pairs, as the reassembly benchmark's peer baseline (o3d_p2l /
o3d_p2p of ../shared/bench/reassembly/RESULTS.md): Horn's closed form (Kabsch, equal weights)
on the case's tapped pairs, then `registration_icp` point-to-plane (or point-to-point) with
max_correspondence_distance = d_T (a share of the larger bounding-box diagonal), at most 100
iterations, relative fitness and RMSE 1e-6. Writes estimates for score.py.

Usage: python3 scripts/bench/open3d_icp.py CASES_DIR OUT.json [--dT-frac 0.02] [--p2p]
Needs numpy and open3d (pip install open3d; on Debian also the libusb-1.0-0 package).
"""
import argparse
import json
import os
import time

import numpy as np
import open3d as o3d


def kabsch(a, b):
    """The rigid T (4x4) minimising sum |T b_i - a_i|^2."""
    ca, cb = a.mean(0), b.mean(0)
    h = (b - cb).T @ (a - ca)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = ca - r @ cb
    return t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases")
    ap.add_argument("out")
    ap.add_argument("--dT-frac", dest="dt", type=float, default=0.02)
    ap.add_argument("--p2p", action="store_true")
    args = ap.parse_args()
    dirs = sorted(d for d in (os.path.join(args.cases, x) for x in os.listdir(args.cases)) if os.path.isfile(os.path.join(d, "case.json")))
    est = {}
    ms = []
    for d in dirs:
        case = json.load(open(os.path.join(d, "case.json")))
        a = o3d.io.read_point_cloud(os.path.join(d, case.get("fragA", "fragA.ply")))
        b = o3d.io.read_point_cloud(os.path.join(d, case.get("fragB", "fragB.ply")))
        pa, pb = np.asarray(a.points), np.asarray(b.points)
        pairs = np.asarray(case["pairs"], dtype=int)
        diag = max(np.linalg.norm(pa.max(0) - pa.min(0)), np.linalg.norm(pb.max(0) - pb.min(0)))
        t0 = time.process_time()
        init = kabsch(pa[pairs[:, 0]], pb[pairs[:, 1]]) if len(pairs) >= 3 else np.eye(4)
        method = o3d.pipelines.registration.TransformationEstimationPointToPoint() if args.p2p else o3d.pipelines.registration.TransformationEstimationPointToPlane()
        crit = o3d.pipelines.registration.ICPConvergenceCriteria(relative_fitness=1e-6, relative_rmse=1e-6, max_iteration=100)
        r = o3d.pipelines.registration.registration_icp(b, a, args.dt * diag, init, method, crit)
        ms.append(1000 * (time.process_time() - t0))
        est[case.get("case_id", os.path.basename(d))] = {"T": np.asarray(r.transformation).tolist()}
    json.dump(est, open(args.out, "w"))
    print(f"open3d {'p2p' if args.p2p else 'p2l'} dT={100 * args.dt:g}%: {len(est)} cases, median {np.median(ms):.1f} ms CPU")


if __name__ == "__main__":
    main()
