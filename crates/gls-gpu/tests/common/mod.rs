//! Shared helpers of the gls-gpu tests: the oracle clouds, one device for the whole test binary,
//! and the error statistics of one set of rows against its CPU twin.
#![allow(dead_code)]
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::point_set::PointSet;
use gls_gpu::{Evaluator, Gpu};
use std::sync::OnceLock;

/// The oracle cloud `name` as a point set.
pub fn read_cloud<const D: usize>(name: &str) -> PointSet<D> {
    pharos_test_support::oracle_cloud(name)
}

pub fn read_list<T: std::str::FromStr>(file: &str) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    pharos_test_support::read_list(&pharos_test_support::oracle_dir().join("clouds").join(file))
}

/// One device and evaluator for the whole test binary. No adapter is a failure (install
/// lavapipe), or `None`, said loudly, with `PHAROS_REQUIRE_GPU=0`.
pub fn gpu() -> Option<&'static (Gpu, Evaluator)> {
    static GPU: OnceLock<Option<(Gpu, Evaluator)>> = OnceLock::new();
    GPU.get_or_init(|| {
        let names = gls_gpu::device::adapter_names();
        eprintln!("wgpu adapters: {names:?}");
        match Gpu::acquire_blocking() {
            Ok(gpu) => {
                eprintln!("GPU tests run on: {}", gpu.describe());
                let ev = Evaluator::new(&gpu);
                Some((gpu, ev))
            }
            Err(e) => {
                pharos_test_support::no_gpu_adapter("the GPU-vs-CPU comparisons", &e.to_string());
                None
            }
        }
    })
    .as_ref()
}

/// The compared quantities, dimensionless: (name, value of a row).
pub fn quantities<const D: usize>(d: &Descriptor<D>) -> [(&'static str, f64); 7] {
    let t = d.t;
    let deta: f64 = d.deta.iter().map(|x| x * x).sum::<f64>().sqrt();
    [
        ("tau/t", d.tau / t),
        ("t*kappa", t * d.kappa),
        ("phi", d.phi),
        ("dtau", d.dtau),
        ("t*|deta|", t * deta),
        ("t^2*dkappa", t * t * d.dkappa),
        ("v", d.v),
    ]
}

/// Worst error of every quantity over the rows compared, with `|a − b| / max(1, |b|)` (absolute
/// below 1, relative above: the quantities are dimensionless), and row counts.
#[derive(Debug, Default, Clone)]
pub struct Stats {
    pub rows: usize,
    pub compared: usize,
    pub count_differs: usize,
    pub status_differs: usize,
    pub eta_worst: f64,
    pub worst: [f64; 7],
    pub names: [&'static str; 7],
}

pub fn err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// Compares `got` with `want` on the rows whose status is `status` in `want`.
pub fn compare<const D: usize>(
    got: &[Descriptor<D>],
    want: &[Descriptor<D>],
    status: FitStatus,
) -> Stats {
    assert_eq!(got.len(), want.len());
    let mut s = Stats { names: quantities(&want[0]).map(|q| q.0), ..Default::default() };
    for (g, w) in got.iter().zip(want) {
        if w.status != status {
            continue;
        }
        s.rows += 1;
        if g.n_neighbors != w.n_neighbors {
            s.count_differs += 1;
        }
        if g.status != w.status {
            s.status_differs += 1;
            continue;
        }
        if status == FitStatus::Undefined {
            continue;
        }
        s.compared += 1;
        for (k, ((_, a), (_, b))) in quantities(g).iter().zip(quantities(w).iter()).enumerate() {
            s.worst[k] = s.worst[k].max(err(*a, *b));
        }
        let de: f64 = g.eta.iter().zip(&w.eta).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        s.eta_worst = s.eta_worst.max(de);
    }
    s
}

pub fn print(label: &str, s: &Stats) {
    let q: Vec<String> =
        s.names.iter().zip(&s.worst).map(|(n, w)| format!("{n} {w:.1e}")).collect();
    eprintln!(
        "{label}: {} rows, {} compared, count differs {}, status differs {}; worst: eta {:.1e}, {}",
        s.rows,
        s.compared,
        s.count_differs,
        s.status_differs,
        s.eta_worst,
        q.join(", ")
    );
}
