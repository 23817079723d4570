#!/usr/bin/env python3
"""Benchmark cases (the reassembly bench's case format) from the real fracture pairs.

Usage: python3 scripts/bench/real_fracture_cases.py OUT_DIR [--draws 8] [--level real]
                                                    [--link-a] [--polish DIR]
then:  target/release/pharos align-cases OUT_DIR --out est.json
       python3 ../shared/bench/reassembly/score.py OUT_DIR est.json
(`bash scripts/bench/real-pairs.sh` does all of it and prints the table.)

Pairs: FigurineS3, FigurineS4, Pot, FrescoRepair of ../shared/data/real_fracture_pairs_aafr.
FrescoDAM is skipped: its author marks its transform invalid (`solution_invalid/`).

Each case (`<level>_<pair>_<jj>`, --draws per pair, default 8, so 32 cases):
- fragA.ply: A as in the data (A's frame is the case's reference frame), written in the
  bench's PLY format (float32 x y z nx ny nz, unit normals; the data's files are float64 with
  colours, and FrescoRepair's normals are not unit length). --link-a symlinks the original
  instead (pharos align-cases and score.py both read it).
- fragB.ply: B re-posed by a random rigid motion M (uniform random rotation; B's centroid
  put uniformly within +-diag/2 of A's centroid per axis), positions and normals, bench format.
- gt: maps B's case frame onto A's frame. With the data's solution T (obj2_challenge = T . B
  at its true place, so inv(T) maps B's challenge frame into A's; the exact inverse, see the
  data's SOURCE.md: its GT field is not the inverse) and M (B's challenge frame -> B's case
  frame): gt = inv(T) . inv(M). Checked: gt applied to the re-posed B (float64, before the
  float32 write) equals inv(T) applied to the original B to 1e-9.
- taps: points of A's fracture face (A points within 1 % of the diagonal of B at the solution,
  normals opposed), spread out (randomised farthest-point choice); each tap gets independent
  isotropic Gaussian noise on A and on B of RMS length tap_noise x diag; the A tap is the A
  point nearest to its noisy position, the B tap the B point nearest to its noisy position
  mapped into B's case frame (by inv(gt)).

Levels: real (default, the issue's setting: 3 % noise, 3-5 taps), and the bench ladder's
easy (1 %, 3-6), medium (3 %, 3-6), hard (6 %, 3 taps); `--level all` writes all four.
Every case is re-posed. Needs numpy and scipy. Fixed seeds: the same cases on every run
(given the same numpy version).
"""
import argparse
import json
import math
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, '..', '..', '..', 'shared'))
sys.path.insert(0, os.path.join(SHARED, 'bench', 'reassembly'))
from score import read_ply_points  # noqa: E402  (the bench's reader; reads float64 + colour too)

ROOT = os.path.join(SHARED, 'data', 'real_fracture_pairs_aafr')
# pair name -> folder (obj1 = A, obj2 = B)
PAIRS = {'FigurineS3': 'FigurineS3/fracture_1_2', 'FigurineS4': 'FigurineS4/fracture_1_2',
         'Pot': 'Pot/fracture_1_2', 'FrescoRepair': 'FrescoRepair/fracture_2_3'}
# level -> (tap noise as a fraction of diag (RMS length), (min, max) taps)
LEVELS = {'real': (0.03, (3, 5)), 'easy': (0.01, (3, 6)), 'medium': (0.03, (3, 6)), 'hard': (0.06, (3, 3))}

PLY_HEADER = ("ply\nformat binary_little_endian 1.0\ncomment reassembly-bench fragment\n"
              "element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\nend_header\n")


def write_bench_ply(path, P, N):
    """The bench's exact format: header above, N records of 6 little-endian float32."""
    rec = np.hstack([P, N]).astype('<f4')
    with open(path, 'wb') as fh:
        fh.write(PLY_HEADER.format(n=len(P)).encode('ascii'))
        fh.write(rec.tobytes())


def unit(N):
    return N / np.linalg.norm(N, axis=1, keepdims=True)


def apply(T, P):
    """x -> R x + t for rows of P (T 4x4)."""
    return P @ T[:3, :3].T + T[:3, 3]


def random_rotation(rng):
    """Uniform random rotation: a normalised 4-D Gaussian is a uniform unit quaternion."""
    w, x, y, z = unit(rng.normal(size=(1, 4)))[0]
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rigid_inv(T):
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def load_pair(name):
    d = os.path.join(ROOT, PAIRS[name])
    sol = json.load(open(os.path.join(d, 'solution', 'solution.json')))
    T = np.array(sol['T'], float)  # B at its true place (A's frame) -> B's challenge frame
    PA, NA = read_ply_points(os.path.join(d, 'objects', 'obj1_challenge.ply'))
    PB, NB = read_ply_points(os.path.join(d, 'objects', 'obj2_challenge.ply'))
    return d, T, PA, unit(NA), PB, unit(NB)


def fracture_face(PA, NA, PBa, NBa, diag):
    """Indices of A's points on the break: within 1 % of diag of B at the solution (B's points
    PBa already in A's frame), normals opposed (dot < -0.5); all near points if too few."""
    dist, j = cKDTree(PBa).query(PA)
    near = dist < 0.01 * diag
    opp = np.einsum('ij,ij->i', NA, NBa[j]) < -0.5
    face = np.nonzero(near & opp)[0]
    return face if len(face) >= 20 else np.nonzero(near)[0], int(near.sum())


def spread_taps(rng, PA, face, n):
    """n spread-out points of the face: a random first one, then each next one at random among
    the candidates whose distance to the chosen ones is in the top 30 %."""
    cand = face[rng.choice(len(face), size=min(1500, len(face)), replace=False)]
    chosen = [cand[rng.integers(len(cand))]]
    for _ in range(n - 1):
        dd = np.min(np.linalg.norm(PA[cand][:, None] - PA[chosen][None], axis=-1), 1)
        good = cand[dd >= np.quantile(dd, 0.7)]
        chosen.append(good[rng.integers(len(good))])
    return np.array(chosen)


def write_polish(root, cid, cd, case, PA, face, PBc, gt, seed):
    """The case again under root/cid with exact pairs at the dataset's solution (six spread
    points of A's face and the points of B nearest them there) and links to its PLYs: aligned
    by `pharos align-cases`, it is the ICP run from the solution itself, the solution refined
    on the break (real_pairs_report.py --polished compares the estimates with it)."""
    pd = os.path.join(root, cid)
    os.makedirs(pd, exist_ok=True)
    for f in ('fragA.ply', 'fragB.ply'):
        link = os.path.join(pd, f)
        if os.path.lexists(link):
            os.remove(link)
        os.symlink(os.path.abspath(os.path.join(cd, f)), link)
    ia = spread_taps(np.random.default_rng(seed + 1), PA, face, 6)
    _, ib = cKDTree(PBc).query(apply(rigid_inv(gt), PA[ia]))
    polish = dict(case, pairs=[[int(i), int(j)] for i, j in zip(ia, ib)],
                  pair_points=[[PA[i].tolist(), PBc[j].tolist()] for i, j in zip(ia, ib)])
    with open(os.path.join(pd, 'case.json'), 'w') as fh:
        json.dump(polish, fh, indent=1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('out')
    ap.add_argument('--draws', type=int, default=8, help='cases per pair and level (default 8)')
    ap.add_argument('--level', default='real', choices=list(LEVELS) + ['all'])
    ap.add_argument('--link-a', action='store_true', help="symlink the data's A file instead of writing it")
    ap.add_argument('--polish', metavar='DIR', help='also write each case with exact pairs at the solution there')
    ap.add_argument('--pairs', default=','.join(PAIRS), help='comma-separated subset of ' + ','.join(PAIRS))
    a = ap.parse_args(argv)
    levels = list(LEVELS) if a.level == 'all' else [a.level]
    unknown = set(a.pairs.split(',')) - set(PAIRS)
    if unknown:
        ap.error(f"unknown pairs: {', '.join(sorted(unknown))}")
    os.makedirs(a.out, exist_ok=True)
    for pi, name in enumerate(PAIRS):
        if name not in a.pairs.split(','):
            continue
        d, T, PA, NA, PB, NB = load_pair(name)
        gt0 = rigid_inv(T)  # B's challenge frame -> A's frame (the solution pose)
        diag = max(np.linalg.norm(PA.max(0) - PA.min(0)), np.linalg.norm(PB.max(0) - PB.min(0)))
        PBa, NBa = apply(gt0, PB), NB @ gt0[:3, :3].T  # B at the solution, in A's frame
        face, n_near = fracture_face(PA, NA, PBa, NBa, diag)
        print(f"{name}: diag {diag:.4g}; A points within 1 % of B at the solution: {n_near}, "
              f"on the face (normals opposed): {len(face)}")
        PA32 = PA.astype(np.float32).astype(float)  # A as the case file stores it
        tA = cKDTree(PA if a.link_a else PA32)
        for lvl in levels:
            noise, (nmin, nmax) = LEVELS[lvl]
            for s in range(a.draws):
                seed = 20261223 + 1000 * pi + 100 * list(LEVELS).index(lvl) + s
                rng = np.random.default_rng(seed)
                # M: B's challenge frame -> B's case frame. Rotation about B's centroid cB, then
                # the centroid moved to A's centroid plus a uniform offset of +-diag/2 per axis.
                R = random_rotation(rng)
                cB = PB.mean(0)
                M = np.eye(4)
                M[:3, :3] = R
                M[:3, 3] = PA.mean(0) + rng.uniform(-0.5, 0.5, 3) * diag - R @ cB
                PBc, NBc = apply(M, PB), NB @ R.T  # B in its case frame
                gt = gt0 @ rigid_inv(M)  # B's case frame -> A's frame
                err = np.abs(apply(gt, PBc) - PBa).max()
                assert err < 1e-9, f"{name}: gt . M != solution ({err:.3g})"
                assert np.abs(NBc @ gt[:3, :3].T - NBa).max() < 1e-9
                # the file stores float32: what the tools see
                PBc32 = PBc.astype(np.float32).astype(float)
                err32 = np.abs(apply(gt, PBc32) - PBa).max() / diag
                assert err32 < 1e-6, f"{name}: float32 B off by {err32:.3g} diag"
                # taps
                n = int(rng.integers(nmin, nmax + 1))
                Q = PA[spread_taps(rng, PA, face, n)]
                sig = noise * diag / math.sqrt(3)  # per coordinate, so the RMS length is noise*diag
                _, ia = tA.query(Q + rng.normal(size=Q.shape) * sig)
                QBc = apply(rigid_inv(gt), Q + rng.normal(size=Q.shape) * sig)  # A's frame -> B's case frame
                _, ib = cKDTree(PBc32).query(QBc)
                cid = f"{lvl}_{name}_{s:02d}"
                cd = os.path.join(a.out, cid)
                os.makedirs(cd, exist_ok=True)
                pa = os.path.join(cd, 'fragA.ply')
                if os.path.lexists(pa):
                    os.remove(pa)
                if a.link_a:
                    os.symlink(os.path.join(d, 'objects', 'obj1_challenge.ply'), pa)
                    PAs = PA
                else:
                    write_bench_ply(pa, PA, NA)
                    PAs = PA32
                write_bench_ply(os.path.join(cd, 'fragB.ply'), PBc, NBc)
                case = dict(case_id=cid, format_version=1, fragA='fragA.ply', fragB='fragB.ply',
                            n_points=[len(PA), len(PB)], gt=gt.tolist(),
                            pairs=[[int(i), int(j)] for i, j in zip(ia, ib)],
                            pair_points=[[PAs[i].tolist(), PBc32[j].tolist()] for i, j in zip(ia, ib)],
                            diag=float(diag), fragB_centroid=PBc32.mean(0).tolist(),
                            params=dict(difficulty=lvl, shape=name, source=PAIRS[name], seed=seed, tap_noise=noise,
                                        tap_noise_abs=float(noise * diag), n_pairs=n, repose=M.tolist(),
                                        n_matching_face_points=int(len(face))))
                with open(os.path.join(cd, 'case.json'), 'w') as fh:
                    json.dump(case, fh, indent=1)
                if a.polish:
                    write_polish(a.polish, cid, cd, case, PA, face, PBc32, gt, seed)
    return 0


if __name__ == '__main__':
    sys.exit(main())
