//! A fragment prepared for matching: downsampled points with unit normals in sphere trees at
//! a few nested resolutions (for the coarse ICP stages), and the size figures the default
//! parameters are derived from (bounding-box diagonal, spacing).

use super::downsample::voxel_downsample;
use super::shape::ShapeTable;
use super::sphere_tree::SphereTree;
use gls_core::linalg::{distance_squared, normalized, V3};
use std::sync::{Arc, Mutex};

/// Default cap on the points kept for matching ("a few tens of thousands").
pub const DEFAULT_MAX_POINTS: usize = 30_000;
/// Smallest level kept (points).
pub const MIN_LEVEL_POINTS: usize = 600;
/// Each coarser level keeps `1 / LEVEL_RATIO` of the next finer one.
pub const LEVEL_RATIO: usize = 4;

#[derive(Clone, Debug, PartialEq)]
pub enum FragmentError {
    Empty,
    NoNormals,
    LengthMismatch {
        positions: usize,
        normals: usize,
    },
    /// Fewer than 3 points with finite coordinates and a non-zero normal.
    TooFewValidPoints(usize),
}

impl std::fmt::Display for FragmentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FragmentError::Empty => f.write_str("the fragment has no points"),
            FragmentError::NoNormals => {
                f.write_str("the fragment has no normals (registration needs nx ny nz)")
            }
            FragmentError::LengthMismatch { positions, normals } => {
                write!(f, "{positions} positions but {normals} normals")
            }
            FragmentError::TooFewValidPoints(n) => {
                write!(f, "only {n} points have finite coordinates and a non-zero normal")
            }
        }
    }
}

impl std::error::Error for FragmentError {}

/// One resolution of a fragment: a nested, spatially uniform subset of the matching points.
#[derive(Clone, Debug)]
pub struct Level {
    /// Points in tree order.
    pub tree: SphereTree,
    /// Unit normals, in tree order.
    pub normals: Vec<V3>,
    /// Typical distance between neighbouring points of this level.
    pub spacing: f64,
}

impl Level {
    pub fn len(&self) -> usize {
        self.tree.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tree.is_empty()
    }
}

#[derive(Clone, Debug)]
pub struct Fragment {
    /// `levels[0]` holds all matching points; each next level about a quarter of the previous,
    /// chosen by a pseudo-random rank (a hash of the source index), so the subsets are nested,
    /// uniform and do not depend on the point order.
    pub levels: Vec<Level>,
    /// Axis-aligned bounding-box diagonal of the source points.
    pub diag: f64,
    /// Typical distance between neighbouring matching points (2 × median nearest distance).
    pub spacing: f64,
    /// Points before downsampling.
    pub source_len: usize,
    /// The GLS curvature of the matching points at the last scales asked for ([`Fragment::shape_at`]).
    shape: ShapeCache,
}

/// The last [`ShapeTable`] computed for a fragment (the app aligns one pair again and again).
#[derive(Debug, Default)]
struct ShapeCache(Mutex<Option<Arc<ShapeTable>>>);

impl Clone for ShapeCache {
    fn clone(&self) -> Self {
        ShapeCache(Mutex::new(self.0.lock().map(|c| c.clone()).unwrap_or(None)))
    }
}

fn hash_rank(i: u64) -> u64 {
    gls_core::rng::SplitMix64::new(i).next_u64()
}

impl Fragment {
    /// From flat `x y z` and `nx ny nz` buffers (3 numbers a point). Points with a non-finite
    /// coordinate or a zero normal are skipped; normals are renormalised.
    pub fn from_flat(
        positions: &[f64],
        normals: Option<&[f64]>,
        max_points: usize,
    ) -> Result<Fragment, FragmentError> {
        let Some(normals) = normals else { return Err(FragmentError::NoNormals) };
        if positions.len() != normals.len() {
            return Err(FragmentError::LengthMismatch {
                positions: positions.len() / 3,
                normals: normals.len() / 3,
            });
        }
        let p: Vec<V3> = positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let n: Vec<V3> = normals.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        Fragment::new(&p, &n, max_points)
    }

    pub fn new(
        positions: &[V3],
        normals: &[V3],
        max_points: usize,
    ) -> Result<Fragment, FragmentError> {
        if positions.is_empty() {
            return Err(FragmentError::Empty);
        }
        if positions.len() != normals.len() {
            return Err(FragmentError::LengthMismatch {
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        let mut src = Vec::with_capacity(positions.len());
        let mut pts = Vec::with_capacity(positions.len());
        let mut nrm = Vec::with_capacity(positions.len());
        for (i, (p, n)) in positions.iter().zip(normals).enumerate() {
            if p.iter().all(|v| v.is_finite()) {
                if let Some(u) = normalized(n) {
                    src.push(i);
                    pts.push(*p);
                    nrm.push(u);
                }
            }
        }
        if pts.len() < 3 {
            return Err(FragmentError::TooFewValidPoints(pts.len()));
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let diag = distance_squared(&lo, &hi).sqrt();
        let keep = voxel_downsample(&pts, max_points);
        // order the kept points by rank: every level is a prefix of this order
        let mut order: Vec<(u64, usize)> =
            keep.iter().map(|&k| (hash_rank(src[k] as u64), k)).collect();
        order.sort_unstable();
        let mut levels = Vec::new();
        let mut n = order.len();
        loop {
            let p: Vec<V3> = order[..n].iter().map(|&(_, k)| pts[k]).collect();
            let tree = SphereTree::new(&p);
            let normals = tree.original.iter().map(|&i| nrm[order[i as usize].1]).collect();
            let spacing = spacing_of(&tree, diag);
            levels.push(Level { tree, normals, spacing });
            if n / LEVEL_RATIO < MIN_LEVEL_POINTS {
                break;
            }
            n /= LEVEL_RATIO;
        }
        let spacing = levels[0].spacing;
        Ok(Fragment {
            levels,
            diag,
            spacing,
            source_len: positions.len(),
            shape: ShapeCache::default(),
        })
    }

    /// The GLS curvature of the matching points at `scales` (crate::shape), computed on the
    /// first call for these scales and kept until other scales are asked for.
    pub fn shape_at(&self, scales: &[f64]) -> Arc<ShapeTable> {
        if let Ok(cached) = self.shape.0.lock() {
            if let Some(t) = cached.as_ref().filter(|t| t.scales == scales) {
                return Arc::clone(t);
            }
        }
        let table = Arc::new(ShapeTable::compute(self.full(), scales));
        if let Ok(mut cached) = self.shape.0.lock() {
            *cached = Some(Arc::clone(&table));
        }
        table
    }

    /// Matching points (of the finest level).
    pub fn len(&self) -> usize {
        self.levels[0].len()
    }

    pub fn is_empty(&self) -> bool {
        self.levels[0].is_empty()
    }

    /// The finest level.
    pub fn full(&self) -> &Level {
        &self.levels[0]
    }

    /// The mean of the matching points (of the finest level).
    pub fn centroid(&self) -> V3 {
        let pts = &self.full().tree.points;
        let mut c = [0.0; 3];
        for q in pts {
            for k in 0..3 {
                c[k] += q[k];
            }
        }
        let n = pts.len().max(1) as f64;
        [c[0] / n, c[1] / n, c[2] / n]
    }

    /// The level whose size is nearest to `points` (ratio-wise).
    pub fn level_near(&self, points: usize) -> &Level {
        let want = (points.max(1) as f64).ln();
        self.levels
            .iter()
            .min_by(|x, y| {
                let dx = ((x.len().max(1) as f64).ln() - want).abs();
                let dy = ((y.len().max(1) as f64).ln() - want).abs();
                dx.partial_cmp(&dy).unwrap()
            })
            .unwrap()
    }
}

/// 2 × the median nearest-neighbour distance of up to 512 evenly spread points.
fn spacing_of(tree: &SphereTree, diag: f64) -> f64 {
    let step = (tree.len() / 512).max(1);
    let mut d: Vec<f64> = (0..tree.len())
        .step_by(step)
        .filter_map(|i| {
            tree.nearest_excluding(&tree.points[i], f64::INFINITY, i).map(|(_, d2)| d2.sqrt())
        })
        .collect();
    if d.is_empty() {
        return diag * 0.01;
    }
    let m = d.len() / 2;
    d.select_nth_unstable_by(m, |a, b| a.partial_cmp(b).unwrap());
    2.0 * d[m]
}
