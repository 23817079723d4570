//! `pharos analyze` from the command line: reproduces Ponca's oracle CSVs (3D and 2D, with
//! unstable and undefined rows), writes PLY, and answers bad input with one line and exit 2.
use std::path::{Path, PathBuf};
use std::process::Command;

fn shared() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pharos-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn pharos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pharos")).args(args).output().expect("run pharos")
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn reproduce(cloud: &str, scales: &str, oracle: &str, dim: &str) {
    let c = shared().join("oracle/clouds");
    let out = tmp(&format!("{oracle}.csv"));
    let o = pharos(&[
        "analyze",
        c.join(format!("{cloud}.txt")).to_str().unwrap(),
        "--dim",
        dim,
        "--scales",
        c.join(scales).to_str().unwrap(),
        "--points",
        c.join(format!("{cloud}.eval_idx.txt")).to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, ours) = csv(&out);
    let (ph, ponca) = csv(&shared().join("oracle/ponca").join(format!("{oracle}.csv")));
    assert_eq!(
        h.join(","),
        if dim == "2" {
            "idx,t,tau,eta_x,eta_y,kappa,phi,dtau,deta_x,deta_y,dkappa,v,n_neighbors,status"
        } else {
            "idx,t,tau,eta_x,eta_y,eta_z,kappa,phi,dtau,deta_x,deta_y,deta_z,dkappa,v,n_neighbors,status"
        }
    );
    assert_eq!(ours.len(), ponca.len());
    let col = |hs: &[String], name: &str| hs.iter().position(|x| x == name).unwrap();
    for (a, b) in ours.iter().zip(&ponca) {
        let status = &a[col(&h, "status")];
        assert_eq!(status, &b[col(&ph, "status")]);
        assert_eq!(a[col(&h, "idx")], b[col(&ph, "idx")]);
        assert_eq!(a[col(&h, "n_neighbors")], b[col(&ph, "n_neighbors")]);
        let t: f64 = a[col(&h, "t")].parse().unwrap();
        let tol = if status == "stable" { 1e-9 } else { 1e-6 };
        for (name, unit) in [
            ("tau", t),
            ("kappa", 1.0 / t),
            ("dtau", 1.0),
            ("dkappa", 1.0 / (t * t)),
            ("v", 1.0),
            ("eta_x", 1.0),
            ("phi", 1.0),
        ] {
            let x: f64 = a[col(&h, name)].parse().unwrap();
            let y: f64 = if name == "phi" {
                b[col(&ph, "pratt2_raw")].parse().unwrap()
            } else {
                b[col(&ph, name)].parse().unwrap()
            };
            if status == "undefined" {
                assert!(x.is_nan() && a[col(&h, name)] == "nan");
            } else {
                assert!(
                    (x - y).abs() <= tol * y.abs().max(unit * 1e-3),
                    "{oracle} {name}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn reproduces_the_torus_oracle_from_the_command_line() {
    reproduce("torus", "torus.scales.txt", "torus", "3");
}

#[test]
fn reproduces_the_2d_small_scale_oracle_with_unstable_and_undefined_rows() {
    reproduce("curve2d", "curve2d.small_scales.txt", "curve2d_small_scales", "2");
}

#[test]
fn writes_a_ply_with_per_scale_properties() {
    let c = shared().join("oracle/clouds");
    let out = tmp("sphere.ply");
    let o = pharos(&[
        "analyze",
        c.join("sphere.txt").to_str().unwrap(),
        "--tmin",
        "0.2",
        "--tmax",
        "1.0",
        "--count",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&out).unwrap();
    let header = String::from_utf8_lossy(
        &bytes[..bytes.windows(10).position(|w| w == b"end_header").unwrap()],
    )
    .to_string();
    assert!(header.contains("element vertex 20000"));
    for name in ["kappa_s00", "kappa_s02", "tau_s01", "phi_s02", "v_s00"] {
        assert!(header.contains(&format!("property float {name}")), "{header}");
    }
    let cloud = pharos_formats::parse_ply(&bytes).unwrap();
    assert_eq!(cloud.len(), 20000);
}

fn expect_input_error(args: &[&str], needle: &str) {
    let o = pharos(args);
    assert_eq!(o.status.code(), Some(2), "args {args:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
    assert!(!err.contains("panicked"));
}

#[test]
fn bad_input_gets_one_line_and_exit_code_2() {
    let out = tmp("bad.csv");
    let out = out.to_str().unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = tmp(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_string()
    };
    let no_normals = write("nonormals.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n");
    expect_input_error(&["analyze", &no_normals, "--out", out], "no normals");
    let nan = write("nan.txt", b"0 0 0 0 0 1\nnan 1 0 0 0 1\n");
    expect_input_error(&["analyze", &nan, "--out", out], "line 2");
    let mut trunc = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nend_header\n".to_vec();
    trunc.extend(std::iter::repeat_n(0u8, 30));
    let trunc = write("trunc.ply", &trunc);
    expect_input_error(&["analyze", &trunc, "--out", out], "trunc");
    let empty = write("empty.txt", b"");
    expect_input_error(&["analyze", &empty, "--out", out], "empty.txt");
    let short = write("short.txt", b"0 0 0 0 0 1\n1 1 1 0 0\n");
    expect_input_error(&["analyze", &short, "--out", out], "line 2");
    let c = shared().join("oracle/clouds");
    let sphere = c.join("sphere.txt");
    let bad_idx = write("idx.txt", b"0\n20000\n");
    expect_input_error(
        &[
            "analyze",
            sphere.to_str().unwrap(),
            "--points",
            &bad_idx,
            "--tmin",
            "0.1",
            "--tmax",
            "0.2",
            "--count",
            "2",
            "--out",
            out,
        ],
        "out of range",
    );
    let bad_scales = write("scales.txt", b"0.2\n0.1\n");
    expect_input_error(
        &["analyze", sphere.to_str().unwrap(), "--scales", &bad_scales, "--out", out],
        "not larger",
    );
    expect_input_error(&["analyze", "/nonexistent/file.ply", "--out", out], "cannot read");
    expect_input_error(
        &[
            "analyze",
            sphere.to_str().unwrap(),
            "--tmin",
            "0.1",
            "--tmax",
            "0.2",
            "--count",
            "2",
            "--out",
            "x.txt",
        ],
        ".csv or .ply",
    );
}

/// `pharos bench gls --run C`: the browser's default analysis of the demo, on a subset, held to
/// the brute-force twin (the program fails when a count or status differs).
#[test]
fn bench_run_c_evaluates_the_browser_default_and_checks_the_twin() {
    let o = pharos(&["bench", "gls", "--run", "C", "--subset", "300", "--check", "4"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}\n{}", String::from_utf8_lossy(&o.stderr));
    let row = out.lines().find(|l| l.starts_with("| C (browser default")).expect("run C's row");
    // t range of the demo's budget scales, then the worst difference from the twin.
    assert!(row.contains("t 0.0073 – 0.0732"), "{row}");
    let worst: f64 = row.trim_end_matches(" |").rsplit("| ").next().unwrap().parse().unwrap();
    assert!(worst < 1e-9, "{row}");
    assert!(!out.contains("| A ("), "only run C: {out}");
}
