//! Scale sets t_1 < … < t_S (GLS.md "Scales").

use crate::kdtree::KdTree;
use crate::math::Real;
use crate::point_set::PointSet;

/// How the scales are spaced between t_min and t_max.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spacing {
    /// `t_k = t_min (t_max/t_min)^{k/(S−1)}` (the default).
    Geometric,
    /// `t_k = (√t_min + k/(S−1) (√t_max − √t_min))²` (the thesis's plots).
    Quadratic,
    /// `t_k = t_min + k/(S−1) (t_max − t_min)`.
    Linear,
}

impl std::str::FromStr for Spacing {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "geometric" => Ok(Spacing::Geometric),
            "quadratic" => Ok(Spacing::Quadratic),
            "linear" => Ok(Spacing::Linear),
            _ => Err(format!("unknown spacing '{s}' (geometric, quadratic or linear)")),
        }
    }
}

/// `count` scales from `tmin` to `tmax` inclusive.
pub fn scale_set(
    tmin: Real,
    tmax: Real,
    count: usize,
    spacing: Spacing,
) -> Result<Vec<Real>, String> {
    if !(tmin > 0.0 && tmin.is_finite() && tmax.is_finite()) {
        return Err(format!("scales must be positive and finite (tmin {tmin}, tmax {tmax})"));
    }
    if count == 0 {
        return Err("the scale count must be at least 1".into());
    }
    if count == 1 {
        return Ok(vec![tmin]);
    }
    if !(tmax > tmin) {
        return Err(format!("tmax ({tmax}) must be larger than tmin ({tmin})"));
    }
    let f = |k: usize| k as Real / (count - 1) as Real;
    let v: Vec<Real> = (0..count)
        .map(|k| match spacing {
            Spacing::Geometric => tmin * (tmax / tmin).powf(f(k)),
            Spacing::Quadratic => {
                let s = tmin.sqrt() + f(k) * (tmax.sqrt() - tmin.sqrt());
                s * s
            }
            Spacing::Linear => tmin + f(k) * (tmax - tmin),
        })
        .collect();
    let mut v = v;
    v[0] = tmin;
    v[count - 1] = tmax;
    validate(&v)?;
    Ok(v)
}

/// Checks that the scales are finite, positive and strictly increasing.
pub fn validate(scales: &[Real]) -> Result<(), String> {
    if scales.is_empty() {
        return Err("no scales".into());
    }
    for (k, &t) in scales.iter().enumerate() {
        if !(t > 0.0 && t.is_finite()) {
            return Err(format!("scale {} is {t}: scales must be positive and finite", k + 1));
        }
        if k > 0 && !(t > scales[k - 1]) {
            return Err(format!(
                "scale {} ({t}) is not larger than the previous one ({})",
                k + 1,
                scales[k - 1]
            ));
        }
    }
    Ok(())
}

/// Number of scales of the default set.
pub const DEFAULT_COUNT: usize = 20;
/// Neighbours (the point itself included) held by the smallest default scale.
pub const DEFAULT_NEIGHBORS: usize = 15;

/// The default scale set of a cloud (GLS.md "Scales"): [`DEFAULT_COUNT`] geometric scales from
/// 1.02 × the median distance to the [`DEFAULT_NEIGHBORS`]-th closest point (the oracle's rule,
/// median over at most 2000 points taken at a fixed stride) to 33% of the bounding-box diagonal.
pub fn default_scales<const D: usize>(set: &PointSet<D>) -> Result<Vec<Real>, String> {
    if set.len() < DEFAULT_NEIGHBORS {
        return Err(format!(
            "{} points are too few for the default scales (at least {DEFAULT_NEIGHBORS})",
            set.len()
        ));
    }
    let tree = KdTree::build(&set.positions);
    let stride = set.len().div_ceil(2000);
    let mut d: Vec<Real> = (0..set.len())
        .step_by(stride)
        .map(|i| {
            tree.nearest_k(&set.positions[i], DEFAULT_NEIGHBORS)
                .last()
                .map_or(0.0, |n| n.distance_squared.sqrt())
        })
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    let tmin = 1.02 * d[d.len() / 2];
    let tmax = 0.33 * set.diagonal();
    if !(tmin > 0.0) {
        return Err("the points coincide: no default scale".into());
    }
    scale_set(tmin, tmax.max(tmin * 1.5), DEFAULT_COUNT, Spacing::Geometric)
}

/// The browser's default scale set (README "Scales in the browser"): the count and t_min of
/// [`default_scales`], with t_max capped at `t_min · √(neighbour_budget / 15)` (on a surface
/// the neighbour count grows as t², so the largest scale holds about `neighbour_budget`
/// neighbours) when that is below 33% of the diagonal.
pub fn budget_scales<const D: usize>(
    set: &PointSet<D>,
    neighbour_budget: Real,
) -> Result<Vec<Real>, String> {
    let full = default_scales(set)?;
    let (tmin, tmax) = (full[0], full[full.len() - 1]);
    let base = DEFAULT_NEIGHBORS as Real;
    let capped = tmin * (neighbour_budget.max(base) / base).sqrt();
    if capped >= tmax {
        return Ok(full);
    }
    scale_set(tmin, capped.max(tmin * 1.5), full.len(), Spacing::Geometric)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_scales_match_the_oracle_rule() {
        let v = scale_set(0.0101, 0.965142677, 20, Spacing::Geometric).unwrap();
        assert_eq!(v.len(), 20);
        assert_eq!(v[0], 0.0101);
        assert_eq!(v[19], 0.965142677);
        assert!((v[1] - 0.0128394).abs() < 1e-6);
        for s in [Spacing::Quadratic, Spacing::Linear] {
            let v = scale_set(0.1, 1.0, 5, s).unwrap();
            assert!(v.windows(2).all(|w| w[1] > w[0]));
        }
        assert!(validate(&[0.1, 0.1]).is_err());
        assert!(validate(&[f64::NAN]).is_err());
        assert!(scale_set(-1.0, 1.0, 3, Spacing::Linear).is_err());
    }
}
