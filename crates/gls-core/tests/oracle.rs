//! Every row of every Ponca oracle CSV (`../shared/oracle/ponca/`) reproduced from the clouds
//! in `../shared/oracle/clouds/`, through the multi-scale driver and through the plain
//! brute-force twin. Tolerances: 1e-9 relative on stable rows, 1e-6 on unstable rows; a value
//! whose magnitude is below its natural unit × 1e-3 (τ: t, κ: 1/t, dη: 1/t, dκ: 1/t², others 1)
//! is compared in absolute terms against that floor. Status and neighbour count must be equal.
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::multiscale::{evaluate_brute_force, MultiScale};
use gls_core::point_set::PointSet;
use pharos_test_support::{oracle_dir, read_cloud, read_list};

struct Row {
    idx: usize,
    t: f64,
    vals: Vec<f64>,
    n: usize,
    status: String,
    pratt: f64,
}

fn read_csv(name: &str, dim: usize) -> Vec<Row> {
    let text = std::fs::read_to_string(oracle_dir().join("ponca").join(name)).expect("oracle csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), if dim == 3 { 18 } else { 16 });
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let num = |s: &str| if s == "nan" { f64::NAN } else { s.parse::<f64>().unwrap() };
            let nv = f.len() - 4; // idx t ... n status eta_raw pratt
            Row {
                idx: f[0].parse().unwrap(),
                t: num(f[1]),
                vals: f[2..nv].iter().map(|s| num(s)).collect(),
                n: f[nv].parse().unwrap(),
                status: f[nv + 1].to_string(),
                pratt: num(f[nv + 3]),
            }
        })
        .collect()
}

/// Our values in the CSV's column order (tau, eta.., kappa, phi-slot, dtau, deta.., dkappa, v),
/// with the natural unit of each.
fn ours<const D: usize>(d: &Descriptor<D>) -> Vec<(f64, f64)> {
    let t = d.t;
    let mut v = vec![(d.tau, t)];
    v.extend(d.eta.iter().map(|&e| (e, 1.0)));
    v.push((d.kappa, 1.0 / t));
    v.push((d.phi, 1.0));
    v.push((d.dtau, 1.0));
    v.extend(d.deta.iter().map(|&e| (e, 1.0 / t)));
    v.push((d.dkappa, 1.0 / (t * t)));
    v.push((d.v, 1.0));
    v
}

fn close(a: f64, b: f64, unit: f64, tol: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    (a - b).abs() <= tol * b.abs().max(unit * 1e-3)
}

fn check<const D: usize>(cloud: &str, csv: &str, scales_file: &str) -> (usize, f64) {
    let (pos, nrm) = read_cloud::<D>(&oracle_dir().join("clouds").join(format!("{cloud}.txt")));
    let set = PointSet::new(pos, nrm).unwrap();
    let idx: Vec<usize> =
        read_list(&oracle_dir().join("clouds").join(format!("{cloud}.eval_idx.txt")));
    let scales: Vec<f64> = read_list(&oracle_dir().join("clouds").join(scales_file));
    let rows = read_csv(csv, D);
    assert_eq!(rows.len(), idx.len() * scales.len(), "{csv}: row count");
    let ms = MultiScale::new(&set);
    let points: Vec<usize> = idx.clone();
    let fast = ms.evaluate_points(&points, &scales);
    // Every 7th point also through the plain twin (brute force over the whole cloud), at
    // every scale.
    let plain_rows: Vec<Option<Vec<Descriptor<D>>>> = (0..points.len())
        .map(|pi| {
            (pi % 7 == 0).then(|| evaluate_brute_force(&set, &set.positions[points[pi]], &scales))
        })
        .collect();
    let mut worst = 0.0f64;
    let mut twin_rows = 0;
    for (r, (row, d)) in rows.iter().zip(&fast).enumerate() {
        let (pi, k) = (r / scales.len(), r % scales.len());
        assert_eq!(row.idx, points[pi], "{csv} row {r}: idx");
        assert_eq!(row.t, scales[k], "{csv} row {r}: t");
        let plain = plain_rows[pi].as_ref().map(|p| p[k]);
        twin_rows += usize::from(plain.is_some());
        for (label, d) in
            std::iter::once(("multiscale", d)).chain(plain.as_ref().map(|p| ("brute force", p)))
        {
            assert_eq!(d.n_neighbors, row.n, "{csv} row {r} ({label}): n_neighbors");
            assert_eq!(d.status.as_str(), row.status, "{csv} row {r} ({label}): status");
            if d.status == FitStatus::Undefined {
                assert!(row.vals.iter().all(|v| v.is_nan()));
                continue;
            }
            let tol = if d.status == FitStatus::Stable { 1e-9 } else { 1e-6 };
            let mine = ours(d);
            let phi_col = D + 2;
            for (c, ((a, unit), b)) in mine.iter().zip(&row.vals).enumerate() {
                let b = if c == phi_col { row.pratt } else { *b };
                let err = (a - b).abs() / b.abs().max(unit * 1e-3);
                if d.status == FitStatus::Stable {
                    worst = worst.max(err);
                }
                assert!(
                    close(*a, b, *unit, tol),
                    "{csv} row {r} ({label}) idx {} t {}: column {c}: ours {a:e}, Ponca {b:e}",
                    row.idx,
                    row.t
                );
            }
            assert!(
                close(d.phi, 1.0 - row.vals[phi_col], 1.0, tol),
                "{csv} row {r}: phi vs 1 - ponca fitness"
            );
        }
    }
    assert_eq!(
        twin_rows,
        points.len().div_ceil(7) * scales.len(),
        "{csv}: the twin is compared at every scale"
    );
    (rows.len(), worst)
}

macro_rules! oracle_test {
    ($name:ident, $d:literal, $cloud:literal, $csv:literal, $scales:literal) => {
        #[test]
        fn $name() {
            let (n, worst) = check::<$d>($cloud, $csv, $scales);
            eprintln!("{}: {} rows, worst stable relative error {:e}", $csv, n, worst);
        }
    };
}

oracle_test!(sphere, 3, "sphere", "sphere.csv", "sphere.scales.txt");
oracle_test!(plane, 3, "plane", "plane.csv", "plane.scales.txt");
oracle_test!(cylinder, 3, "cylinder", "cylinder.csv", "cylinder.scales.txt");
oracle_test!(torus, 3, "torus", "torus.csv", "torus.scales.txt");
oracle_test!(bumpy, 3, "bumpy", "bumpy.csv", "bumpy.scales.txt");
oracle_test!(curve2d, 2, "curve2d", "curve2d.csv", "curve2d.scales.txt");
oracle_test!(
    sphere_small_scales,
    3,
    "sphere",
    "sphere_small_scales.csv",
    "sphere.small_scales.txt"
);
oracle_test!(
    curve2d_small_scales,
    2,
    "curve2d",
    "curve2d_small_scales.csv",
    "curve2d.small_scales.txt"
);
