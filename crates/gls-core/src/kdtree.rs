//! A build-once kd-tree over points in `D` dimensions, in flat buffers.
//!
//! Points are reordered so that every node covers a contiguous range of
//! [`KdTree::positions`]; [`KdTree::order`] maps a tree slot back to the caller's index.
//! Nodes are stored depth-first in one `Vec` with explicit child links, so the whole
//! structure can be uploaded to a GPU as three flat arrays (nodes, positions, order).
//!
//! Radius queries use the strict rule `d < r` (Ponca's rule for GLS neighbourhoods).

use crate::math::{distance_squared, Real, Vector};

/// Default maximum number of points in a leaf.
pub const LEAF_SIZE: usize = 32;

/// One node: its bounding box and its contiguous range of tree slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node<const D: usize> {
    pub lo: Vector<D>,
    pub hi: Vector<D>,
    /// First tree slot covered.
    pub start: u32,
    /// One past the last tree slot covered.
    pub end: u32,
    /// Index of the left child; the right child is `right`. Both are 0 for a leaf.
    pub left: u32,
    pub right: u32,
}

impl<const D: usize> Node<D> {
    pub fn is_leaf(&self) -> bool {
        self.left == 0
    }

    /// Smallest squared distance from `p` to the node's box (0 inside).
    #[inline]
    pub fn min_distance_squared(&self, p: &Vector<D>) -> Real {
        let mut s = 0.0;
        for k in 0..D {
            let d = if p[k] < self.lo[k] {
                self.lo[k] - p[k]
            } else if p[k] > self.hi[k] {
                p[k] - self.hi[k]
            } else {
                0.0
            };
            s += d * d;
        }
        s
    }

    /// Largest squared distance from `p` to a corner of the node's box.
    #[inline]
    pub fn max_distance_squared(&self, p: &Vector<D>) -> Real {
        let mut s = 0.0;
        for k in 0..D {
            let (a, b) = ((p[k] - self.lo[k]).abs(), (self.hi[k] - p[k]).abs());
            // Branches, not f64::max: max is a library call in wasm32.
            let d = if a > b { a } else { b };
            s += d * d;
        }
        s
    }
}

/// What [`KdTree::walk`] does with a node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Visit {
    /// The node was handled whole.
    Take,
    /// Look at its children (a leaf is handled whole either way).
    Descend,
}

/// A neighbour found by a query: the caller's point index and its squared distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor {
    pub index: usize,
    pub distance_squared: Real,
}

/// The kd-tree: positions in tree order, the map back to the caller's indices, the nodes.
///
/// ```
/// use gls_core::kdtree::KdTree;
/// let points: Vec<[f64; 2]> = (0..100).map(|i| [(i % 10) as f64, (i / 10) as f64]).collect();
/// let tree = KdTree::build(&points);
/// let mut near = Vec::new();
/// tree.within(&[0.0, 0.0], 1.5, |i, _d2| near.push(i)); // strict rule: d < r
/// near.sort();
/// assert_eq!(near, vec![0, 1, 10, 11]);
/// assert_eq!(tree.nearest_one(&[9.2, 9.1]).unwrap().index, 99);
/// ```
#[derive(Clone, Debug)]
pub struct KdTree<const D: usize> {
    /// Positions in tree order.
    pub positions: Vec<Vector<D>>,
    /// `order[slot]` = the caller's index of the point in tree slot `slot`.
    pub order: Vec<u32>,
    /// Nodes depth-first; `nodes[0]` is the root (absent for an empty tree).
    pub nodes: Vec<Node<D>>,
}

impl<const D: usize> KdTree<D> {
    /// Builds the tree: median split on the widest axis of each node's box until
    /// at most [`LEAF_SIZE`] points remain. O(n log n).
    pub fn build(points: &[Vector<D>]) -> Self {
        Self::build_with_leaf_size(points, LEAF_SIZE)
    }

    /// [`KdTree::build`] with leaves of at most `leaf_size` (≥ 1) points.
    pub fn build_with_leaf_size(points: &[Vector<D>], leaf_size: usize) -> Self {
        Self::build_with_split(points, leaf_size, &|n| n / 2)
    }

    /// The tree split on the widest axis of each node's box, `split(n)` of a node's `n` points
    /// (in `1..n`) going left, until at most `leaf_size` (≥ 1) points remain: the median
    /// ([`KdTree::build_with_leaf_size`]) or a multiple of a block size (`lod`'s block tree).
    pub fn build_with_split(
        points: &[Vector<D>],
        leaf_size: usize,
        split: &dyn Fn(usize) -> usize,
    ) -> Self {
        let leaf_size = leaf_size.max(1);
        assert!(points.len() < u32::MAX as usize, "too many points for a kd-tree");
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * points.len() / leaf_size + 1);
        if !points.is_empty() {
            build_node(points, &mut order, (0, points.len()), leaf_size, split, &mut nodes);
        }
        let positions = order.iter().map(|&i| points[i as usize]).collect();
        KdTree { positions, order, nodes }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Calls `f(index, d²)` for every point with `|q - p| < radius`, in tree order.
    pub fn within(&self, p: &Vector<D>, radius: Real, mut f: impl FnMut(usize, Real)) {
        let r2 = radius * radius;
        self.leaves_within(p, radius, |start, end, _, _| {
            for s in start..end {
                let d2 = distance_squared(&self.positions[s], p);
                if d2 < r2 {
                    f(self.order[s] as usize, d2);
                }
            }
        });
    }

    /// All points with `|q - p| < radius`, sorted by distance.
    pub fn within_sorted(&self, p: &Vector<D>, radius: Real) -> Vec<Neighbor> {
        let mut out = Vec::new();
        self.within(p, radius, |index, distance_squared| {
            out.push(Neighbor { index, distance_squared })
        });
        out.sort_by(|a, b| {
            a.distance_squared.total_cmp(&b.distance_squared).then(a.index.cmp(&b.index))
        });
        out
    }

    /// Calls `f(start, end, min_d², max_d²)` for every leaf whose box comes closer than `radius`
    /// to `p`, with the box's smallest and largest squared distance to `p`. Slots `start..end`
    /// index [`KdTree::positions`] and [`KdTree::order`].
    pub fn leaves_within(
        &self,
        p: &Vector<D>,
        radius: Real,
        mut f: impl FnMut(usize, usize, Real, Real),
    ) {
        self.walk(p, radius, |node, dmin, dmax| {
            if node.is_leaf() {
                f(node.start as usize, node.end as usize, dmin, dmax);
            }
            Visit::Descend
        });
    }

    /// Depth-first walk over the nodes that come closer than `radius` to `p`: `visit(node,
    /// min_d², max_d²)` says whether to take the node whole ([`Visit::Take`]) or to descend into
    /// its children ([`Visit::Descend`], which takes a leaf whole).
    pub fn walk(
        &self,
        p: &Vector<D>,
        radius: Real,
        mut visit: impl FnMut(&Node<D>, Real, Real) -> Visit,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let r2 = radius * radius;
        let mut stack: [u32; 64] = [0; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            let dmin = node.min_distance_squared(p);
            if dmin >= r2 {
                continue;
            }
            let dmax = node.max_distance_squared(p);
            if visit(node, dmin, dmax) == Visit::Descend && !node.is_leaf() {
                stack[top] = node.right;
                stack[top + 1] = node.left;
                top += 2;
            }
        }
    }

    /// The `k` nearest points to `p` (fewer if the tree has fewer), sorted by distance;
    /// ties broken by index.
    pub fn nearest_k(&self, p: &Vector<D>, k: usize) -> Vec<Neighbor> {
        let mut best = Vec::new();
        self.nearest_k_into(p, k, &mut best, &mut Vec::new());
        best
    }

    /// [`KdTree::nearest_k`] into `best`, with `stack` as working memory: no allocation once both
    /// have grown, for callers that query every point.
    pub fn nearest_k_into(
        &self,
        p: &Vector<D>,
        k: usize,
        best: &mut Vec<Neighbor>,
        stack: &mut Vec<(u32, Real)>,
    ) {
        best.clear();
        stack.clear();
        let k = k.min(self.len());
        if k == 0 {
            return;
        }
        // Sorted list of the best k so far (k is small in practice).
        let mut worst = Real::INFINITY;
        stack.push((0, self.nodes[0].min_distance_squared(p)));
        while let Some((id, dmin)) = stack.pop() {
            if best.len() == k && dmin > worst {
                continue;
            }
            let node = &self.nodes[id as usize];
            if node.is_leaf() {
                for s in node.start as usize..node.end as usize {
                    let d2 = distance_squared(&self.positions[s], p);
                    let cand = Neighbor { index: self.order[s] as usize, distance_squared: d2 };
                    if best.len() < k || less(&cand, &best[k - 1]) {
                        let at = best.partition_point(|b| less(b, &cand));
                        best.insert(at, cand);
                        best.truncate(k);
                        if best.len() == k {
                            worst = best[k - 1].distance_squared;
                        }
                    }
                }
            } else {
                let l = &self.nodes[node.left as usize];
                let r = &self.nodes[node.right as usize];
                let (dl, dr) = (l.min_distance_squared(p), r.min_distance_squared(p));
                // Push the farther child first so the nearer one is visited first.
                if dl <= dr {
                    stack.push((node.right, dr));
                    stack.push((node.left, dl));
                } else {
                    stack.push((node.left, dl));
                    stack.push((node.right, dr));
                }
            }
        }
    }

    /// The nearest point to `p`, if any.
    pub fn nearest_one(&self, p: &Vector<D>) -> Option<Neighbor> {
        self.nearest_k(p, 1).into_iter().next()
    }
}

fn less(a: &Neighbor, b: &Neighbor) -> bool {
    (a.distance_squared, a.index) < (b.distance_squared, b.index)
}

/// Builds the node of slots `start..end` and its subtree, depth-first; returns its index.
fn build_node<const D: usize>(
    points: &[Vector<D>],
    order: &mut [u32],
    (start, end): (usize, usize),
    leaf_size: usize,
    split: &dyn Fn(usize) -> usize,
    nodes: &mut Vec<Node<D>>,
) -> u32 {
    let mut lo = [Real::INFINITY; D];
    let mut hi = [Real::NEG_INFINITY; D];
    for &i in &order[start..end] {
        let p = &points[i as usize];
        for k in 0..D {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let id = nodes.len() as u32;
    nodes.push(Node { lo, hi, start: start as u32, end: end as u32, left: 0, right: 0 });
    if end - start <= leaf_size {
        return id;
    }
    let mut axis = 0;
    for k in 1..D {
        if hi[k] - lo[k] > hi[axis] - lo[axis] {
            axis = k;
        }
    }
    let mid = start + split(end - start);
    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        points[a as usize][axis].total_cmp(&points[b as usize][axis]).then(a.cmp(&b))
    });
    // Depth is bounded by log2(n / LEAF_SIZE) + 1 < 64 for any u32 count.
    let left = build_node(points, order, (start, mid), leaf_size, split, nodes);
    let right = build_node(points, order, (mid, end), leaf_size, split, nodes);
    nodes[id as usize].left = left;
    nodes[id as usize].right = right;
    id
}
