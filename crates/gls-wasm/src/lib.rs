//! gls-wasm: the wasm-bindgen facade of gls-core, and the only crate of ours that uses
//! wasm-bindgen. Typed arrays in, typed arrays out; errors become JavaScript `Error`s.
//!
//! Built by `npm start` / `npm test` with
//! `cargo build --target wasm32-unknown-unknown --release -p gls-wasm` and
//! `wasm-bindgen --target web --out-dir web/src/engine/pkg`; only `web/src/engine/`
//! imports the result, inside a Web Worker.
//!
//! gls-core is a dependency with `default-features = false` (no rayon: single-threaded).
use gls_core::evaluator::{evaluator, Evaluator, Mode};
use gls_core::fit::Descriptor;
use gls_core::math::to_points;
use gls_core::point_set::PointSet;
use gls_core::scales::{default_scales, validate};
use gls_core::similarity::{box_prior_indices, DescriptorTable, Field};
use std::cell::OnceCell;
use wasm_bindgen::prelude::*;

pub mod align;
pub mod gpu;
mod scene;

/// The version of this crate (= the workspace version), e.g. "0.1.0".
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// Values per (point, scale) row of [`Analyzer::evaluate_range`], in this order.
pub const COMPACT_FIELDS: [&str; 4] = ["tau", "kappa", "phi", "v"];
/// Values per scale of [`Analyzer::evaluate_full`], in this order (status: `FitStatus::code`, 0
/// stable, 1 unstable, 2 undefined; undefined rows hold NaN values).
pub const FULL_FIELDS: [&str; 14] = [
    "tau",
    "eta_x",
    "eta_y",
    "eta_z",
    "kappa",
    "phi",
    "dtau",
    "deta_x",
    "deta_y",
    "deta_z",
    "dkappa",
    "v",
    "n_neighbors",
    "status",
];

/// The multi-scale GLS analysis of one 3D point set, held by the engine worker so that it
/// can evaluate points in chunks (progress, cancellation) and answer single-point profiles.
///
/// Two modes, chosen at construction and used by every evaluation ([`Analyzer::evaluate_range`],
/// [`Analyzer::store_range`], [`Analyzer::evaluate_full`]): exact (gls_core::multiscale, every
/// neighbour at every scale; the default) or level of detail (gls_core::lod: the pyramid is built
/// once, with `gls_core::lod::DEFAULT_FRACTION`, and each scale is fitted on the level its plan gives, as
/// `pharos analyze --mode lod` and `GpuAnalyzer.create(…, lod = true)` do).
///
/// The evaluator (kd-tree, node moments or pyramid) is built on the first evaluation, not at
/// construction: the engine worker, whose evaluation workers compute the rows, then pays for it
/// only when a profile is asked for (or [`Analyzer::prepare`]), off the analysis's critical path.
#[wasm_bindgen]
pub struct Analyzer {
    set: PointSet<3>,
    mode: Mode,
    engine: OnceCell<Box<dyn Evaluator<3>>>,
    scales: Vec<f64>,
    n: usize,
    /// Compact descriptors stored by [`Analyzer::store_range`] (allocated on first use).
    table: Option<DescriptorTable>,
}

#[wasm_bindgen]
impl Analyzer {
    /// `positions`, `normals`: flat xyz; `scales`: strictly increasing, or empty for the
    /// default set of the cloud (GLS.md "Scales"). Exact evaluation ([`Analyzer::with_mode`] with
    /// `lod = false`).
    #[wasm_bindgen(constructor)]
    pub fn new(positions: &[f64], normals: &[f64], scales: &[f64]) -> Result<Analyzer, JsError> {
        Analyzer::with_mode(positions, normals, scales, false)
    }

    /// [`Analyzer::new`] in the mode `lod`: false, exact; true, level of detail for coarse scales
    /// (gls_core::evaluator::LodEvaluator, built here once with `DEFAULT_FRACTION`, and its plan for
    /// `scales`; scales whose plan level is 0 are evaluated on the points themselves).
    pub fn with_mode(
        positions: &[f64],
        normals: &[f64],
        scales: &[f64],
        lod: bool,
    ) -> Result<Analyzer, JsError> {
        if !positions.len().is_multiple_of(3) || normals.len() != positions.len() {
            return Err(JsError::new(&format!(
                "positions ({}) and normals ({}) must be the same multiple of 3",
                positions.len(),
                normals.len()
            )));
        }
        let set = PointSet::new(to_points::<3>(positions), to_points::<3>(normals))
            .map_err(|e| JsError::new(&e.to_string()))?;
        let scales = if scales.is_empty() {
            default_scales(&set).map_err(|e| JsError::new(&e))?
        } else {
            scales.to_vec()
        };
        validate(&scales).map_err(|e| JsError::new(&e))?;
        let n = set.len();
        let mode = if lod { Mode::LOD } else { Mode::Exact };
        Ok(Analyzer { n, set, mode, engine: OnceCell::new(), scales, table: None })
    }

    /// Builds the evaluator now (every evaluation builds it on first use otherwise).
    pub fn prepare(&self) {
        self.engine();
    }

    /// "exact" or "lod".
    #[wasm_bindgen(getter)]
    pub fn mode(&self) -> String {
        self.mode.name().into()
    }

    /// The pyramid level each scale is evaluated on (0: the points themselves; all 0 in exact mode).
    #[wasm_bindgen(getter)]
    pub fn levels(&self) -> Vec<u32> {
        if self.mode == Mode::Exact {
            return vec![0; self.scales.len()];
        }
        self.engine().levels(&self.scales).iter().map(|&l| l as u32).collect()
    }

    #[wasm_bindgen(getter)]
    pub fn scales(&self) -> Vec<f64> {
        self.scales.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.n
    }

    #[wasm_bindgen(getter)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Points `start..end` (clamped to the cloud), row-major (point, scale, [`COMPACT_FIELDS`]), f32,
    /// in the analyzer's mode.
    pub fn evaluate_range(&self, start: usize, end: usize) -> Vec<f32> {
        let end = end.min(self.n);
        let start = start.min(end);
        let points: Vec<usize> = (start..end).collect();
        let rows = self.engine().evaluate_points(&points, &self.scales);
        rows.iter().flat_map(|d| [d.tau as f32, d.kappa as f32, d.phi as f32, d.v as f32]).collect()
    }

    /// Every value of point `index` at every scale, row-major (scale, [`FULL_FIELDS`]), f64, in the
    /// analyzer's mode (so a profile in LOD mode is the LOD fit the stored rows hold, in f64).
    pub fn evaluate_full(&self, index: usize) -> Result<Vec<f64>, JsError> {
        if index >= self.n {
            return Err(JsError::new(&format!(
                "point {index} is out of range ({} points)",
                self.n
            )));
        }
        let rows = self.engine().evaluate_points(&[index], &self.scales);
        Ok(rows.iter().flat_map(full_row).collect())
    }
}

/// The browser's additions to [`Analyzer`]: a compact store of every point's descriptors
/// (gls_core::similarity::DescriptorTable: f32, scale-major, fields τ/t, tκ, φ, v) filled chunk by
/// chunk, and the queries the views need from it.
#[wasm_bindgen]
impl Analyzer {
    /// The analyzer of a [`PointCloud`] (which must have normals), without copying through JS.
    pub fn from_cloud(cloud: &PointCloud, scales: &[f64]) -> Result<Analyzer, JsError> {
        let Some(normals) = &cloud.normals else {
            return Err(JsError::new("the point cloud has no normals (estimate them first)"));
        };
        Analyzer::new(&cloud.positions, normals, scales)
    }

    /// [`Analyzer::from_cloud`] in the mode `lod` (see [`Analyzer::with_mode`]).
    pub fn from_cloud_with_mode(
        cloud: &PointCloud,
        scales: &[f64],
        lod: bool,
    ) -> Result<Analyzer, JsError> {
        let Some(normals) = &cloud.normals else {
            return Err(JsError::new("the point cloud has no normals (estimate them first)"));
        };
        Analyzer::with_mode(&cloud.positions, normals, scales, lod)
    }

    /// Evaluates points `start..end` (clamped) at every scale in the analyzer's mode and stores
    /// them; returns how many.
    pub fn store_range(&mut self, start: usize, end: usize) -> usize {
        let end = end.min(self.n);
        let start = start.min(end);
        let points: Vec<usize> = (start..end).collect();
        let rows = self.engine().evaluate_points(&points, &self.scales);
        let (n, scales) = (self.n, &self.scales);
        self.table.get_or_insert_with(|| DescriptorTable::new(n, scales)).set_rows(start, &rows);
        end - start
    }

    /// Stores rows computed elsewhere (by another worker's [`Analyzer::evaluate_range`] over the
    /// same cloud and scales): points `start..`, row-major (point, scale, [`COMPACT_FIELDS`]).
    /// Returns how many points were stored.
    pub fn store_compact(&mut self, start: usize, rows: &[f32]) -> Result<usize, JsError> {
        let s = self.scales.len();
        if !rows.len().is_multiple_of(4 * s) {
            return Err(JsError::new(&format!(
                "{} values are not whole rows of {s} scales x 4 fields",
                rows.len()
            )));
        }
        let count = rows.len() / (4 * s);
        if start + count > self.n {
            return Err(JsError::new(&format!(
                "points {start}..{} are out of range ({} points)",
                start + count,
                self.n
            )));
        }
        let (n, scales) = (self.n, &self.scales);
        let table = self.table.get_or_insert_with(|| DescriptorTable::new(n, scales));
        for (r, row) in rows.chunks_exact(4).enumerate() {
            let (i, k) = (start + r / s, r % s);
            let t = scales[k];
            table.set_values(
                i,
                k,
                (row[0] as f64 / t) as f32,
                (row[1] as f64 * t) as f32,
                row[2],
                row[3],
            );
        }
        Ok(count)
    }

    /// One stored field at scale index `scale`, for every point (NaN where undefined or not yet
    /// stored). `field`: 0 τ/t, 1 tκ, 2 φ, 3 v.
    pub fn field(&self, field: u32, scale: usize) -> Result<Vec<f32>, JsError> {
        let f = Field::from_index(field).ok_or_else(|| {
            JsError::new(&format!("unknown field {field} (0 tau/t, 1 kappa*t, 2 phi, 3 v)"))
        })?;
        if scale >= self.scales.len() {
            return Err(JsError::new(&format!(
                "scale index {scale} is out of range ({} scales)",
                self.scales.len()
            )));
        }
        Ok(match &self.table {
            Some(t) => t.field(f, scale).to_vec(),
            None => vec![f32::NAN; self.n],
        })
    }

    /// The stored descriptors of the points `indices`, row-major (index, scale, [τ/t, tκ, φ, v]),
    /// NaN where undefined or not yet stored: what the engine's test hook reads to compare the
    /// backends (WebGPU or CPU rows) with each other and with `pharos analyze`.
    pub fn stored_rows(&self, indices: &[u32]) -> Result<Vec<f32>, JsError> {
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= self.n) {
            return Err(JsError::new(&format!("point {bad} is out of range ({} points)", self.n)));
        }
        let s = self.scales.len();
        let mut out = Vec::with_capacity(indices.len() * s * 4);
        for &i in indices {
            for k in 0..s {
                for f in Field::ALL {
                    out.push(match &self.table {
                        Some(t) => t.field(f, k)[i as usize],
                        None => f32::NAN,
                    });
                }
            }
        }
        Ok(out)
    }

    /// f_v of every stored point (gls_core::pertinence::feature_value, log-t measure).
    pub fn feature_values(&self) -> Vec<f32> {
        match &self.table {
            Some(t) => t.feature_values(),
            None => vec![0.0; self.n],
        }
    }

    /// The multi-scale dissimilarity D from point `point` to every point, with the box prior
    /// over the scale indices `lo..=hi` (gls_core::similarity), from the stored descriptors.
    pub fn similarity(&self, point: usize, lo: usize, hi: usize) -> Result<Vec<f32>, JsError> {
        if point >= self.n {
            return Err(JsError::new(&format!(
                "point {point} is out of range ({} points)",
                self.n
            )));
        }
        let Some(t) = &self.table else {
            return Err(JsError::new("no descriptors are stored yet (run store_range first)"));
        };
        Ok(t.dissimilarity_from(point, &box_prior_indices(self.scales.len(), lo, hi)))
    }
}

impl Analyzer {
    /// The evaluator, built on first use.
    fn engine(&self) -> &dyn Evaluator<3> {
        self.engine.get_or_init(|| evaluator(&self.set, self.mode)).as_ref()
    }
}

/// The splat radius of each point of the flat xyz `positions` (gls_core::splat_radius: the
/// distance to its `k`-th nearest other point), for drawing a fragment as a closed surface.
#[wasm_bindgen]
pub fn splat_radii(positions: &[f32], k: usize) -> Vec<f32> {
    let points: Vec<[f64; 3]> = positions
        .chunks_exact(3)
        .map(|c| [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])])
        .collect();
    gls_core::splat_radius::splat_radii(&points, k).into_iter().map(|r| r as f32).collect()
}

/// A 3D point cloud in the engine: positions, unit normals when known (from the file, estimated,
/// or exact for the demo), the file's colours and the mesh's triangles.
///
/// The points are never reordered or removed once built (estimating normals replaces only the
/// normals), so the triangles' indices stay valid for the cloud's whole life.
#[wasm_bindgen]
pub struct PointCloud {
    positions: Vec<f64>,
    normals: Option<Vec<f64>>,
    colors: Option<Vec<u8>>,
    /// 3 indices per triangle into the points, when the file had faces (until taken).
    triangles: Option<Vec<u32>>,
    format: String,
    normals_source: String,
    note: String,
}

#[wasm_bindgen]
impl PointCloud {
    #[wasm_bindgen(getter)]
    pub fn len(&self) -> usize {
        self.positions.len() / 3
    }

    #[wasm_bindgen(getter)]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Flat xyz (f64).
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Vec<f64> {
        self.positions.clone()
    }

    /// Flat unit normals (f64), empty when the cloud has none yet.
    #[wasm_bindgen(getter)]
    pub fn normals(&self) -> Vec<f64> {
        self.normals.clone().unwrap_or_default()
    }

    /// RGB bytes per point, empty when the file had no colours.
    #[wasm_bindgen(getter)]
    pub fn colors(&self) -> Vec<u8> {
        self.colors.clone().unwrap_or_default()
    }

    /// The mesh's triangles (3 indices per triangle into the points), moved out; empty when the
    /// file had no faces, and on every call after the first (moving avoids copying a large index
    /// buffer: the caller keeps the one it gets).
    pub fn take_triangles(&mut self) -> Vec<u32> {
        self.triangles.take().unwrap_or_default()
    }

    /// How many triangles the cloud holds (0 when the file had no faces, or once
    /// [`PointCloud::take_triangles`] has moved them out).
    #[wasm_bindgen(getter)]
    pub fn triangle_count(&self) -> usize {
        self.triangles.as_ref().map_or(0, |t| t.len() / 3)
    }

    /// "ply", "obj", "stl", "text" or "demo".
    #[wasm_bindgen(getter)]
    pub fn format(&self) -> String {
        self.format.clone()
    }

    /// Where the normals come from: "file", "estimated", "exact" (the demo), or "none".
    #[wasm_bindgen(getter)]
    pub fn normals_source(&self) -> String {
        self.normals_source.clone()
    }

    /// Why the normals were estimated (empty when they were not).
    #[wasm_bindgen(getter)]
    pub fn note(&self) -> String {
        self.note.clone()
    }

    /// Estimates the normals (gls_core::normals: PCA over the `k` nearest points, then
    /// minimum-spanning-tree orientation), replacing any the cloud had.
    pub fn estimate_normals(&mut self, k: usize) -> Result<(), JsError> {
        let normals = gls_core::normals::estimate_normals(&to_points::<3>(&self.positions), k)
            .map_err(|e| JsError::new(&e.to_string()))?;
        self.normals = Some(normals.into_iter().flatten().collect());
        self.normals_source = "estimated".into();
        Ok(())
    }
}

/// The built-in analysis object (pharos_demo::analysis_object) with `n` points and exact normals.
pub fn demo_cloud(n: usize) -> PointCloud {
    let set = pharos_demo::analysis_object(n.max(1));
    PointCloud {
        positions: set.positions.into_iter().flatten().collect(),
        normals: Some(set.normals.into_iter().flatten().collect()),
        colors: None,
        triangles: None,
        format: "demo".into(),
        normals_source: "exact".into(),
        note: String::new(),
    }
}

/// [`demo_cloud`] for JavaScript.
#[wasm_bindgen]
pub fn demo_analysis_object(n: usize) -> PointCloud {
    demo_cloud(n)
}

/// Parses a point-cloud file: PLY (by its `ply` magic, ascii or binary), OBJ (`.obj`: v, vn, f),
/// STL (`.stl`, binary or ascii: the welded vertices, area-weighted face normals) or whitespace text (`.xyz .txt .pts .asc .xyzn .xyzrgb .csv`: `x y z [nx ny nz] [r g b]`). Normals
/// read from the file are renormalised; when the file has none, or one of them is zero or not
/// finite, the cloud comes back without normals and [`PointCloud::note`] says why, for the caller
/// to run [`PointCloud::estimate_normals`]. A mesh's faces (PLY faces, OBJ `f`, STL facets) come
/// as triangles ([`PointCloud::take_triangles`]). Errors are one line, naming the file.
#[wasm_bindgen]
pub fn parse_point_cloud(bytes: &[u8], file_name: &str) -> Result<PointCloud, JsError> {
    parse_cloud(bytes, file_name).map_err(|e| JsError::new(&e))
}

/// The extensions [`parse_point_cloud`] reads as text.
pub use pharos_formats::TEXT_EXTENSIONS;

/// [`parse_point_cloud`] with a plain error: the format chosen by pharos-formats' one rule
/// (`read_any`: PLY by its magic, OBJ, STL and text by extension, other names as text or refused).
pub fn parse_cloud(bytes: &[u8], file_name: &str) -> Result<PointCloud, String> {
    let (cloud, format) =
        pharos_formats::read_any(bytes, file_name).map_err(|e| format!("{file_name}: {e}"))?;
    let format = format.name();
    if cloud.dim != 3 {
        return Err(format!("{file_name}: {}D points; the app analyses 3D point sets", cloud.dim));
    }
    let n = cloud.len();
    let mut out = PointCloud {
        positions: cloud.positions,
        normals: None,
        colors: cloud.colors,
        triangles: cloud.triangles,
        format: format.into(),
        normals_source: "none".into(),
        note: "the file has no normals".into(),
    };
    if let Some(mut normals) = cloud.normals {
        let bad = normals.chunks_exact(3).position(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            !(l > 0.0 && l.is_finite())
        });
        match bad {
            Some(i) => out.note = format!("the file's normal of point {i} is zero or not finite"),
            None => {
                for v in normals.chunks_exact_mut(3) {
                    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                    v.iter_mut().for_each(|x| *x /= l);
                }
                out.normals = Some(normals);
                out.normals_source = "file".into();
                out.note = String::new();
            }
        }
    }
    debug_assert_eq!(out.len(), n);
    Ok(out)
}

/// The browser's default scale set: [`gls_core::scales::DEFAULT_COUNT`] geometric scales from
/// the default t_min (the scale holding about 15 neighbours) to
/// `min(33% of the diagonal, t_min · √(neighbour_budget / 15))`: on a surface the neighbour count
/// grows as t², so the largest scale holds about `neighbour_budget` neighbours, which bounds the
/// cost of a single-threaded analysis to about n × budget neighbour visits.
#[wasm_bindgen]
pub fn browser_default_scales(
    positions: &[f64],
    neighbour_budget: f64,
) -> Result<Vec<f64>, JsError> {
    budget_scales(positions, neighbour_budget).map_err(|e| JsError::new(&e))
}

/// [`browser_default_scales`] with a plain error (gls_core::scales::budget_scales).
pub fn budget_scales(positions: &[f64], neighbour_budget: f64) -> Result<Vec<f64>, String> {
    if !positions.len().is_multiple_of(3) {
        return Err(format!("{} coordinates are not a multiple of 3", positions.len()));
    }
    let pts = to_points::<3>(positions);
    let normals = vec![[0.0, 0.0, 1.0]; pts.len()];
    let set = PointSet::new(pts, normals).map_err(|e| e.to_string())?;
    gls_core::scales::budget_scales(&set, neighbour_budget)
}

/// The pertinence of one profile (gls_core::pertinence): f_v, μ per scale, ranked pertinent scales.
#[wasm_bindgen]
pub struct ProfilePertinence {
    feature: f64,
    mu: Vec<f64>,
    smoothed: Vec<f64>,
    indices: Vec<u32>,
    values: Vec<f64>,
}

#[wasm_bindgen]
impl ProfilePertinence {
    /// f_v = ∫ tanh(v) d(ln t).
    #[wasm_bindgen(getter)]
    pub fn feature(&self) -> f64 {
        self.feature
    }
    /// μ at each analysed scale.
    #[wasm_bindgen(getter)]
    pub fn mu(&self) -> Vec<f64> {
        self.mu.clone()
    }
    /// The normalised, smoothed v̄σ at each analysed scale.
    #[wasm_bindgen(getter)]
    pub fn smoothed(&self) -> Vec<f64> {
        self.smoothed.clone()
    }
    /// Scale indices of the pertinent scales, strongest first.
    #[wasm_bindgen(getter)]
    pub fn indices(&self) -> Vec<u32> {
        self.indices.clone()
    }
    /// Their μ values, in the same order.
    #[wasm_bindgen(getter)]
    pub fn values(&self) -> Vec<f64> {
        self.values.clone()
    }
}

/// Pertinence of the profile `v` (one value per scale of `scales`, NaN where undefined).
#[wasm_bindgen]
pub fn pertinence_of(scales: &[f64], v: &[f64]) -> Result<ProfilePertinence, JsError> {
    if scales.len() != v.len() {
        return Err(JsError::new(&format!("{} scales but {} values of v", scales.len(), v.len())));
    }
    validate(scales).map_err(|e| JsError::new(&e))?;
    let p = gls_core::pertinence::pertinence(scales, v);
    Ok(ProfilePertinence {
        feature: p.feature,
        mu: p.mu,
        smoothed: p.smoothed,
        indices: p.scales.iter().map(|s| s.index as u32).collect(),
        values: p.scales.iter().map(|s| s.mu).collect(),
    })
}

fn full_row(d: &Descriptor<3>) -> [f64; 14] {
    let status = d.status.code() as f64;
    [
        d.tau,
        d.eta[0],
        d.eta[1],
        d.eta[2],
        d.kappa,
        d.phi,
        d.dtau,
        d.deta[0],
        d.deta[1],
        d.deta[2],
        d.dkappa,
        d.v,
        d.n_neighbors as f64,
        status,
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
        let an =
            super::Analyzer::new(&pos, &pos, &[0.2, 0.4]).unwrap_or_else(|_| panic!("analyzer"));
        let v = an.evaluate_range(0, 10);
        assert_eq!(v.len(), 10 * 2 * 4);
        for row in v.chunks(4) {
            assert!(
                (row[1] - 1.0).abs() < 1e-4 && row[0].abs() < 1e-4 && (row[2] - 1.0).abs() < 1e-4,
                "{row:?}"
            );
        }
        let full = an.evaluate_full(3).unwrap_or_else(|_| panic!("full"));
        assert_eq!(full.len(), 2 * 14);
        assert!((full[4] - 1.0).abs() < 1e-9 && full[13] == 0.0);
    }

    #[test]
    fn stored_descriptors_answer_fields_and_similarity() {
        let cloud = super::demo_cloud(3000);
        let scales =
            super::budget_scales(&cloud.positions, 200.0).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scales.len(), 20);
        let mut an =
            super::Analyzer::from_cloud(&cloud, &scales).unwrap_or_else(|_| panic!("analyzer"));
        assert_eq!(an.store_range(0, 1000) + an.store_range(1000, 5000), 3000);
        let kt = an.field(1, 5).unwrap_or_else(|_| panic!("field"));
        let compact = an.evaluate_range(7, 8);
        assert!(
            (kt[7] - compact[5 * 4 + 1] * scales[5] as f32).abs() < 1e-5 * kt[7].abs().max(1.0)
        );
        let d = an.similarity(7, 0, 19).unwrap_or_else(|_| panic!("similarity"));
        assert_eq!(d.len(), 3000);
        assert_eq!(d[7], 0.0);
        assert!(d.iter().filter(|x| x.is_finite()).count() > 2900);
        assert_eq!(an.feature_values().len(), 3000);
        // Rows from another analyzer stored as compact values give the same fields.
        let mut other =
            super::Analyzer::from_cloud(&cloud, &scales).unwrap_or_else(|_| panic!("analyzer"));
        assert_eq!(
            other.store_compact(7, &an.evaluate_range(7, 9)).unwrap_or_else(|_| panic!("store")),
            2
        );
        let kt2 = other.field(1, 5).unwrap_or_else(|_| panic!("field"));
        assert!((kt2[8] - kt[8]).abs() <= 1e-6 * kt[8].abs().max(1.0) && kt2[9].is_nan());
        let full = an.evaluate_full(7).unwrap_or_else(|_| panic!("full"));
        let v: Vec<f64> = full.chunks(14).map(|r| r[11]).collect();
        let p = super::pertinence_of(&scales, &v).unwrap_or_else(|_| panic!("pertinence"));
        assert_eq!(p.mu().len(), 20);
        assert!((p.feature() - an.feature_values()[7] as f64).abs() < 1e-4);
    }

    /// The stored form of a descriptor, as the table holds it: [τ/t, tκ, φ, v] in f32.
    fn stored_form(d: &gls_core::fit::Descriptor<3>) -> [f32; 4] {
        [(d.tau / d.t) as f32, (d.t * d.kappa) as f32, d.phi as f32, d.v as f32]
    }

    fn same_bits(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn lod_mode_is_the_pyramid_twin_and_exact_mode_is_unchanged() {
        use gls_core::lod::{Pyramid, DEFAULT_FRACTION};
        use gls_core::math::to_points;
        use gls_core::multiscale::MultiScale;
        use gls_core::point_set::PointSet;
        let cloud = super::demo_cloud(6000);
        let n = cloud.len();
        let scales =
            super::budget_scales(&cloud.positions, 1500.0).unwrap_or_else(|e| panic!("{e}"));
        let normals = cloud.normals().clone();
        let set = PointSet::new(to_points::<3>(&cloud.positions), to_points::<3>(&normals))
            .unwrap_or_else(|e| panic!("{e}"));
        let pyramid = Pyramid::build(&set, DEFAULT_FRACTION);
        let plan = pyramid.plan(&scales);
        // The coarse scales do sit on merged levels: the mode changes something.
        assert_eq!(plan[0].level, 0);
        assert!(plan[19].level > 0, "{plan:?}");
        let points: Vec<usize> = (0..n).step_by(37).collect();
        let indices: Vec<u32> = points.iter().map(|&i| i as u32).collect();
        let lod_want = pyramid.evaluate_points(&set.positions, &points, &scales, &plan);
        let exact_want = MultiScale::new(&set).evaluate_points(&points, &scales);

        // LOD: stored rows (store_range in uneven chunks), compact rows and the full profile are
        // gls_core::lod's, bit for bit.
        let mut lod = super::Analyzer::from_cloud_with_mode(&cloud, &scales, true)
            .unwrap_or_else(|_| panic!("analyzer"));
        assert_eq!(lod.mode(), "lod");
        assert_eq!(lod.levels(), plan.iter().map(|p| p.level as u32).collect::<Vec<_>>());
        assert_eq!(
            lod.store_range(0, 2500) + lod.store_range(2500, 4100) + lod.store_range(4100, n),
            n
        );
        let stored = lod.stored_rows(&indices).unwrap_or_else(|_| panic!("rows"));
        assert_eq!(stored.len(), points.len() * 20 * 4);
        for (r, d) in lod_want.iter().enumerate() {
            let want = stored_form(d);
            for f in 0..4 {
                assert!(
                    same_bits(stored[4 * r + f], want[f]),
                    "row {r} field {f}: {} vs {}",
                    stored[4 * r + f],
                    want[f]
                );
            }
        }
        let p = points[5];
        let compact = lod.evaluate_range(p, p + 1);
        let full = lod.evaluate_full(p).unwrap_or_else(|_| panic!("full"));
        for k in 0..20 {
            let d = &lod_want[5 * 20 + k];
            assert_eq!(
                &compact[4 * k..4 * k + 4],
                &[d.tau as f32, d.kappa as f32, d.phi as f32, d.v as f32]
            );
            assert_eq!(full[14 * k + 4].to_bits(), d.kappa.to_bits());
            assert_eq!(full[14 * k + 11].to_bits(), d.v.to_bits());
            assert_eq!(full[14 * k + 12], d.n_neighbors as f64);
        }

        // Exact: new and with_mode(false) store gls_core::multiscale's rows, as before.
        for mut exact in [
            super::Analyzer::from_cloud(&cloud, &scales).unwrap_or_else(|_| panic!("analyzer")),
            super::Analyzer::with_mode(&cloud.positions, &normals, &scales, false)
                .unwrap_or_else(|_| panic!("analyzer")),
        ] {
            assert_eq!(exact.mode(), "exact");
            assert_eq!(exact.levels(), vec![0; 20]);
            exact.store_range(0, n);
            let stored = exact.stored_rows(&indices).unwrap_or_else(|_| panic!("rows"));
            for (r, d) in exact_want.iter().enumerate() {
                let want = stored_form(d);
                for f in 0..4 {
                    assert!(same_bits(stored[4 * r + f], want[f]), "exact row {r} field {f}");
                }
            }
        }

        // And LOD is close to exact (the project's LOD target on stable rows).
        let (mut within, mut stable) = (0, 0);
        for (a, b) in lod_want.iter().zip(&exact_want) {
            if b.status != gls_core::fit::FitStatus::Stable || !a.status.is_defined() {
                continue;
            }
            stable += 1;
            let (x, y) = (stored_form(a), stored_form(b));
            let ok = (0..2).all(|f| (x[f] - y[f]).abs() <= 0.01 * y[f].abs().max(1.0))
                && (x[2] - y[2]).abs() <= 0.01;
            within += ok as usize;
        }
        assert!(
            stable > 1000 && within as f64 >= 0.95 * stable as f64,
            "{within} of {stable} stable rows within the LOD target"
        );
    }

    #[test]
    fn budget_scales_cap_the_largest_scale() {
        let cloud = super::demo_cloud(20000);
        let capped =
            super::budget_scales(&cloud.positions, 1500.0).unwrap_or_else(|e| panic!("{e}"));
        let ratio = capped[19] / capped[0];
        assert!((ratio - 10.0).abs() < 1e-9, "{ratio}");
        let huge = super::budget_scales(&cloud.positions, 1e12).unwrap_or_else(|e| panic!("{e}"));
        assert!(huge[19] > 0.7, "falls back to 33% of the diagonal: {}", huge[19]);
    }

    #[test]
    fn parsing_detects_formats_and_reports_missing_normals() {
        let text = b"0 0 0\n1 0 0\n0 1 0\n1 1 0.1\n";
        let c = super::parse_cloud(text, "a.xyz").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (c.len(), c.format().as_str(), c.normals_source().as_str()),
            (4, "text", "none")
        );
        let c = super::parse_cloud(b"0 0 0 0 0 2.0\n1 0 0 0 0 3.0\n", "b.txt")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.normals_source(), "file");
        assert_eq!(c.normals()[2], 1.0);
        let c = super::parse_cloud(b"0 0 0 0 0 0.0\n1 0 0 0 0 3.0\n", "z.txt")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.normals_source(), "none");
        assert!(c.note().contains("point 0"), "{}", c.note());
        // Colours are kept (x y z nx ny nz r g b).
        let c = super::parse_cloud(b"0 0 0 0 0 1.0 255 0 10\n1 0 0 0 0 1.0 0 128 20\n", "c.xyz")
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.colors(), vec![255, 0, 10, 0, 128, 20]);
        let e = super::parse_cloud(b"solid x\n", "part.dxf").err().unwrap_or_default();
        assert!(e.contains("unsupported file type .dxf"), "{e}");
        let stl = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n";
        let c = super::parse_cloud(stl, "part.STL").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((c.len(), c.format().as_str(), c.normals_source().as_str()), (3, "stl", "file"));
        assert_eq!(c.normals()[2], 1.0);
        let e = super::parse_cloud(b"solid x\n", "part.stl").err().unwrap_or_default();
        assert!(e.starts_with("part.stl: ") && e.contains("no triangles"), "{e}");
        let e = super::parse_cloud(
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
            "t.ply",
        )
        .err()
        .unwrap_or_default();
        assert!(e.starts_with("t.ply: "), "{e}");
        let e = super::parse_cloud(b"hello", "x.ply").err().unwrap_or_default();
        assert!(e.contains("not a PLY file"), "{e}");
    }

    #[test]
    fn a_mesh_keeps_its_triangles_until_they_are_taken() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let mut c = super::parse_cloud(obj, "quad.obj").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.triangle_count(), 2);
        c.estimate_normals(3).unwrap_or_else(|_| panic!("normals"));
        assert_eq!(c.take_triangles(), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!((c.triangle_count(), c.take_triangles()), (0, vec![]), "moved out");
        let mut c =
            super::parse_cloud(b"0 0 0\n1 0 0\n0 1 0\n", "a.xyz").unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((c.triangle_count(), c.take_triangles()), (0, vec![]), "no faces");
        assert_eq!(super::demo_cloud(100).triangle_count(), 0);
    }
}
