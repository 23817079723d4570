//! `pharos analyze --backend cpu|gpu --mode exact|lod`: every engine writes the same CSV (header,
//! rows, idx and t columns); GPU exact is held to CPU exact (f32 vs f64: 1e-4 on τ/t and t·κ of
//! stable rows), LOD to exact within issue 4's target (≤ 0.01 on τ/t, t·κ and φ for 95% of the
//! stable rows). The GPU runs on whatever adapter wgpu finds (lavapipe on a machine without a
//! GPU); without one the GPU part says so and is skipped.
use std::path::{Path, PathBuf};
use std::process::Command;

fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pharos-engines-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

type Table = (String, Vec<Vec<String>>);

/// Runs `pharos analyze` on the bumpy oracle cloud with `engine`; `None` if the GPU is missing and PHAROS_REQUIRE_GPU=0.
fn analyze(engine: &[&str]) -> Option<Table> {
    let c = shared().join("oracle/clouds");
    let out = tmp(&format!("engine_{}.csv", engine.join("_").replace("-", "")));
    let mut args: Vec<String> =
        vec!["analyze".into(), c.join("bumpy.txt").to_str().unwrap().into()];
    for a in [
        "--scales",
        c.join("bumpy.scales.txt").to_str().unwrap(),
        "--points",
        c.join("bumpy.eval_idx.txt").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ] {
        args.push(a.into());
    }
    args.extend(engine.iter().map(|s| s.to_string()));
    let o = Command::new(env!("CARGO_BIN_EXE_pharos")).args(&args).output().expect("run pharos");
    let stderr = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() && stderr.contains("no GPU adapter") {
        pharos_test_support::no_gpu_adapter(&format!("pharos analyze {engine:?}"), &stderr);
        return None;
    }
    assert!(o.status.success(), "{engine:?}: {stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    Some((header, lines.map(|l| l.split(',').map(String::from).collect()).collect()))
}

/// (τ/t, t·κ, φ) of a stable row, or `None`.
fn values(row: &[String]) -> Option<[f64; 3]> {
    if row[15] != "stable" {
        return None;
    }
    let f = |i: usize| row[i].parse::<f64>().unwrap();
    let t = f(1);
    Some([f(2) / t, t * f(6), f(7)])
}

fn compare(label: &str, got: &Table, want: &Table) -> (usize, usize, [f64; 3]) {
    assert_eq!(got.0, want.0, "{label}: header");
    assert_eq!(got.1.len(), want.1.len(), "{label}: rows");
    let (mut rows, mut within, mut worst) = (0, 0, [0.0f64; 3]);
    for (g, w) in got.1.iter().zip(&want.1) {
        assert_eq!(g[0], w[0], "{label}: idx");
        assert_eq!(g[1], w[1], "{label}: t");
        let Some(b) = values(w) else { continue };
        rows += 1;
        let a = values(g).unwrap_or([f64::INFINITY; 3]);
        let e: Vec<f64> = (0..3).map(|k| (a[k] - b[k]).abs() / b[k].abs().max(1.0)).collect();
        if e.iter().all(|&x| x <= 0.01) {
            within += 1;
        }
        for k in 0..3 {
            worst[k] = worst[k].max(e[k]);
        }
    }
    eprintln!("{label}: {rows} stable rows, {within} within the LOD target, worst (τ/t, tκ, φ) {:.1e} {:.1e} {:.1e}", worst[0], worst[1], worst[2]);
    (rows, within, worst)
}

#[test]
fn every_engine_writes_the_same_csv_within_its_tolerance() {
    let exact = analyze(&[]).unwrap();
    let explicit = analyze(&["--backend", "cpu", "--mode", "exact"]).unwrap();
    assert_eq!(exact, explicit, "cpu exact is the default");
    let lod = analyze(&["--mode", "lod"]).unwrap();
    let (rows, within, _) = compare("cpu lod", &lod, &exact);
    assert!(within as f64 >= 0.95 * rows as f64);
    if let Some(gpu) = analyze(&["--backend", "gpu"]) {
        let (_, _, worst) = compare("gpu exact", &gpu, &exact);
        assert!(worst[0] <= 1e-4 && worst[1] <= 1e-4, "{worst:?}");
    }
    if let Some(gpu_lod) = analyze(&["--backend", "gpu", "--mode", "lod"]) {
        let (rows, within, _) = compare("gpu lod", &gpu_lod, &exact);
        assert!(within as f64 >= 0.95 * rows as f64);
        let (_, _, worst) = compare("gpu lod vs cpu lod", &gpu_lod, &lod);
        assert!(worst[0] <= 1e-4 && worst[1] <= 1e-4, "{worst:?}");
    }
}

#[test]
fn a_bad_lod_fraction_is_bad_input() {
    let c = shared().join("oracle/clouds");
    let o = Command::new(env!("CARGO_BIN_EXE_pharos"))
        .args([
            "analyze",
            c.join("plane.txt").to_str().unwrap(),
            "--tmin",
            "0.1",
            "--tmax",
            "0.3",
            "--count",
            "3",
            "--mode",
            "lod",
            "--lod-fraction",
            "-1",
            "--out",
            tmp("bad.csv").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(env!("CARGO_BIN_EXE_pharos"))
        .args(["analyze", "x.txt", "--backend", "tpu", "--out", "x.csv"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
