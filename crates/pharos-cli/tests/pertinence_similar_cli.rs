//! `pharos pertinence` and `pharos similar` from the command line: the CSV contracts, agreement
//! with `pharos analyze` (f_v and D recomputed from its descriptors by the formulas of GLS.md),
//! and bad input answered with one line and exit code 2.
use std::path::{Path, PathBuf};
use std::process::Command;

fn clouds() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/oracle/clouds")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pharos-cli-pertinence-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn pharos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pharos")).args(args).output().expect("run pharos")
}

fn csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

/// `pharos analyze` rows of the given points: idx → [(t, tau, kappa, phi, v)] per scale.
fn analyze(
    cloud: &Path,
    scales: &Path,
    points: &[usize],
    dim: &str,
) -> Vec<(usize, Vec<[f64; 5]>)> {
    let pts = tmp(&format!("points-{dim}.txt"));
    std::fs::write(&pts, points.iter().map(|i| format!("{i}\n")).collect::<String>()).unwrap();
    let out = tmp(&format!("analyze-{dim}.csv"));
    let o = pharos(&[
        "analyze",
        cloud.to_str().unwrap(),
        "--dim",
        dim,
        "--scales",
        scales.to_str().unwrap(),
        "--points",
        pts.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = csv(&out);
    let names: Vec<&str> = h.split(',').collect();
    let col = |n: &str| names.iter().position(|x| *x == n).unwrap();
    let mut by_point: Vec<(usize, Vec<[f64; 5]>)> = Vec::new();
    for r in rows {
        let i: usize = r[col("idx")].parse().unwrap();
        let row = [
            num(&r[col("t")]),
            num(&r[col("tau")]),
            num(&r[col("kappa")]),
            num(&r[col("phi")]),
            num(&r[col("v")]),
        ];
        match by_point.last_mut() {
            Some((j, v)) if *j == i => v.push(row),
            _ => by_point.push((i, vec![row])),
        }
    }
    by_point
}

#[test]
fn pertinence_writes_f_v_and_pertinent_scales_consistent_with_analyze() {
    for (cloud, dim) in [("bumpy", "3"), ("curve2d", "2")] {
        let input = clouds().join(format!("{cloud}.txt"));
        let scales = clouds().join(format!("{cloud}.scales.txt"));
        let out = tmp(&format!("pertinence-{cloud}.csv"));
        let o = pharos(&[
            "pertinence",
            input.to_str().unwrap(),
            "--dim",
            dim,
            "--scales",
            scales.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (h, rows) = csv(&out);
        assert_eq!(h, "idx,f_v,t_1,mu_1,t_2,mu_2,t_3,mu_3");
        let n = std::fs::read_to_string(&input).unwrap().lines().count();
        assert_eq!(rows.len(), n);
        let mut with_scale = 0;
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), 8, "row {i}: {r:?}");
            assert_eq!(r[0], i.to_string());
            // Pertinent scales: (t, mu) pairs, strongest first, empty after the last one.
            let mut prev = f64::INFINITY;
            let mut ended = false;
            for j in 0..3 {
                let (t, mu) = (&r[2 + 2 * j], &r[3 + 2 * j]);
                assert_eq!(t.is_empty(), mu.is_empty());
                if t.is_empty() {
                    ended = true;
                    continue;
                }
                assert!(!ended, "row {i}: a pertinent scale after an empty one");
                let mu = num(mu);
                assert!(mu <= prev && (0.05..=1.0).contains(&mu), "row {i}: {r:?}");
                prev = mu;
            }
            with_scale += usize::from(!r[2].is_empty());
        }
        assert!(with_scale > 0, "{cloud}: no point has a pertinent scale");
        // f_v = ∫ tanh(v) d ln t (trapezoid), from analyze's v, on a few points.
        let probe: Vec<usize> = (0..n).step_by(n / 7).collect();
        for (i, prof) in analyze(&input, &scales, &probe, dim) {
            let mut f = 0.0;
            for w in prof.windows(2) {
                if w[0][4].is_finite() && w[1][4].is_finite() {
                    f += 0.5 * (w[0][4].tanh() + w[1][4].tanh()) * (w[1][0] / w[0][0]).ln();
                }
            }
            let got = num(&rows[i][1]);
            assert!(
                (got - f).abs() <= 1e-9 * f.abs().max(1e-6),
                "{cloud} point {i}: f_v {got}, want {f}"
            );
            // A pertinent scale is one of the analysed scales.
            if !rows[i][2].is_empty() {
                let t = num(&rows[i][2]);
                assert!(
                    prof.iter().any(|r| (r[0] - t).abs() <= 1e-12 * t),
                    "{t} is not an analysed scale"
                );
            }
        }
    }
}

#[test]
fn pertinence_finds_nothing_on_a_sphere() {
    let out = tmp("pertinence-sphere.csv");
    let o = pharos(&[
        "pertinence",
        clouds().join("sphere.txt").to_str().unwrap(),
        "--scales",
        clouds().join("sphere.scales.txt").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, rows) = csv(&out);
    let fmax = rows.iter().map(|r| num(&r[1]).abs()).fold(0.0, f64::max);
    assert!(fmax < 1e-6, "f_v on a sphere: {fmax}");
    let with_scale = rows.iter().filter(|r| !r[2].is_empty()).count();
    assert_eq!(with_scale, 0, "pertinent scales on a sphere");
}

#[test]
fn similar_matches_d_recomputed_from_analyze() {
    let input = clouds().join("bumpy.txt");
    let scales = clouds().join("bumpy.scales.txt");
    let ts: Vec<f64> = std::fs::read_to_string(&scales).unwrap().lines().map(num).collect();
    let (tlo, thi) = (ts[3], ts[8]);
    let q = 166;
    let out = tmp("similar-bumpy.csv");
    let o = pharos(&[
        "similar",
        input.to_str().unwrap(),
        "--point",
        &q.to_string(),
        "--tlo",
        &tlo.to_string(),
        "--thi",
        &thi.to_string(),
        "--scales",
        scales.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = csv(&out);
    assert_eq!(h, "idx,D");
    assert_eq!(rows.len(), 40000);
    assert_eq!(num(&rows[q][1]), 0.0);
    let probe = [q, 0, 482, 491, 12345, 39999];
    let prof = analyze(&input, &scales, &probe, "3");
    let p = &prof[0].1;
    for (i, qp) in &prof {
        // D = mean over the scales in [tlo, thi] of (Δ τ/t)² + (Δ tκ)² + (Δ φ)².
        let inside: Vec<usize> = (0..ts.len()).filter(|&k| ts[k] >= tlo && ts[k] <= thi).collect();
        let d: f64 = inside
            .iter()
            .map(|&k| {
                let (a, b) = (&p[k], &qp[k]);
                let t = a[0];
                (a[1] / t - b[1] / t).powi(2)
                    + (t * a[2] - t * b[2]).powi(2)
                    + (a[3] - b[3]).powi(2)
            })
            .sum::<f64>()
            / inside.len() as f64;
        let got = num(&rows[*i][1]);
        assert!((got - d).abs() <= 1e-9 * d.max(1e-12), "point {i}: D {got}, want {d}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    let input = clouds().join("curve2d.txt");
    let out = tmp("bad.csv");
    let (i, o) = (input.to_str().unwrap(), out.to_str().unwrap());
    for (args, says) in [
        (
            vec![
                "similar", i, "--dim", "2", "--point", "2000", "--tlo", "1", "--thi", "5", "--out",
                o,
            ],
            "out of range",
        ),
        (
            vec![
                "similar", i, "--dim", "2", "--point", "3", "--tlo", "5", "--thi", "1", "--out", o,
            ],
            "empty",
        ),
        (
            vec![
                "similar", i, "--dim", "2", "--point", "3", "--tlo", "1e-9", "--thi", "2e-9",
                "--out", o,
            ],
            "no analysed scale",
        ),
        (vec!["pertinence", "/nonexistent.ply", "--out", o], "cannot read"),
        (
            vec![
                "pertinence",
                i,
                "--dim",
                "2",
                "--tmin",
                "1",
                "--tmax",
                "0.5",
                "--count",
                "4",
                "--out",
                o,
            ],
            "tmax",
        ),
    ] {
        let r = pharos(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
