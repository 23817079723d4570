"""Benchmark cases (the reassembly bench's case format) from the real fracture pairs.

Usage: python3 scripts/bench/real_fracture_cases.py OUT_DIR
then:  target/release/pharos align-cases OUT_DIR --out est.json
       python3 ../shared/bench/reassembly/score.py OUT_DIR est.json

Taps are simulated as the bench generator does: points of A's fracture face (within 1% of the
diagonal of B at the ground truth, normals opposed), spread out, with Gaussian noise of 1/3/6%
of the diagonal (easy/medium/hard). Ground truth: the exact inverse of solution.json's T (see
the data's SOURCE.md; its GT field is not the inverse). FrescoDAM is skipped: its author marks
its transform invalid. Needs numpy and scipy. Fixed seeds.
"""
import json, os, sys, math, numpy as np
from scipy.spatial import cKDTree
here = os.path.dirname(os.path.abspath(__file__))
shared = os.path.normpath(os.path.join(here, '..', '..', '..', 'shared'))
sys.path.insert(0, os.path.join(shared, 'bench', 'reassembly'))
from score import read_ply_points
root = os.path.join(shared, 'data', 'real_fracture_pairs_aafr'); out = sys.argv[1]
pairs = {'FigurineS4': 'FigurineS4/fracture_1_2', 'Pot': 'Pot/fracture_1_2', 'FigurineS3': 'FigurineS3/fracture_1_2', 'FrescoRepair': 'FrescoRepair/fracture_2_3'}
levels = {'easy': (0.01, (3, 6)), 'medium': (0.03, (3, 6)), 'hard': (0.06, (3, 3))}
for name, rel in pairs.items():
    d = os.path.join(root, rel)
    sol = json.load(open(os.path.join(d, 'solution', 'solution.json')))
    T = np.array(sol['T'], float)
    gt = np.linalg.inv(T)
    PA, NA = read_ply_points(os.path.join(d, 'objects', 'obj1_challenge.ply'))
    PB, NB = read_ply_points(os.path.join(d, 'objects', 'obj2_challenge.ply'))
    NA = NA / np.linalg.norm(NA, axis=1, keepdims=True); NB = NB / np.linalg.norm(NB, axis=1, keepdims=True)
    diag = max(np.linalg.norm(PA.max(0) - PA.min(0)), np.linalg.norm(PB.max(0) - PB.min(0)))
    PBa = PB @ gt[:3, :3].T + gt[:3, 3]; NBa = NB @ gt[:3, :3].T
    tB = cKDTree(PBa); dist, j = tB.query(PA)
    near = dist < 0.01 * diag
    opp = np.einsum('ij,ij->i', NA, NBa[j]) < -0.5
    face = np.nonzero(near & opp)[0]
    print(f"{name}: diag {diag:.4f}; A points within 1% of B at gt: {near.sum()}, of them with opposed normals: {len(face)} (same-direction: {(near & (np.einsum('ij,ij->i', NA, NBa[j]) > 0.5)).sum()})")
    if len(face) < 20:
        face = np.nonzero(near)[0]
    tA, tBb = cKDTree(PA), cKDTree(PB)
    for lvl, (noise, npr) in levels.items():
        for s in range(3):
            rng = np.random.default_rng(1000 + 17 * s + 101 * list(levels).index(lvl))
            n = int(rng.integers(npr[0], npr[1] + 1))
            # spread choice
            cand = face[rng.choice(len(face), size=min(1500, len(face)), replace=False)]
            chosen = [cand[rng.integers(len(cand))]]
            for _ in range(n - 1):
                dd = np.min(np.linalg.norm(PA[cand][:, None] - PA[chosen][None], axis=-1), 1)
                good = cand[dd >= np.quantile(dd, 0.7)]
                chosen.append(good[rng.integers(len(good))])
            Q = PA[chosen]; sig = noise * diag / math.sqrt(3)
            _, ia = tA.query(Q + rng.normal(size=Q.shape) * sig)
            QB = (Q + rng.normal(size=Q.shape) * sig - T[:3, 3] * 0)  # in A frame
            QBb = (np.linalg.inv(gt)[:3, :3] @ QB.T).T + np.linalg.inv(gt)[:3, 3]
            _, ib = tBb.query(QBb)
            cid = f"{lvl}_{name}_{s:02d}"
            cd = os.path.join(out, cid); os.makedirs(cd, exist_ok=True)
            for src, dst in (('obj1_challenge.ply', 'fragA.ply'), ('obj2_challenge.ply', 'fragB.ply')):
                p = os.path.join(cd, dst)
                if not os.path.exists(p): os.symlink(os.path.join(d, 'objects', src), p)
            json.dump(dict(case_id=cid, format_version=1, fragA='fragA.ply', fragB='fragB.ply', n_points=[len(PA), len(PB)],
                           gt=gt.tolist(), pairs=[[int(a), int(b)] for a, b in zip(ia, ib)], diag=float(diag),
                           fragB_centroid=PB.mean(0).tolist(), params=dict(difficulty=lvl, shape=name, tap_noise=noise)),
                      open(os.path.join(cd, 'case.json'), 'w'), indent=1)
