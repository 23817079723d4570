//! Shared helpers of the integration tests: where `../shared` is, and plain readers of the
//! oracle's whitespace text files (kept independent of the crate's own parsers on purpose).
#![allow(dead_code)]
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
