//! Registration tests on the benchmark's sample cases (read from `shared/` beside the
//! repository) and on synthetic data: ICP convergence within the strict thresholds,
//! coherence under perturbed taps, an interpenetrating start.

use super::*;
use gls_core::linalg::{self, norm, sub, V3};
use pharos_formats::parse_ply;
use std::path::PathBuf;

pub(crate) struct Case {
    pub a: pharos_formats::Cloud,
    pub b: pharos_formats::Cloud,
    pub pairs: Vec<(usize, usize)>,
    pub gt: Rigid,
    pub diag: f64,
    pub centroid_b: V3,
}

fn sample_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/reassembly/sample")
}

/// The numbers of the JSON array that follows `"key":` (flattened), by hand: gls-core has no
/// JSON dependency and case.json is regular.
fn json_numbers(text: &str, key: &str) -> Vec<f64> {
    let k = format!("\"{key}\"");
    let start = text.find(&k).unwrap_or_else(|| panic!("no {key}")) + k.len();
    let rest = &text[start..];
    let open = rest.find('[').unwrap();
    let mut depth = 0;
    let mut end = open;
    for (i, ch) in rest[open..].char_indices() {
        match ch {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    end = open + i;
                    break;
                }
            }
            _ => {}
        }
    }
    rest[open..=end]
        .split(|c: char| {
            !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e' || c == 'E' || c == '+')
        })
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect()
}

fn json_number(text: &str, key: &str) -> f64 {
    let k = format!("\"{key}\"");
    let start = text.find(&k).unwrap() + k.len();
    let rest = text[start..].trim_start_matches([':', ' ', '\n']);
    let end = rest.find([',', '\n', '}']).unwrap();
    rest[..end].trim().parse().unwrap()
}

pub(crate) fn load_case(name: &str) -> Case {
    load_case_from(&sample_dir().join(name))
}

pub(crate) fn load_case_from(dir: &std::path::Path) -> Case {
    let text = std::fs::read_to_string(dir.join("case.json")).unwrap();
    let a = parse_ply(&std::fs::read(dir.join("fragA.ply")).unwrap()).unwrap();
    let b = parse_ply(&std::fs::read(dir.join("fragB.ply")).unwrap()).unwrap();
    let p = json_numbers(&text, "pairs");
    let pairs = p.chunks_exact(2).map(|c| (c[0] as usize, c[1] as usize)).collect();
    let gt = Rigid::from_row_major(&json_numbers(&text, "gt")).unwrap();
    let c = json_numbers(&text, "fragB_centroid");
    Case { a, b, pairs, gt, diag: json_number(&text, "diag"), centroid_b: [c[0], c[1], c[2]] }
}

fn point(c: &pharos_formats::Cloud, i: usize) -> V3 {
    [c.positions[3 * i], c.positions[3 * i + 1], c.positions[3 * i + 2]]
}
fn normal(c: &pharos_formats::Cloud, i: usize) -> Option<V3> {
    c.normals.as_ref().map(|n| [n[3 * i], n[3 * i + 1], n[3 * i + 2]])
}

pub(crate) fn taps(case: &Case, pairs: &[(usize, usize)]) -> Vec<Tap> {
    pairs
        .iter()
        .map(|&(i, j)| Tap {
            a: point(&case.a, i),
            b: point(&case.b, j),
            normal_a: normal(&case.a, i),
            normal_b: normal(&case.b, j),
        })
        .collect()
}

/// (rotation error in degrees, translation error in % of diag), the benchmark's metric.
pub(crate) fn errors(case: &Case, est: &Rigid) -> (f64, f64) {
    let rot = est.rotation_angle_to(&case.gt).to_degrees();
    let tr = est.displacement_at(&case.gt, &case.centroid_b) / case.diag * 100.0;
    (rot, tr)
}

fn fragments(case: &Case) -> (Fragment, Fragment) {
    let fa = Fragment::from_flat(&case.a.positions, case.a.normals.as_deref(), DEFAULT_MAX_POINTS)
        .unwrap();
    let fb = Fragment::from_flat(&case.b.positions, case.b.normals.as_deref(), DEFAULT_MAX_POINTS)
        .unwrap();
    (fa, fb)
}

#[test]
fn icp_converges_on_the_sample_easy_and_medium_cases() {
    for name in ["easy_bunny_01", "easy_column_01", "medium_amphora_01", "medium_head_00"] {
        let case = load_case(name);
        let (fa, fb) = fragments(&case);
        let r = align(&fa, &fb, &taps(&case, &case.pairs), None).unwrap();
        let (rot, tr) = errors(&case, &r.pose);
        let (rot0, tr0) = errors(&case, &r.from_taps.pose);
        eprintln!("{name}: taps {rot0:.2} deg {tr0:.2} %  ->  icp {rot:.3} deg {tr:.3} %  rms {:.3} it {} pairs {}", r.rms, r.iterations, r.pairs_used);
        assert!(rot < 2.0 && tr < 1.0, "{name}: {rot} deg {tr} %");
        assert!(r.rms.is_finite() && r.pairs_used > 100 && r.iterations > 0);
    }
}

#[test]
fn small_tap_changes_give_small_pose_changes() {
    // move every tap to a point a little away (within ~0.5 % of diag) on both fragments
    for name in ["easy_bunny_01", "medium_head_00"] {
        let case = load_case(name);
        let (fa, fb) = fragments(&case);
        let base = align(&fa, &fb, &taps(&case, &case.pairs), None).unwrap();
        let shift = 0.004 * case.diag;
        for trial in 0..3 {
            let moved: Vec<Tap> = taps(&case, &case.pairs)
                .iter()
                .enumerate()
                .map(|(k, t)| {
                    let s = (trial * 7 + k) as f64;
                    let d = [
                        shift * (1.3 * s).sin(),
                        shift * (2.1 * s + 1.0).cos(),
                        shift * (0.7 * s + 2.0).sin(),
                    ];
                    Tap { a: linalg::add(&t.a, &d), b: sub(&t.b, &d), ..*t }
                })
                .collect();
            let r = align(&fa, &fb, &moved, None).unwrap();
            let dr = r.pose.rotation_angle_to(&base.pose).to_degrees();
            let dt = r.pose.displacement_at(&base.pose, &case.centroid_b) / case.diag * 100.0;
            let d0r = r.from_taps.pose.rotation_angle_to(&base.from_taps.pose).to_degrees();
            eprintln!("{name} trial {trial}: taps moved the Horn pose by {d0r:.2} deg; ICP pose moved {dr:.4} deg {dt:.4} %");
            assert!(dr < 0.25 && dt < 0.25, "{name}: {dr} deg {dt} %");
        }
    }
}

#[test]
fn interpenetrating_start_is_resolved() {
    // start at the truth pushed 4 % of diag into A along the mean normal of A's contact face,
    // plus a 3° twist: the basic single-threshold ICP is the thesis's known failure here.
    let case = load_case("easy_column_01");
    let (fa, fb) = fragments(&case);
    let p = IcpParams::defaults_for(&fa, &fb);
    // mean outward normal of B's points that touch A at the truth, in A's frame
    let mut n = [0.0; 3];
    for (i, pb) in fb.full().tree.points.iter().enumerate() {
        let q = case.gt.apply(pb);
        if fa.full().tree.nearest(&q, 0.01 * case.diag).is_some() {
            n = linalg::add(&n, &case.gt.rotate(&fb.full().normals[i]));
        }
    }
    let n = linalg::normalized(&n).unwrap();
    // B's face normal points out of B towards A: moving B along +n pushes it into A
    let push = Rigid::translation(linalg::scale(&n, 0.04 * case.diag));
    let twist = Rigid::from_rotation_vector(linalg::scale(&n, 3f64.to_radians()));
    let c = case.gt.apply(&case.centroid_b);
    let about =
        Rigid::translation(c).compose(&twist).compose(&Rigid::translation(linalg::scale(&c, -1.0)));
    let start = push.compose(&about).compose(&case.gt);
    let (r0, t0) = errors(&case, &start);
    let r = icp(&fa, &fb, &start, &p);
    let (rot, tr) = errors(&case, &r.pose);
    // the thesis's single stage at the final threshold, for the record
    let single = IcpParams { d_t_start: p.d_t, ..p };
    let s = icp(&fa, &fb, &start, &single);
    let (srot, str_) = errors(&case, &s.pose);
    eprintln!("interpenetrating start {r0:.2} deg {t0:.2} %: schedule -> {rot:.3} deg {tr:.3} %, single stage -> {srot:.3} deg {str_:.3} %");
    assert!(rot < 2.0 && tr < 1.0, "{rot} deg {tr} %");
}

#[test]
fn icp_from_the_truth_stays_there_on_noise_free_synthetic_contact() {
    // two halves of a wavy slab: B is the mirror-side sheet of A's face
    let mut pa = Vec::new();
    let mut na = Vec::new();
    let mut pb = Vec::new();
    let mut nb = Vec::new();
    let h =
        |x: f64, y: f64| 0.8 * (0.3 * x).sin() * (0.25 * y).cos() + 0.3 * (0.7 * x + 0.2 * y).sin();
    let grad = |x: f64, y: f64| {
        let e = 1e-5;
        [(h(x + e, y) - h(x - e, y)) / (2.0 * e), (h(x, y + e) - h(x, y - e)) / (2.0 * e)]
    };
    for i in 0..120 {
        for j in 0..120 {
            let (x, y) = (i as f64 * 0.25, j as f64 * 0.25);
            let g = grad(x, y);
            let up = linalg::normalized(&[-g[0], -g[1], 1.0]).unwrap();
            pa.push([x, y, h(x, y)]);
            na.push(up); // A's face normal points up (out of A, which lies below)
            let (x2, y2) = (x + 0.125, y + 0.125);
            let g2 = grad(x2, y2);
            let up2 = linalg::normalized(&[-g2[0], -g2[1], 1.0]).unwrap();
            pb.push([x2, y2, h(x2, y2)]);
            nb.push(linalg::scale(&up2, -1.0));
        }
    }
    let truth = Rigid::from_rotation_vector([0.3, 0.2, -0.5])
        .compose(&Rigid::translation([5.0, -3.0, 2.0]));
    let inv = truth.inverse();
    let pb_t: Vec<V3> = pb.iter().map(|p| inv.apply(p)).collect();
    let nb_t: Vec<V3> = nb.iter().map(|n| inv.rotate(n)).collect();
    let fa = Fragment::new(&pa, &na, DEFAULT_MAX_POINTS).unwrap();
    let fb = Fragment::new(&pb_t, &nb_t, DEFAULT_MAX_POINTS).unwrap();
    for m in [Minimizer::PointToPoint, Minimizer::PointToPlane, Minimizer::SymmetricPlane] {
        let p = IcpParams { minimizer: m, ..IcpParams::defaults_for(&fa, &fb) };
        let start = Rigid::from_rotation_vector([0.0, 0.0, 0.03])
            .compose(&Rigid::translation([0.4, -0.3, 0.2]))
            .compose(&truth);
        let r = icp(&fa, &fb, &start, &p);
        let rot = r.pose.rotation_angle_to(&truth).to_degrees();
        let tr = norm(&sub(&r.pose.apply(&pb_t[7000]), &truth.apply(&pb_t[7000])));
        eprintln!("{m:?}: {rot:.4} deg {tr:.4} units after {} iterations", r.iterations);
        // point-to-point converges slowly along the sliding directions (its steps shrink
        // before it arrives, so the step test stops it early): the reason it is not the default.
        let (max_rot, max_tr) = if m == Minimizer::PointToPoint { (3.0, 0.5) } else { (0.3, 0.15) };
        assert!(rot < max_rot && tr < max_tr, "{m:?}: {rot} deg {tr}");
    }
}

/// Prints the per-iteration trace of one sample case (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn trace_one_case() {
    let name = std::env::var("CASE").unwrap_or_else(|_| "easy_bunny_01".into());
    let dir = std::env::var("CASE_DIR").ok();
    let case = match dir {
        Some(d) => load_case_from(&PathBuf::from(d).join(&name)),
        None => load_case(&name),
    };
    let (fa, fb) = fragments(&case);
    let init = pose_from_taps(&taps(&case, &case.pairs)).unwrap();
    let p = IcpParams::defaults_for(&fa, &fb);
    let mut tr = Vec::new();
    let t0 = std::time::Instant::now();
    let r = icp_traced(&fa, &fb, &init.pose, &p, Some(&mut tr));
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    for it in &tr {
        eprintln!("{it:?}");
    }
    eprintln!(
        "{} it {ms:.1} ms; errors {:?} from {:?}",
        r.iterations,
        errors(&case, &r.pose),
        errors(&case, &init.pose)
    );
    let g = icp(&fa, &fb, &case.gt, &p);
    eprintln!("from the truth: {} it, errors {:?}", g.iterations, errors(&case, &g.pose));
    let single = IcpParams { d_t_start: p.d_t, ..p };
    let g = icp(&fa, &fb, &case.gt, &single);
    eprintln!(
        "from the truth, final threshold only: {} it, errors {:?}",
        g.iterations,
        errors(&case, &g.pose)
    );
    for f in [0.02, 0.03, 0.04, 0.06, 0.08] {
        let one = IcpParams { d_t_start: f * case.diag, d_t: f * case.diag, ..p };
        let g = icp(&fa, &fb, &case.gt, &one);
        let h = icp(&fa, &fb, &init.pose, &IcpParams { d_t_start: f * case.diag, ..p });
        eprintln!(
            "  single stage {f}: from truth {:?}; schedule from {f} from init {:?}",
            errors(&case, &g.pose),
            errors(&case, &h.pose)
        );
    }
    let sup = |q: &Rigid| icp::contact_support(&fa, &fb, q, p.d_t, p.fine_points, &p);
    eprintln!(
        "support: result {:.1}, truth-refined {:.1}, truth {:.1}, init {:.1}",
        sup(&r.pose),
        sup(&g.pose),
        sup(&case.gt),
        sup(&init.pose)
    );
}

/// Timing of the two halves of an iteration (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn time_iteration_parts() {
    let case = load_case("easy_bunny_01");
    let (fa0, fb0) = fragments(&case);
    let inv = case.gt.inverse();
    for (d_t, size) in [(7.8, 2000), (3.9, 2000), (1.6, 8000), (1.6, 30000)] {
        let (fa, fb) = (fa0.level_near(size), fb0.level_near(size));
        let mut leaves = Vec::new();
        let t0 = std::time::Instant::now();
        for _ in 0..20 {
            fb.tree.contact_leaves(&fa.tree, &inv, d_t, &mut leaves);
        }
        let tc = t0.elapsed().as_secs_f64() * 1e3 / 20.0;
        let pts: usize = leaves
            .iter()
            .map(|&l| (fb.tree.nodes[l as usize].end - fb.tree.nodes[l as usize].start) as usize)
            .sum();
        let t1 = std::time::Instant::now();
        let mut found = 0;
        for &l in &leaves {
            let n = fb.tree.nodes[l as usize];
            for i in n.start as usize..n.end as usize {
                if fa.tree.nearest(&case.gt.apply(&fb.tree.points[i]), d_t).is_some() {
                    found += 1;
                }
            }
        }
        let tn = t1.elapsed().as_secs_f64() * 1e3;
        eprintln!("d_t {d_t} level {} points: contact {tc:.2} ms ({} leaves, {pts} points), NN queries {tn:.2} ms ({found} found)", fb.len(), leaves.len());
    }
}

/// A hand pose near `truth`: turned by `deg` about a random axis through B's centre (in A's
/// frame) and moved by `shift` (share of diag) in a random direction.
pub(crate) fn hand_near(
    truth: &Rigid,
    centre_b: &V3,
    diag: f64,
    deg: f64,
    shift: f64,
    seed: u64,
) -> Rigid {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut unit = || {
        let mut v = [0.0; 3];
        for x in &mut v {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *x = ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0;
        }
        linalg::normalized(&v).unwrap_or([1.0, 0.0, 0.0])
    };
    let (axis, dir) = (unit(), unit());
    let c = truth.apply(centre_b);
    let turn = Rigid::from_rotation_vector(linalg::scale(&axis, deg.to_radians()));
    let about =
        Rigid::translation(c).compose(&turn).compose(&Rigid::translation(linalg::scale(&c, -1.0)));
    Rigid::translation(linalg::scale(&dir, shift * diag)).compose(&about).compose(truth)
}

#[test]
fn a_hand_pose_near_the_break_snaps_to_it_and_a_far_one_does_not() {
    for name in ["easy_bunny_01", "medium_head_00"] {
        let case = load_case(name);
        let (fa, fb) = fragments(&case);
        let mut snapped = 0;
        for seed in 0..6 {
            let hand = hand_near(&case.gt, &case.centroid_b, case.diag, 8.0, 0.04, seed);
            let s = snap::snap(&fa, &fb, &hand, None);
            let (rot, tr) = errors(&case, &s.pose);
            eprintln!("{name} near {seed}: snapped {} {rot:.2} deg {tr:.2} % contact {:.3} pen {:.3} turn {:.1} shift {:.3}", s.snapped, s.verification.contact, s.verification.penetration, s.turn_deg, s.shift);
            if s.snapped {
                assert!(
                    rot < 2.0 && tr < 1.0,
                    "{name} {seed}: snapped to a wrong pose {rot} deg {tr} %"
                );
                snapped += 1;
            }
        }
        assert!(snapped >= 5, "{name}: {snapped} of 6 near hand poses snapped");
        for seed in 0..3 {
            let hand = hand_near(&case.gt, &case.centroid_b, case.diag, 60.0, 0.5, 100 + seed);
            let s = snap::snap(&fa, &fb, &hand, None);
            eprintln!(
                "{name} far {seed}: snapped {} contact {:.3} turn {:.1} shift {:.3}",
                s.snapped, s.verification.contact, s.turn_deg, s.shift
            );
            assert!(!s.snapped, "{name} {seed}: a hand far away snapped");
        }
    }
}
