//! Helpers shared by the tests of several Pharos crates (a dev-dependency only): where
//! `../shared` is, plain readers of the oracle's whitespace text files (kept independent of
//! pharos-formats on purpose), and seeded generators of test clouds (splitmix64, the seeds in
//! the callers, so every run sees the same points).
use gls_core::math::Vector;
use gls_core::point_set::PointSet;
pub use gls_core::rng::SplitMix64;
use std::path::{Path, PathBuf};

/// The `shared` folder beside the repository.
pub fn shared_dir() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared");
    assert!(p.is_dir(), "tests need ../shared beside the repository (looked for {})", p.display());
    p
}

pub fn oracle_dir() -> PathBuf {
    shared_dir().join("oracle")
}

/// `x y [z] nx ny [nz]` per line.
pub fn read_cloud<const D: usize>(path: &Path) -> (Vec<[f64; D]>, Vec<[f64; D]>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split_whitespace().map(|s| s.parse().unwrap()).collect();
        assert_eq!(v.len(), 2 * D);
        pos.push(std::array::from_fn(|k| v[k]));
        nrm.push(std::array::from_fn(|k| v[D + k]));
    }
    (pos, nrm)
}

/// The oracle cloud `name` (`oracle/clouds/{name}.txt`) as a point set.
pub fn oracle_cloud<const D: usize>(name: &str) -> PointSet<D> {
    let (pos, nrm) = read_cloud::<D>(&oracle_dir().join("clouds").join(format!("{name}.txt")));
    PointSet::new(pos, nrm).unwrap()
}

/// One number per line.
pub fn read_list<T: std::str::FromStr>(path: &Path) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.trim().parse().unwrap())
        .collect()
}

/// `n` points uniform in the cube [-1, 1]^D.
pub fn uniform_points<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
    let mut s = SplitMix64::new(seed);
    (0..n).map(|_| std::array::from_fn(|_| s.next_f64() * 2.0 - 1.0)).collect()
}

/// `n` random points on a sphere of radius `r` about the origin, outward normals.
pub fn random_sphere(n: usize, r: f64, seed: u64) -> PointSet<3> {
    let mut s = SplitMix64::new(seed);
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for _ in 0..n {
        let z = 2.0 * s.next_f64() - 1.0;
        let a = 2.0 * std::f64::consts::PI * s.next_f64();
        let q = (1.0 - z * z).sqrt();
        let u = [q * a.cos(), q * a.sin(), z];
        pos.push([r * u[0], r * u[1], r * u[2]]);
        nrm.push(u);
    }
    PointSet::new(pos, nrm).unwrap()
}

/// A bumpy height field z = f(x, y) over [-1, 1]² with its exact normals, perturbed by `noise`.
pub fn bumpy(n: usize, seed: u64, noise: f64) -> PointSet<3> {
    let mut s = SplitMix64::new(seed);
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    for _ in 0..n {
        let (x, y) = (2.0 * s.next_f64() - 1.0, 2.0 * s.next_f64() - 1.0);
        let z = 0.05 * (20.0 * x).sin() * (20.0 * y).sin() + 0.3 * (2.0 * x).sin();
        let fx = (20.0 * x).cos() * (20.0 * y).sin() + 0.6 * (2.0 * x).cos();
        let fy = (20.0 * x).sin() * (20.0 * y).cos();
        let mut nn = [-fx + noise * (s.next_f64() - 0.5), -fy + noise * (s.next_f64() - 0.5), 1.0];
        let l = (nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]).sqrt();
        nn.iter_mut().for_each(|v| *v /= l);
        pos.push([x, y, z]);
        nrm.push(nn);
    }
    PointSet::new(pos, nrm).unwrap()
}

/// What a GPU test does when no adapter appears: it fails, telling how to get one (Mesa's
/// lavapipe, a Vulkan driver on the CPU: Debian's `mesa-vulkan-drivers`), unless the
/// environment says `PHAROS_REQUIRE_GPU=0`; then it says loudly that the GPU part is skipped
/// and the caller returns early.
pub fn no_gpu_adapter(what: &str, reason: &str) {
    let msg = format!("{what}: no GPU adapter ({reason}). Install Mesa's lavapipe (Debian/Ubuntu: apt-get install mesa-vulkan-drivers) or set PHAROS_REQUIRE_GPU=0 to skip the GPU tests");
    if std::env::var("PHAROS_REQUIRE_GPU").is_ok_and(|v| v == "0") {
        eprintln!("!!! SKIPPED (PHAROS_REQUIRE_GPU=0): {msg}");
    } else {
        panic!("{msg}");
    }
}
