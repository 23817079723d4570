#!/usr/bin/env python3
"""Eroded benchmark cases: two pieces of a real scan whose break surfaces no longer touch.

Usage: python3 scripts/bench/eroded_cases.py OUT_DIR [--draws 8] [--gap 0.01] [--lines 1]
                                              [--sources bunny,Pot]
then:  target/release/pharos align-cases OUT_DIR --out est.json [--continuity]
       python3 ../shared/bench/reassembly/score.py OUT_DIR est.json
(`bash scripts/bench/eroded.sh` does all of it, with and without the constraints.)

Sources (B is given in A's frame at its true place, then eroded, then re-posed):
- bunny: the Stanford bunny (a real scan; the reassembly bench's meshes/bunny.obj) broken in two
  by the bench's make_fixtures.py (k = 2, its "easy" break: no chips, no weathering, no noise),
  one seed per draw.
- Pot: the real pot sherd pair of ../shared/data/real_fracture_pairs_aafr at the dataset's
  solution (its estimates agree with it to 0.3°, BENCHMARKS.md "Real fracture pairs").

Erosion, on each side independently: the points of the break face (within 1 % of the diagonal
of the other piece, normals opposed) sink into their own material along their normal by
gap/2 plus up to three Gaussian blobs (σ = 0.3 × the face's extent, depth up to `gap` each),
so the two faces keep a slab of at least `gap` between them and are no longer complementary;
the outer skin recedes with the face (skin points closer to the other piece than the local
depth are removed). `params.contact_at_truth` (B's points within 2 spacings of A at the
solution) says that nothing touches.

Continuity marks (what the user draws in the app), under `continuity` in case.json:
- skin: a patch of the outer skin around one rim point (skin points within 6 % of the
  diagonal of the other piece and 8 % of that point, normals within 60° of the skin's
  normal there: one surface, not a thin wall's other side), on both pieces;
- lines: one feature line crossing the gap (a painted band's edge): the skin points (within
  15 % of the diagonal of the rim point and of the other piece, normals as the patch's)
  within 1.5 point spacings of a plane through the rim point that holds the break's mean
  normal and the skin's normal there (turned by up to 30° about the latter), the branch
  through the rim point (steps of at most 6 spacings), on both pieces; with --lines N, N − 1
  more through rim points 4-8 % of the diagonal away.
Indices are 0-based into fragA.ply / fragB.ply. `continuity` is read by `pharos align-cases
--continuity`; score.py ignores it.

Taps: 3-5 on A's eroded face, 3 % of the diagonal of noise on each side (as the real pairs);
the B tap is the B point nearest to the noisy A tap mapped into B's frame, so a tap pair is
`gap` apart or more at the truth. Needs numpy and scipy. Fixed seeds.
"""
import argparse
import json
import math
import os
import sys
import tempfile

import numpy as np
from scipy.spatial import cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from real_fracture_cases import (SHARED, apply, load_pair, random_rotation, rigid_inv,  # noqa: E402
                                 spread_taps, unit, write_bench_ply)
from score import read_ply_points  # noqa: E402  (on the path through real_fracture_cases)

sys.path.insert(0, os.path.join(SHARED, 'bench', 'reassembly'))
SKIN_BAND = 0.06     # skin within this share of the diagonal of the other piece
PATCH_RADIUS = 0.08  # ... and of the patch's rim point
LINE_REACH = 0.15    # a line's points: within this share of the diagonal of both
TAP_NOISE = 0.03


def source_bunny(seed):
    """A bunny broken in two by make_fixtures (k = 2, easy): A, and B in A's frame at the truth."""
    import make_fixtures as mf  # noqa: E402  (numpy + scipy; slow import: only when used)
    with tempfile.TemporaryDirectory() as tmp:
        case = mf.generate_case('bunny', seed, 'easy', k=2, n_points=30000, out_dir=tmp)
        PA, NA = read_ply_points(os.path.join(tmp, 'fragA.ply'))
        PB, NB = read_ply_points(os.path.join(tmp, 'fragB.ply'))
    gt = np.array(case['gt'], float)
    return PA, unit(NA), apply(gt, PB), unit(NB) @ gt[:3, :3].T


def source_pot():
    _, T, PA, NA, PB, NB = load_pair('Pot')
    gt = rigid_inv(T)
    return PA, NA, apply(gt, PB), NB @ gt[:3, :3].T


def face_of(P, N, Q, NQ, diag):
    """Points of P on the break with Q: within 1 % of diag of Q, normals opposed."""
    d, j = cKDTree(Q).query(P)
    return (d < 0.01 * diag) & (np.einsum('ij,ij->i', N, NQ[j]) < -0.5), d


def erode(rng, P, N, Q, NQ, diag, gap):
    """P's break face sunk by gap/2 + blobs along -N, the skin receding with it. Returns the
    kept points, normals, the face mask (of the kept points) and the blob parameters."""
    face, d = face_of(P, N, Q, NQ, diag)
    F = P[face]
    extent = float(np.linalg.norm(F.max(0) - F.min(0)))
    depth = np.full(len(F), gap / 2)
    blobs = []
    for _ in range(int(rng.integers(1, 4))):
        c = F[rng.integers(len(F))]
        amp, sigma = float(rng.uniform(0, gap)), 0.3 * extent
        depth += amp * np.exp(-((F - c) ** 2).sum(1) / (2 * sigma ** 2))
        blobs.append(dict(center=c.tolist(), depth=amp, sigma=sigma))
    P = P.copy()
    P[face] -= depth[:, None] * N[face]
    # the skin recedes: a skin point closer to the other piece than the depth of the nearest
    # face point goes (its material is gone)
    skin = ~face
    _, k = cKDTree(F).query(P[skin])
    keep = np.ones(len(P), bool)
    keep[np.nonzero(skin)[0]] = d[skin] >= depth[k]
    return P[keep], N[keep], face[keep], blobs


def skin_patch(P, N, face, Qorig, diag, centre, ref_normal, spacing, plane_normal):
    """Skin of the patch around `centre` (one surface: normals within 60° of `ref_normal`, so
    a thin wall's other side is not in it) and the line (the skin's points near the plane
    through `centre` with normal `plane_normal`, over a longer reach), as index arrays into P."""
    dq, _ = cKDTree(Qorig).query(P)
    near = np.linalg.norm(P - centre, axis=1)
    skin = (~face) & (N @ ref_normal > 0.5)
    idx = np.nonzero(skin & (dq < SKIN_BAND * diag) & (near < PATCH_RADIUS * diag))[0]
    reach = np.nonzero(skin & (dq < LINE_REACH * diag) & (near < LINE_REACH * diag))[0]
    line = reach[np.abs((P[reach] - centre) @ plane_normal) < 1.5 * spacing]
    return idx, connected(P, line, centre, 6 * spacing)


def connected(P, ids, centre, step):
    """The points of `ids` reachable from the one nearest `centre` by steps of at most `step`
    (one branch of a plane's section, as one stroke draws it)."""
    if len(ids) == 0:
        return ids
    tree = cKDTree(P[ids])
    seen = {int(np.argmin(np.linalg.norm(P[ids] - centre, axis=1)))}
    todo = list(seen)
    while todo:
        for j in tree.query_ball_point(P[ids[todo.pop()]], step):
            if j not in seen:
                seen.add(j)
                todo.append(j)
    return ids[sorted(seen)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('out')
    ap.add_argument('--draws', type=int, default=8, help='cases per source (default 8)')
    ap.add_argument('--gap', type=float, default=0.01, help='slab removed, share of the diagonal (0.01)')
    ap.add_argument('--sources', default='bunny,Pot')
    ap.add_argument('--lines', type=int, default=1, help='feature lines drawn across the gap (1)')
    a = ap.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    sources = a.sources.split(',')
    for si, name in enumerate(sources):
        if name not in ('bunny', 'Pot'):
            ap.error(f'unknown source {name} (bunny, Pot)')
        pot = source_pot() if name == 'Pot' else None
        for s in range(a.draws):
            seed = 20261224 + 1000 * si + s
            rng = np.random.default_rng(seed)
            PA, NA, PBa, NBa = pot if pot is not None else source_bunny(seed)
            diag = float(max(np.linalg.norm(PA.max(0) - PA.min(0)), np.linalg.norm(PBa.max(0) - PBa.min(0))))
            gap = a.gap * diag
            EA, ENA, faceA, blobsA = erode(rng, PA, NA, PBa, NBa, diag, gap)
            EB, ENB, faceB, blobsB = erode(rng, PBa, NBa, PA, NA, diag, gap)
            spacing = float(np.median(cKDTree(EA).query(EA, k=2)[0][:, 1]))
            dmin = float(cKDTree(EA).query(EB)[0].min())
            touching = float(np.mean(cKDTree(EA).query(EB)[0] <= 2 * spacing))
            # the patch: a rim point of A's face (the face point nearest A's skin), the line's plane
            fidx = np.nonzero(faceA)[0]
            dskin, _ = cKDTree(EA[~faceA]).query(EA[fidx])
            rim = fidx[dskin < 2 * spacing] if np.any(dskin < 2 * spacing) else fidx
            centre = EA[rim[rng.integers(len(rim))]]
            nf = unit(-ENA[fidx].mean(0, keepdims=True))[0]
            skin_idx = np.nonzero(~faceA)[0]
            ref = ENA[skin_idx[np.argmin(np.linalg.norm(EA[skin_idx] - centre, axis=1))]]
            # the line's plane holds the break's normal and the skin's normal (it crosses the gap
            # square to the rim), turned by up to 30° about the skin's normal
            pn = unit(np.cross(nf, ref)[None])[0]
            turn = rng.uniform(-1, 1) * math.radians(30)
            pn = pn * math.cos(turn) + np.cross(ref, pn) * math.sin(turn)
            skinA, lineA = skin_patch(EA, ENA, faceA, PBa, diag, centre, ref, spacing, pn)
            skinB, lineB = skin_patch(EB, ENB, faceB, PA, diag, centre, ref, spacing, pn)
            lines = [[lineA.tolist(), lineB.tolist()]]
            # more lines (--lines): through other rim points 4-8 % of the diagonal away on the
            # same skin, drawn from their own generator so the first line's cases stay the same
            extra = np.random.default_rng(seed + 7)
            far = rim[(np.linalg.norm(EA[rim] - centre, axis=1) > 0.04 * diag)
                      & (np.linalg.norm(EA[rim] - centre, axis=1) < 0.08 * diag)]
            for _ in range(a.lines - 1):
                if len(far) == 0:
                    break
                c2 = EA[far[extra.integers(len(far))]]
                r2 = ENA[skin_idx[np.argmin(np.linalg.norm(EA[skin_idx] - c2, axis=1))]]
                if r2 @ ref < 0.5:
                    continue
                p2 = unit(np.cross(nf, r2)[None])[0]
                t2 = extra.uniform(-1, 1) * math.radians(30)
                p2 = p2 * math.cos(t2) + np.cross(r2, p2) * math.sin(t2)
                _, la = skin_patch(EA, ENA, faceA, PBa, diag, c2, ref, spacing, p2)
                _, lb = skin_patch(EB, ENB, faceB, PA, diag, c2, ref, spacing, p2)
                lines.append([la.tolist(), lb.tolist()])
            # B re-posed: M maps A's frame (B at the truth) to B's case frame
            R = random_rotation(rng)
            M = np.eye(4)
            M[:3, :3] = R
            M[:3, 3] = EA.mean(0) + rng.uniform(-0.5, 0.5, 3) * diag - R @ EB.mean(0)
            PBc = apply(M, EB).astype(np.float32).astype(float)
            NBc = ENB @ R.T
            gt = rigid_inv(M)
            n = int(rng.integers(3, 6))
            Q = EA[spread_taps(rng, EA, fidx, n)]
            sig = TAP_NOISE * diag / math.sqrt(3)
            _, ia = cKDTree(EA).query(Q + rng.normal(size=Q.shape) * sig)
            _, ib = cKDTree(PBc).query(apply(M, Q + rng.normal(size=Q.shape) * sig))
            cid = f'eroded_{name}_{s:02d}'
            cd = os.path.join(a.out, cid)
            os.makedirs(cd, exist_ok=True)
            write_bench_ply(os.path.join(cd, 'fragA.ply'), EA, ENA)
            write_bench_ply(os.path.join(cd, 'fragB.ply'), PBc, NBc)
            EA32 = EA.astype(np.float32).astype(float)
            case = dict(case_id=cid, format_version=1, fragA='fragA.ply', fragB='fragB.ply',
                        n_points=[len(EA), len(EB)], gt=gt.tolist(),
                        pairs=[[int(i), int(j)] for i, j in zip(ia, ib)],
                        pair_points=[[EA32[i].tolist(), PBc[j].tolist()] for i, j in zip(ia, ib)],
                        diag=diag, fragB_centroid=PBc.mean(0).tolist(),
                        continuity=dict(skin=[skinA.tolist(), skinB.tolist()],
                                        lines=lines),
                        params=dict(difficulty='eroded', shape=name, seed=seed, gap=a.gap, gap_abs=gap,
                                    min_distance_at_truth=dmin, contact_at_truth=touching,
                                    blobs=dict(A=blobsA, B=blobsB), tap_noise=TAP_NOISE, n_pairs=n,
                                    repose=M.tolist()))
            with open(os.path.join(cd, 'case.json'), 'w') as fh:
                json.dump(case, fh, indent=1)
            print(f'{cid}: A {len(EA)} B {len(EB)} points; nearest B-A {dmin / diag * 100:.2f} % of diag, '
                  f'touching {touching * 100:.2f} %; skin {len(skinA)}/{len(skinB)}, lines {[(len(x), len(y)) for x, y in lines]}',
                  flush=True)


if __name__ == '__main__':
    main()
