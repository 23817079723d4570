//! `pharos align` / `pharos align-cases` on the benchmark's sample cases (read from `shared/`
//! beside the repository): the output contract, accuracy, and bad input (exit 2, one line).
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn sample() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/reassembly/sample")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pharos-align-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn pharos(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pharos")).args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Rotation error (deg) and centroid displacement (% of diag) of `t` against the case's gt.
fn errors(case: &Value, t: &[Vec<f64>]) -> (f64, f64) {
    let gt: Vec<Vec<f64>> = serde_json::from_value(case["gt"].clone()).unwrap();
    let c: Vec<f64> = serde_json::from_value(case["fragB_centroid"].clone()).unwrap();
    let mut tr = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            tr += t[i][j] * gt[i][j];
        }
    }
    let rot = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos().to_degrees();
    let mut d2 = 0.0;
    for i in 0..3 {
        let a: f64 = (0..3).map(|j| t[i][j] * c[j]).sum::<f64>() + t[i][3];
        let b: f64 = (0..3).map(|j| gt[i][j] * c[j]).sum::<f64>() + gt[i][3];
        d2 += (a - b) * (a - b);
    }
    (rot, d2.sqrt() / case["diag"].as_f64().unwrap() * 100.0)
}

#[test]
fn align_writes_the_contract_and_recovers_the_easy_sample() {
    let case_dir = sample().join("easy_bunny_01");
    let out = tmp("easy").join("out.json");
    let o = pharos(&[
        "align",
        s(&case_dir.join("fragA.ply")),
        s(&case_dir.join("fragB.ply")),
        "--pairs",
        s(&case_dir.join("case.json")),
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    for k in ["transform", "rms", "iterations", "pairs_used", "ms"] {
        assert!(keys.iter().any(|x| *x == k), "missing {k}");
    }
    let t: Vec<Vec<f64>> = serde_json::from_value(v["transform"].clone()).unwrap();
    assert_eq!((t.len(), t[3].clone()), (4, vec![0.0, 0.0, 0.0, 1.0]));
    let case: Value =
        serde_json::from_str(&std::fs::read_to_string(case_dir.join("case.json")).unwrap())
            .unwrap();
    let (rot, tr) = errors(&case, &t);
    assert!(rot < 2.0 && tr < 1.0, "{rot} deg {tr} %");
    assert!(
        v["rms"].as_f64().unwrap() > 0.0
            && v["iterations"].as_u64().unwrap() > 0
            && v["pairs_used"].as_u64().unwrap() > 100
    );

    // a bare pairs list gives the same pose; overrides are accepted
    let pairs = tmp("easy").join("pairs.json");
    std::fs::write(&pairs, serde_json::to_string(&case["pairs"]).unwrap()).unwrap();
    let out2 = tmp("easy").join("out2.json");
    let o = pharos(&[
        "align",
        s(&case_dir.join("fragA.ply")),
        s(&case_dir.join("fragB.ply")),
        "--pairs",
        s(&pairs),
        "--dT",
        "1.5",
        "--oT",
        "0.6",
        "--alpha",
        "0.5",
        "--out",
        s(&out2),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v2: Value = serde_json::from_str(&std::fs::read_to_string(&out2).unwrap()).unwrap();
    let t2: Vec<Vec<f64>> = serde_json::from_value(v2["transform"].clone()).unwrap();
    let (rot, tr) = errors(&case, &t2);
    assert!(rot < 2.0 && tr < 1.0, "{rot} deg {tr} %");
}

#[test]
fn align_cases_writes_what_score_py_reads() {
    let out = tmp("cases").join("estimates.json");
    let o = pharos(&["align-cases", s(&sample()), "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = v.as_object().unwrap();
    assert_eq!(m.len(), 6);
    for (id, e) in m {
        let t: Vec<Vec<f64>> =
            serde_json::from_value(e["T"].clone()).unwrap_or_else(|_| panic!("{id}: no T"));
        assert_eq!(t.len(), 4);
        let case: Value = serde_json::from_str(
            &std::fs::read_to_string(sample().join(id).join("case.json")).unwrap(),
        )
        .unwrap();
        let (rot, tr) = errors(&case, &t);
        if id.starts_with("easy") || id.starts_with("medium") {
            assert!(rot < 2.0 && tr < 1.0, "{id}: {rot} deg {tr} %");
        }
    }
}

#[test]
fn several_starts_report_the_verification_and_the_alternatives() {
    let out = tmp("starts").join("estimates.json");
    let o = pharos(&["align-cases", s(&sample()), "--out", s(&out), "--starts", "7"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for (id, e) in v.as_object().unwrap() {
        assert_eq!(e["starts"], 7, "{id}");
        let ver = &e["verification"];
        let (contact, penetration) =
            (ver["contact"].as_f64().unwrap(), ver["penetration"].as_f64().unwrap());
        assert!(
            (0.0..=1.0).contains(&contact) && (0.0..=1.0).contains(&penetration),
            "{id}: {ver}"
        );
        assert!((ver["score"].as_f64().unwrap() - (contact - penetration)).abs() < 1e-12);
        assert!(e["uncertain"].is_boolean() && e["score"].is_f64(), "{id}");
        for alt in e["alternatives"].as_array().unwrap() {
            let t: Vec<Vec<f64>> = serde_json::from_value(alt["T"].clone()).unwrap();
            assert_eq!(t.len(), 4, "{id}");
            assert!(
                alt["score"].as_f64().unwrap()
                    <= 5.0 * e["score"].as_f64().unwrap().max(0.0) + 1e-12
            );
        }
        let case: Value = serde_json::from_str(
            &std::fs::read_to_string(sample().join(id).join("case.json")).unwrap(),
        )
        .unwrap();
        let t: Vec<Vec<f64>> = serde_json::from_value(e["T"].clone()).unwrap();
        let (rot, tr) = errors(&case, &t);
        if id.starts_with("easy") || id.starts_with("medium") {
            assert!(rot < 2.0 && tr < 1.0, "{id}: {rot} deg {tr} %");
            // Touching on the break, not sunk into A.
            assert!(contact > 0.01 && penetration < 0.01, "{id}: {ver}");
        }
    }
    let b = sample().join("easy_column_01");
    assert_input_error(
        &pharos(&["align-cases", s(&b), "--out", s(&out), "--starts", "8"]),
        "too many starts",
    );
}

fn assert_input_error(o: &std::process::Output, what: &str) {
    assert_eq!(o.status.code(), Some(2), "{what}: {}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_2() {
    let case_dir = sample().join("easy_column_01");
    let a = case_dir.join("fragA.ply");
    let b = case_dir.join("fragB.ply");
    let d = tmp("bad");
    let out = d.join("out.json");
    let write = |name: &str, text: &[u8]| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let unknown = write("unknown.json", b"[[0, 1], [5, 6], [99999999, 2]]");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&unknown), "--out", s(&out)]),
        "unknown index",
    );
    let empty = write("empty.json", b"[]");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&empty), "--out", s(&out)]),
        "no pairs",
    );
    let nopairs = write("nopairs.json", b"{\"case_id\": \"x\"}");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&nopairs), "--out", s(&out)]),
        "object without pairs",
    );
    let notjson = write("notjson.json", b"[[0, 1],");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&notjson), "--out", s(&out)]),
        "malformed JSON",
    );
    let neg = write("neg.json", b"[[0, -1]]");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&neg), "--out", s(&out)]),
        "negative index",
    );
    let good = write("good.json", b"[[0, 1], [5, 6], [7, 8]]");
    let bad_ply = write("bad.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\nend_header\n\x00\x00");
    assert_input_error(
        &pharos(&["align", s(&bad_ply), s(&b), "--pairs", s(&good), "--out", s(&out)]),
        "truncated PLY",
    );
    let empty_ply = write("empty.ply", b"");
    assert_input_error(
        &pharos(&["align", s(&a), s(&empty_ply), "--pairs", s(&good), "--out", s(&out)]),
        "empty file",
    );
    let no_normals = write("nonormals.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n");
    assert_input_error(
        &pharos(&["align", s(&no_normals), s(&b), "--pairs", s(&good), "--out", s(&out)]),
        "no normals",
    );
    // one pair (or the same pair repeated) is not an error: the normals fix the rotation
    // up to the twist about them
    let same = write("same.json", b"[[0, 1], [0, 1], [0, 1]]");
    let o = pharos(&["align", s(&a), s(&b), "--pairs", s(&same), "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&good), "--alpha", "2", "--out", s(&out)]),
        "alpha out of range",
    );
    assert_input_error(&pharos(&["align-cases", s(&d), "--out", s(&out)]), "no cases");
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&good), "--dT-frac", "0", "--out", s(&out)]),
        "dT-frac not positive",
    );
    // --dT-frac and --dT say the same thing: one of them
    let both = pharos(&[
        "align",
        s(&a),
        s(&b),
        "--pairs",
        s(&good),
        "--dT",
        "0.1",
        "--dT-frac",
        "0.05",
        "--out",
        s(&out),
    ]);
    assert_eq!(both.status.code(), Some(2), "{}", String::from_utf8_lossy(&both.stderr));
}

/// `pharos align` on a benchmark case (its fragments, its case.json as the pairs) with `extra`
/// options; the output written to `out`, read back.
fn align_case(case_dir: &Path, out: &Path, extra: &[&str]) -> Value {
    let (a, b) = (case_dir.join("fragA.ply"), case_dir.join("fragB.ply"));
    let pairs = case_dir.join("case.json");
    let mut args = vec!["align", s(&a), s(&b), "--pairs", s(&pairs), "--out", s(out)];
    args.extend_from_slice(extra);
    let o = pharos(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn d_t_as_a_share_of_the_diagonal_is_the_same_threshold_in_units() {
    // the thesis baseline's setting given both ways gives the same pose
    let case_dir = sample().join("medium_head_00");
    let d = tmp("dtfrac");
    let (a, b) = (case_dir.join("fragA.ply"), case_dir.join("fragB.ply"));
    let run = |extra: &[&str], name: &str| align_case(&case_dir, &d.join(name), extra);
    // the larger bounding-box diagonal of the two fragments, as IcpParams measures it
    let diag = |p: &Path| {
        let c = pharos_formats::parse_ply(&std::fs::read(p).unwrap()).unwrap();
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for q in c.positions.chunks_exact(3) {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt()
    };
    let dt = 0.05 * diag(&a).max(diag(&b));
    let frac = run(&["--dT-frac", "0.05", "--minimizer", "point"], "frac.json");
    let units = run(&["--dT", &format!("{dt}"), "--minimizer", "point"], "units.json");
    assert_eq!(frac["transform"], units["transform"]);
}

#[test]
fn continuity_reads_the_marks_and_reports_its_terms() {
    let case_dir = sample().join("easy_column_01");
    let case: Value =
        serde_json::from_str(&std::fs::read_to_string(case_dir.join("case.json")).unwrap())
            .unwrap();
    let (a, b) = (case_dir.join("fragA.ply"), case_dir.join("fragB.ply"));
    let d = tmp("continuity");
    let out = d.join("out.json");
    let with = |name: &str, continuity: Value| {
        let mut c = case.clone();
        c["continuity"] = continuity;
        let p = d.join(name);
        std::fs::write(&p, c.to_string()).unwrap();
        p
    };
    // the taps' own points as a "line" on each side: enough points, all in range
    let ia: Vec<u64> =
        case["pairs"].as_array().unwrap().iter().map(|p| p[0].as_u64().unwrap()).collect();
    let ib: Vec<u64> =
        case["pairs"].as_array().unwrap().iter().map(|p| p[1].as_u64().unwrap()).collect();
    let good = with("good.json", serde_json::json!({"lines": [[ia, ib]]}));
    let o = pharos(&["align", s(&a), s(&b), "--pairs", s(&good), "--out", s(&out), "--continuity"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let c = &v["continuity"];
    assert_eq!(c["marks_used"], 1, "{c}");
    assert!(c["face_pairs"].as_u64().unwrap() > 0, "{c}");
    for k in ["tap_rms", "line_rms", "face_gap", "face_rms"] {
        assert!(c[k].as_f64().is_some_and(f64::is_finite), "{k}: {c}");
    }
    let t: Vec<Vec<f64>> = serde_json::from_value(v["transform"].clone()).unwrap();
    assert!(t.iter().flatten().all(|x| x.is_finite()));
    let bad = with("range.json", serde_json::json!({"skin": [[0, 1, 2, 3], [0, 99999999]]}));
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&bad), "--out", s(&out), "--continuity"]),
        "mark index out of range",
    );
    let shape = with("shape.json", serde_json::json!({"lines": [[1, 2, 3]]}));
    assert_input_error(
        &pharos(&["align", s(&a), s(&b), "--pairs", s(&shape), "--out", s(&out), "--continuity"]),
        "a line that is not [[on A], [on B]]",
    );
}

#[test]
fn the_shape_factor_changes_the_weights_only_when_asked() {
    let case_dir = sample().join("medium_head_00");
    let case: Value =
        serde_json::from_str(&std::fs::read_to_string(case_dir.join("case.json")).unwrap())
            .unwrap();
    let d = tmp("shape");
    let run = |extra: &[&str], name: &str| align_case(&case_dir, &d.join(name), extra);
    let plain = run(&[], "plain.json");
    assert_eq!(run(&["--shape-sigma", "0"], "zero.json")["transform"], plain["transform"]);
    let shaped = run(&["--shape-sigma", "0.3"], "shaped.json");
    assert_ne!(shaped["transform"], plain["transform"], "the factor took part");
    let t: Vec<Vec<f64>> = serde_json::from_value(shaped["transform"].clone()).unwrap();
    let (rot, trans) = errors(&case, &t);
    assert!(rot < 5.0 && trans < 2.0, "{rot}° {trans} %");
}
