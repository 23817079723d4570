//! gls-wasm: the wasm-bindgen facade of gls-core, and the only crate of ours that uses
//! wasm-bindgen. Typed arrays in, typed arrays out; errors become JavaScript `Error`s.
//!
//! Built by `npm start` / `npm test` with
//! `cargo build --target wasm32-unknown-unknown --release -p gls-wasm` and
//! `wasm-bindgen --target web --out-dir web/src/engine/pkg`; only `web/src/engine/`
//! imports the result, inside a Web Worker.
//!
//! gls-core is a dependency with `default-features = false` (no rayon: single-threaded).
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::math::to_points;
use gls_core::multiscale::MultiScale;
use gls_core::point_set::PointSet;
use gls_core::scales::{default_scales, validate};
use wasm_bindgen::prelude::*;

/// The version of this crate (= the workspace version), e.g. "0.1.0".
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Values per (point, scale) row of [`Analyzer::evaluate_range`], in this order.
pub const COMPACT_FIELDS: [&str; 4] = ["tau", "kappa", "phi", "v"];
/// Values per scale of [`Analyzer::evaluate_full`], in this order (status: 0 stable, 1 unstable,
/// 2 undefined; undefined rows hold NaN values).
pub const FULL_FIELDS: [&str; 14] =
    ["tau", "eta_x", "eta_y", "eta_z", "kappa", "phi", "dtau", "deta_x", "deta_y", "deta_z", "dkappa", "v", "n_neighbors", "status"];

/// The multi-scale GLS analysis of one 3D point set, held by the engine worker so that it
/// can evaluate points in chunks (progress, cancellation) and answer single-point profiles.
#[wasm_bindgen]
pub struct Analyzer {
    ms: MultiScale<3>,
    scales: Vec<f64>,
    n: usize,
}

#[wasm_bindgen]
impl Analyzer {
    /// `positions`, `normals`: flat xyz; `scales`: strictly increasing, or empty for the
    /// default set of the cloud (GLS.md "Scales").
    #[wasm_bindgen(constructor)]
    pub fn new(positions: &[f64], normals: &[f64], scales: &[f64]) -> Result<Analyzer, JsError> {
        if positions.len() % 3 != 0 || normals.len() != positions.len() {
            return Err(JsError::new(&format!(
                "positions ({}) and normals ({}) must be the same multiple of 3",
                positions.len(),
                normals.len()
            )));
        }
        let set = PointSet::new(to_points::<3>(positions), to_points::<3>(normals)).map_err(|e| JsError::new(&e.to_string()))?;
        let scales = if scales.is_empty() { default_scales(&set).map_err(|e| JsError::new(&e))? } else { scales.to_vec() };
        validate(&scales).map_err(|e| JsError::new(&e))?;
        Ok(Analyzer { n: set.len(), ms: MultiScale::new(&set), scales })
    }

    #[wasm_bindgen(getter)]
    pub fn scales(&self) -> Vec<f64> {
        self.scales.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.n
    }

    /// Points `start..end` (clamped to the cloud), row-major (point, scale, [`COMPACT_FIELDS`]), f32.
    pub fn evaluate_range(&self, start: usize, end: usize) -> Vec<f32> {
        let end = end.min(self.n);
        let start = start.min(end);
        let points: Vec<usize> = (start..end).collect();
        let rows = self.ms.evaluate_points(&points, &self.scales);
        rows.iter().flat_map(|d| [d.tau as f32, d.kappa as f32, d.phi as f32, d.v as f32]).collect()
    }

    /// Every value of point `index` at every scale, row-major (scale, [`FULL_FIELDS`]), f64.
    pub fn evaluate_full(&self, index: usize) -> Result<Vec<f64>, JsError> {
        if index >= self.n {
            return Err(JsError::new(&format!("point {index} is out of range ({} points)", self.n)));
        }
        let rows = self.ms.evaluate_points(&[index], &self.scales);
        Ok(rows.iter().flat_map(full_row).collect())
    }
}

fn full_row(d: &Descriptor<3>) -> [f64; 14] {
    let status = match d.status {
        FitStatus::Stable => 0.0,
        FitStatus::Unstable => 1.0,
        FitStatus::Undefined => 2.0,
    };
    [
        d.tau, d.eta[0], d.eta[1], d.eta[2], d.kappa, d.phi, d.dtau, d.deta[0], d.deta[1], d.deta[2], d.dkappa, d.v,
        d.n_neighbors as f64, status,
    ]
}

#[cfg(test)]
mod tests {
    #[test]
    fn version_is_the_workspace_version() {
        assert_eq!(super::version(), env!("CARGO_PKG_VERSION"));
    }

    #[test]
    fn analyzer_on_a_sphere_gives_its_curvature() {
        // 2000 points of a unit sphere (Fibonacci lattice), exact outward normals.
        let n = 2000;
        let mut pos = Vec::new();
        for i in 0..n {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let a = i as f64 * std::f64::consts::PI * (3.0 - 5f64.sqrt());
            pos.extend([r * a.cos(), r * a.sin(), z]);
        }
        let an = super::Analyzer::new(&pos, &pos, &[0.2, 0.4]).unwrap_or_else(|_| panic!("analyzer"));
        let v = an.evaluate_range(0, 10);
        assert_eq!(v.len(), 10 * 2 * 4);
        for row in v.chunks(4) {
            assert!((row[1] - 1.0).abs() < 1e-4 && row[0].abs() < 1e-4 && (row[2] - 1.0).abs() < 1e-4, "{row:?}");
        }
        let full = an.evaluate_full(3).unwrap_or_else(|_| panic!("full"));
        assert_eq!(full.len(), 2 * 14);
        assert!((full[4] - 1.0).abs() < 1e-9 && full[13] == 0.0);
    }
}
