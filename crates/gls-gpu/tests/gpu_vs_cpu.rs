//! The GPU (f32, WGSL kernels) held to its CPU twin (f64) on the oracle clouds, natively on
//! whatever adapter wgpu finds (Mesa's lavapipe on a machine without a GPU), exact and LOD.
//!
//! Exact: GPU exact plan vs `gls_core::multiscale::MultiScale` (itself held to Ponca's CSVs by
//! gls-core's oracle test). LOD: GPU vs `gls_core::lod::Pyramid::evaluate_points` with the same
//! pyramid and plan. The quantities are dimensionless and compared by `|a − b| / max(1, |b|)`
//! (see `common::err`), on the rows whose CPU status is stable; unstable rows (3–5 neighbours in
//! 3D, ill-conditioned fits) have their own looser row.
//!
//! Tolerance table (stable rows; measured worst in the test's output and in the README):
//!
//! | quantity | tolerance |
//! |---|---|
//! | τ/t, t·κ, φ, η | 1e-4 |
//! | ∂τ/∂t, t·\|∂η/∂t\|, t²·∂κ/∂t | 1e-3 |
//! | v | 1e-3 |
//! | unstable rows, every quantity | 5e-2 |
//!
//! Neighbour counts may differ where a point lies within f32 rounding of the ball's boundary
//! (its weight there is ~0): at most 0.5% of rows, by at most 1, and then the status must still
//! agree unless the count crosses a status threshold.
mod common;

use common::{compare, gpu, print, read_cloud, read_list, Stats};
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::lod::{Pyramid, DEFAULT_FRACTION};
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;
use gls_gpu::GpuCloud;

const TOL_VALUE: f64 = 1e-4;
const TOL_DERIVATIVE: f64 = 1e-3;
const TOL_V: f64 = 1e-3;
const TOL_UNSTABLE: f64 = 5e-2;
const MAX_COUNT_DIFFER: f64 = 0.005;

fn check_stats(label: &str, s: &Stats, unstable: bool) {
    print(label, s);
    assert!(
        (s.count_differs as f64) <= MAX_COUNT_DIFFER * s.rows.max(1) as f64 + 1.0,
        "{label}: {} of {} rows differ in neighbour count",
        s.count_differs,
        s.rows
    );
    assert!(
        s.status_differs <= s.count_differs,
        "{label}: status differs where the count does not"
    );
    for (k, (name, w)) in s.names.iter().zip(&s.worst).enumerate() {
        let tol = if unstable {
            TOL_UNSTABLE
        } else if k < 3 {
            TOL_VALUE
        } else if k < 6 {
            TOL_DERIVATIVE
        } else {
            TOL_V
        };
        assert!(*w <= tol, "{label}: {name} worst error {w:e} > {tol:e}");
    }
    let tol_eta = if unstable { TOL_UNSTABLE } else { TOL_VALUE };
    assert!(s.eta_worst <= tol_eta, "{label}: eta worst error {:e}", s.eta_worst);
}

fn counts_within_one<const D: usize>(label: &str, got: &[Descriptor<D>], want: &[Descriptor<D>]) {
    for (r, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            g.n_neighbors.abs_diff(w.n_neighbors) <= 1,
            "{label} row {r}: count {} vs {}",
            g.n_neighbors,
            w.n_neighbors
        );
    }
}

fn run<const D: usize>(cloud: &str, scales_file: &str) {
    let Some((gpu, ev)) = gpu() else { return };
    let set: PointSet<D> = read_cloud(cloud);
    let points: Vec<usize> = read_list(&format!("{cloud}.eval_idx.txt"));
    let scales: Vec<f64> = read_list(scales_file);

    // Exact.
    let exact_pyr = Pyramid::exact_with_leaf_size(&set, gls_gpu::EXACT_LEAF_SIZE);
    let cloud_gpu = GpuCloud::upload(gpu, &exact_pyr).unwrap();
    let plan = Pyramid::<D>::exact_plan(&scales);
    let got = ev
        .evaluate_points_blocking(gpu, &cloud_gpu, &set.positions, &points, &scales, &plan)
        .unwrap();
    let want = MultiScale::new(&set).evaluate_points(&points, &scales);
    counts_within_one(cloud, &got, &want);
    check_stats(
        &format!("{cloud} {scales_file} exact stable"),
        &compare(&got, &want, FitStatus::Stable),
        false,
    );
    check_stats(
        &format!("{cloud} {scales_file} exact unstable"),
        &compare(&got, &want, FitStatus::Unstable),
        true,
    );
    let und = compare(&got, &want, FitStatus::Undefined);
    assert_eq!(und.status_differs, 0, "{cloud}: undefined rows must stay undefined");

    // Level of detail: the same pyramid and plan on both sides.
    let pyr = Pyramid::build(&set, DEFAULT_FRACTION);
    let lod_plan = pyr.plan(&scales);
    let lod_gpu = GpuCloud::upload(gpu, &pyr).unwrap();
    let got = ev
        .evaluate_points_blocking(gpu, &lod_gpu, &set.positions, &points, &scales, &lod_plan)
        .unwrap();
    let want = pyr.evaluate_points(&set.positions, &points, &scales, &lod_plan);
    let levels: Vec<usize> = lod_plan.iter().map(|p| p.level).collect();
    eprintln!("{cloud}: LOD levels per scale {levels:?}");
    check_stats(
        &format!("{cloud} {scales_file} lod stable"),
        &compare(&got, &want, FitStatus::Stable),
        false,
    );
}

#[test]
fn sphere() {
    run::<3>("sphere", "sphere.scales.txt");
}

#[test]
fn sphere_small_scales() {
    run::<3>("sphere", "sphere.small_scales.txt");
}

#[test]
fn plane() {
    run::<3>("plane", "plane.scales.txt");
}

#[test]
fn cylinder() {
    run::<3>("cylinder", "cylinder.scales.txt");
}

#[test]
fn torus() {
    run::<3>("torus", "torus.scales.txt");
}

#[test]
fn bumpy() {
    run::<3>("bumpy", "bumpy.scales.txt");
}

#[test]
fn curve2d() {
    run::<2>("curve2d", "curve2d.scales.txt");
}

#[test]
fn curve2d_small_scales() {
    run::<2>("curve2d", "curve2d.small_scales.txt");
}

#[test]
fn limits_are_read_from_the_adapter() {
    let Some((gpu, ev)) = gpu() else { return };
    let wg = gls_gpu::kernels::workgroup_size(&gpu.limits);
    assert!(wg <= gpu.limits.max_compute_invocations_per_workgroup && wg <= 64);
    assert_eq!(ev.moments.workgroup, wg);
    assert!(
        ev.chunk_size(gpu, 20) * 20 * std::mem::size_of::<gls_gpu::layout::GpuBin>()
            <= gpu.limits.max_storage_buffer_binding_size as usize
    );
    // A device allowing fewer invocations per workgroup gets smaller workgroups.
    let small = wgpu::Limits { max_compute_invocations_per_workgroup: 32, ..gpu.limits.clone() };
    assert_eq!(gls_gpu::kernels::workgroup_size(&small), 32);
    assert_eq!(
        gls_gpu::kernels::grid(10_000_000, 64, 65535),
        (65535u32.min(156250u32.div_ceil(3)), 3)
    );
}

/// Regression: lavapipe stops an invocation after 65535 loop iterations; a ball holding
/// 90,000 points must still be counted whole (the host splits the walk into subtrees).
#[test]
fn walks_longer_than_lavapipes_loop_cap_are_split() {
    let Some((gpu, ev)) = gpu() else { return };
    let side = 300;
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let (x, y) = (i as f64 / side as f64, j as f64 / side as f64);
            pos.push([x, y, 0.1 * (x * 3.0).sin()]);
            nrm.push([0.0, 0.0, 1.0]);
        }
    }
    let set = PointSet::new(pos, nrm).unwrap();
    let scales = [0.051_73, 0.512_3, 2.0];
    let points: Vec<usize> = (0..set.len()).step_by(4999).collect();
    let pyr = Pyramid::exact(&set);
    let cloud = GpuCloud::upload(gpu, &pyr).unwrap();
    let plan = Pyramid::<3>::exact_plan(&scales);
    let got =
        ev.evaluate_points_blocking(gpu, &cloud, &set.positions, &points, &scales, &plan).unwrap();
    let want = MultiScale::new(&set).evaluate_points(&points, &scales);
    for (r, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g.n_neighbors, w.n_neighbors, "row {r}");
        if r % 3 == 2 {
            assert_eq!(g.n_neighbors, set.len());
        }
    }
    check_stats("90k-point ball", &compare(&got, &want, FitStatus::Stable), false);
    // The plan splits the largest walk: its whole-tree cost exceeds the budget.
    let root_cost = cloud.walk_cost(0, &[0.0; 3], 4.0, 0.0);
    assert!(root_cost > gls_gpu::evaluator::WALK_BUDGET, "{root_cost}");
}

/// Regression: one evaluator serves concurrent calls (each call owns its uniform; a shared one
/// let a thread's parameters land in another's dispatch).
#[test]
fn concurrent_calls_on_one_evaluator_match_sequential_ones() {
    let Some((gpu, ev)) = gpu() else { return };
    let set: PointSet<3> = read_cloud("sphere");
    let pyr = Pyramid::exact_with_leaf_size(&set, gls_gpu::EXACT_LEAF_SIZE);
    let cloud = GpuCloud::upload(gpu, &pyr).unwrap();
    let points: Vec<usize> = (0..set.len()).step_by(37).collect();
    let scale_sets: Vec<Vec<f64>> = (0..4)
        .map(|j| vec![0.05 + 0.02 * j as f64, 0.3 + 0.1 * j as f64, 1.0 + 0.2 * j as f64])
        .collect();
    let run = |scales: &Vec<f64>| {
        ev.evaluate_points_blocking(
            gpu,
            &cloud,
            &set.positions,
            &points,
            scales,
            &Pyramid::<3>::exact_plan(scales),
        )
        .unwrap()
    };
    let sequential: Vec<_> = scale_sets.iter().map(run).collect();
    let concurrent: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> = scale_sets.iter().map(|sc| s.spawn(move || run(sc))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, b) in sequential.iter().zip(&concurrent) {
        for (x, y) in a.iter().zip(b) {
            assert_eq!(x.n_neighbors, y.n_neighbors);
            assert!(x.kappa == y.kappa || (x.kappa.is_nan() && y.kappa.is_nan()));
        }
    }
}
