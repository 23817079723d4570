//! A kd-tree over 3-D points with a bounding sphere per node (the thesis's sphere hierarchy):
//! bounded nearest-neighbour queries, and the recursive intersection of two hierarchies with
//! radii inflated by `d_T / 2` that finds the candidate contact surface.
//!
//! The points are stored in tree order (each node owns a contiguous range); `original[i]`
//! gives the caller's index of tree point `i`.

use super::rigid::Rigid;
use gls_core::linalg::{distance_squared, V3};

/// Points per leaf.
pub const LEAF_SIZE: usize = 8;

#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub center: V3,
    pub radius: f64,
    pub start: u32,
    pub end: u32,
    /// Index of the right child; the left child is the next node. 0 for a leaf.
    pub right: u32,
    pub axis: u8,
    pub split: f64,
}

impl Node {
    #[inline(always)]
    pub fn is_leaf(&self) -> bool {
        self.right == 0
    }
}

#[derive(Clone, Debug)]
pub struct SphereTree {
    pub points: Vec<V3>,
    pub original: Vec<u32>,
    pub nodes: Vec<Node>,
}

impl SphereTree {
    /// Builds the tree (median split on the widest axis of each node's box).
    pub fn new(points: &[V3]) -> SphereTree {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * points.len() / LEAF_SIZE + 2);
        if !points.is_empty() {
            build(points, &mut order, 0, points.len(), &mut nodes);
        }
        let pts = order.iter().map(|&i| points[i as usize]).collect();
        SphereTree { points: pts, original: order, nodes }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The tree point closest to `q` within `max_dist` (strictly closer), as
    /// `(tree index, squared distance)`.
    pub fn nearest(&self, q: &V3, max_dist: f64) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        self.nearest_where(q, max_dist, |_| true)
    }

    /// As [`nearest`](Self::nearest) but never returns tree point `skip` (for spacing estimates).
    pub fn nearest_excluding(&self, q: &V3, max_dist: f64, skip: usize) -> Option<(usize, f64)> {
        self.nearest_where(q, max_dist, |i| i != skip)
    }

    /// The closest tree point to `q` within `max_dist` among those `accept` takes (tree
    /// indices), e.g. those whose normal faces `q`'s: on a thin wall the nearest point may lie
    /// on the other face, and the nearest acceptable one is the pair.
    pub fn nearest_where(
        &self,
        q: &V3,
        max_dist: f64,
        accept: impl Fn(usize) -> bool,
    ) -> Option<(usize, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = (usize::MAX, max_dist * max_dist);
        self.nearest_in(0, q, &mut best, &accept);
        (best.0 != usize::MAX).then_some(best)
    }

    fn nearest_in(
        &self,
        node: usize,
        q: &V3,
        best: &mut (usize, f64),
        accept: &impl Fn(usize) -> bool,
    ) {
        let n = &self.nodes[node];
        // sphere test: the closest possible point of the node
        let dc = distance_squared(q, &n.center).sqrt() - n.radius;
        if dc > 0.0 && dc * dc >= best.1 {
            return;
        }
        if n.is_leaf() {
            for i in n.start as usize..n.end as usize {
                let d = distance_squared(q, &self.points[i]);
                if d < best.1 && accept(i) {
                    *best = (i, d);
                }
            }
            return;
        }
        let diff = q[n.axis as usize] - n.split;
        let (near, far) =
            if diff < 0.0 { (node + 1, n.right as usize) } else { (n.right as usize, node + 1) };
        self.nearest_in(near, q, best, accept);
        if diff * diff < best.1 {
            self.nearest_in(far, q, best, accept);
        }
    }

    /// The leaves of `self` whose sphere, inflated by `d_t / 2`, intersects a leaf sphere of
    /// `other` inflated by `d_t / 2`, with `other` placed by `pose` (other's coordinates into
    /// self's frame). Every point of `self` within `d_t` of a point of `other` lies in a
    /// returned leaf (conservative: farther points come too). Leaves are node indices.
    pub fn contact_leaves(&self, other: &SphereTree, pose: &Rigid, d_t: f64, out: &mut Vec<u32>) {
        out.clear();
        if self.nodes.is_empty() || other.nodes.is_empty() {
            return;
        }
        let mut marked = vec![false; self.nodes.len()];
        let mut stack: Vec<(u32, u32)> = Vec::with_capacity(256);
        stack.push((0, 0));
        while let Some((ia, ib)) = stack.pop() {
            let na = &self.nodes[ia as usize];
            if na.is_leaf() && marked[ia as usize] {
                continue;
            }
            let nb = &other.nodes[ib as usize];
            let cb = pose.apply(&nb.center);
            let reach = na.radius + nb.radius + d_t;
            if distance_squared(&na.center, &cb) > reach * reach {
                continue;
            }
            match (na.is_leaf(), nb.is_leaf()) {
                (true, true) => {
                    marked[ia as usize] = true;
                    out.push(ia);
                }
                (false, true) => {
                    stack.push((ia + 1, ib));
                    stack.push((na.right, ib));
                }
                (true, false) => {
                    stack.push((ia, ib + 1));
                    stack.push((ia, nb.right));
                }
                (false, false) => {
                    if na.radius >= nb.radius {
                        stack.push((ia + 1, ib));
                        stack.push((na.right, ib));
                    } else {
                        stack.push((ia, ib + 1));
                        stack.push((ia, nb.right));
                    }
                }
            }
        }
        out.sort_unstable();
    }
}

fn build(
    points: &[V3],
    order: &mut [u32],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> usize {
    let slice = &mut order[start..end];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in slice.iter() {
        let p = &points[i as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let center = [(lo[0] + hi[0]) * 0.5, (lo[1] + hi[1]) * 0.5, (lo[2] + hi[2]) * 0.5];
    let radius = slice
        .iter()
        .map(|&i| distance_squared(&points[i as usize], &center))
        .fold(0.0f64, f64::max)
        .sqrt();
    let id = nodes.len();
    nodes.push(Node {
        center,
        radius,
        start: start as u32,
        end: end as u32,
        right: 0,
        axis: 0,
        split: 0.0,
    });
    if end - start <= LEAF_SIZE {
        return id;
    }
    let axis =
        (0..3).max_by(|&a, &b| (hi[a] - lo[a]).partial_cmp(&(hi[b] - lo[b])).unwrap()).unwrap();
    let mid = (end - start) / 2;
    slice.select_nth_unstable_by(mid, |&i, &j| {
        points[i as usize][axis]
            .partial_cmp(&points[j as usize][axis])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let split = points[slice[mid] as usize][axis];
    build(points, order, start, start + mid, nodes);
    let right = build(points, order, start + mid, end, nodes);
    nodes[id].right = right as u32;
    nodes[id].axis = axis as u8;
    nodes[id].split = split;
    id
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(n: usize, seed: u64) -> Vec<V3> {
        let mut s = seed;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| [r() * 10.0, r() * 10.0, r() * 3.0]).collect()
    }

    #[test]
    fn nearest_matches_brute_force() {
        let p = cloud(3000, 7);
        let t = SphereTree::new(&p);
        for q in cloud(200, 99) {
            let bf = p
                .iter()
                .enumerate()
                .map(|(i, x)| (i, distance_squared(&q, x)))
                .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
                .unwrap();
            let (i, d) = t.nearest(&q, 100.0).unwrap();
            assert_eq!(t.original[i] as usize, bf.0);
            assert!((d - bf.1).abs() < 1e-12);
            let bounded = t.nearest(&q, 0.05);
            assert_eq!(bounded.is_some(), bf.1 < 0.0025);
            // With a predicate (odd original indices only): its brute-force twin.
            let odd = |i: usize| t.original[i] % 2 == 1;
            let bf = p
                .iter()
                .enumerate()
                .filter(|(i, _)| i % 2 == 1)
                .map(|(i, x)| (i, distance_squared(&q, x)))
                .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
                .unwrap();
            let (i, d) = t.nearest_where(&q, 100.0, odd).unwrap();
            assert_eq!(t.original[i] as usize, bf.0);
            assert!((d - bf.1).abs() < 1e-12);
        }
    }

    #[test]
    fn contact_leaves_are_conservative() {
        let a = cloud(2000, 3);
        let b: Vec<V3> = cloud(2000, 5).iter().map(|p| [p[0], p[1], p[2] + 3.5]).collect();
        let ta = SphereTree::new(&a);
        let tb = SphereTree::new(&b);
        let pose = Rigid::from_rotation_vector([0.0, 0.0, 0.1]);
        let d_t = 0.8;
        let mut leaves = Vec::new();
        ta.contact_leaves(&tb, &pose, d_t, &mut leaves);
        let mut in_contact = vec![false; ta.len()];
        for &l in &leaves {
            let n = ta.nodes[l as usize];
            for i in n.start..n.end {
                in_contact[i as usize] = true;
            }
        }
        let moved: Vec<V3> = tb.points.iter().map(|p| pose.apply(p)).collect();
        let mut needed = 0;
        for (i, p) in ta.points.iter().enumerate() {
            if moved.iter().any(|q| distance_squared(p, q) <= d_t * d_t) {
                needed += 1;
                assert!(in_contact[i]);
            }
        }
        assert!(needed > 0 && needed < ta.len());
        assert!(in_contact.iter().filter(|&&c| c).count() < ta.len());
    }
}
