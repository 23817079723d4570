//! The work: a pyramid uploaded as flat buffers ([`GpuCloud`]) and the two-kernel multi-scale
//! evaluation ([`Evaluator`]), exact (every scale on level 0) or level of detail, following a
//! [`gls_core::lod::ScalePlan`] computed on the CPU. Results come back as
//! [`gls_core::fit::Descriptor`]s in f64, like the CPU paths, so callers switch backends freely.
//!
//! Chunking follows the device's limits: the bins of one chunk (`n × slots × 144` bytes) must fit
//! one storage binding, the workgroup grid is split along y past the per-dimension limit.
//!
//! Walk splitting: Mesa's lavapipe stops an invocation after 65535 loop iterations in all
//! (gallivm's loop limiter), which a walk over a large ball passes (100k neighbours at 33% of the
//! diagonal on the 170k cloud). So each scale's walk is split into subtrees (work slots) whose
//! walks, costed on the host for a stride of the queries with the kernel's own culling tests,
//! stay within [`WALK_BUDGET`]; the kernel counts its iterations, the fit flags any row fed by a
//! walk that reached [`ITERATION_CAP`], and the host then halves the budget and reruns. Splitting
//! also balances the work of the large scales on real GPUs.

use crate::device::{Gpu, GpuError};
use crate::kernels::{workgroup_size, FitKernel, MomentsKernel};
use crate::layout::*;
use gls_core::fit::{Descriptor, FitStatus};
use gls_core::lod::{Pyramid, ScalePlan};
use gls_core::math::{Real, Vector};
use std::sync::{Arc, Mutex};
use std::task::{Poll, Waker};

/// Upper bound on the evaluation points of one chunk (also bounded by the device's limits).
pub const DEFAULT_MAX_CHUNK: usize = 16384;

/// Loop iterations planned per walk (below [`ITERATION_CAP`], which lavapipe's 65535 bounds).
pub const WALK_BUDGET: u64 = 40000;

/// Queries (a fixed stride of the evaluated points) whose walks are costed to plan the split.
const PLAN_QUERIES: usize = 48;

/// At most 2^8 parts per scale.
const MAX_SPLIT_DEPTH: usize = 8;

/// A pyramid's levels on the device: every level's nodes and samples concatenated.
pub struct GpuCloud {
    pub nodes: wgpu::Buffer,
    pub samples: wgpu::Buffer,
    /// Second-order terms of the merged samples (levels ≥ 1), from slot `merged_base` on.
    pub second: wgpu::Buffer,
    pub merged_base: u32,
    /// Root node of each level.
    pub roots: Vec<u32>,
    /// Cell size of each level (0 for level 0).
    pub cells: Vec<Real>,
    /// The frame of the f32 positions: every position is stored relative to this point.
    pub centre: [f64; 3],
    pub dim: usize,
    /// Level-0 kd-tree slot of each point: queries are sorted by it for coherent traversal.
    slot_of: Vec<u32>,
    /// Host copy of the node buffer, for planning the walks.
    host_nodes: Vec<GpuNode>,
    /// Loop iterations of a walk that visits the whole subtree of each node (as the kernel
    /// counts them: 1 per node popped, `end − start + 1` per leaf).
    subtree_cost: Vec<u64>,
    pub sample_count: usize,
    pub node_count: usize,
}

fn split(v: f64) -> (f32, f32) {
    let hi = v as f32;
    (hi, (v - hi as f64) as f32)
}

fn embed<const D: usize>(p: &Vector<D>) -> [f64; 3] {
    let mut out = [0.0; 3];
    out[..D].copy_from_slice(p);
    out
}

/// f32 at or below `v`.
fn round_down(v: f64) -> f32 {
    let f = v as f32;
    if f as f64 > v {
        f.next_down()
    } else {
        f
    }
}

/// f32 at or above `v`.
fn round_up(v: f64) -> f32 {
    let f = v as f32;
    if (f as f64) < v {
        f.next_up()
    } else {
        f
    }
}

fn tree_depth<const D: usize>(tree: &gls_core::kdtree::KdTree<D>) -> usize {
    if tree.nodes.is_empty() {
        return 0;
    }
    let mut best = 0;
    let mut stack = vec![(0u32, 1usize)];
    while let Some((id, depth)) = stack.pop() {
        best = best.max(depth);
        let n = &tree.nodes[id as usize];
        if !n.is_leaf() {
            stack.push((n.left, depth + 1));
            stack.push((n.right, depth + 1));
        }
    }
    best
}

fn create_buffer(gpu: &Gpu, label: &str, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.len().max(64) as u64,
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    gpu.queue.write_buffer(&buffer, 0, bytes);
    buffer
}

fn binding_limit(gpu: &Gpu) -> u64 {
    gpu.limits.max_storage_buffer_binding_size.min(gpu.limits.max_buffer_size)
}

impl GpuCloud {
    /// Uploads every level of `pyramid` (use [`Pyramid::exact`] for exact evaluation only).
    pub fn upload<const D: usize>(gpu: &Gpu, pyramid: &Pyramid<D>) -> Result<GpuCloud, GpuError> {
        assert!(D == 2 || D == 3, "the GPU path handles 2D and 3D point sets");
        let level0 = &pyramid.levels[0];
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for q in &level0.tree.positions {
            let q = embed(q);
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let centre: [f64; 3] =
            std::array::from_fn(|k| if lo[k].is_finite() { 0.5 * (lo[k] + hi[k]) } else { 0.0 });
        let mut nodes: Vec<GpuNode> = Vec::new();
        let mut samples: Vec<GpuSample> = Vec::new();
        let mut second: Vec<GpuSecond> = Vec::new();
        let merged_base = level0.samples.len() as u32;
        let mut roots = Vec::new();
        for level in &pyramid.levels {
            let depth = tree_depth(&level.tree);
            if depth >= STACK {
                return Err(GpuError::Work(format!(
                    "kd-tree depth {depth} exceeds the kernels' stack ({STACK})"
                )));
            }
            let node_base = nodes.len() as u32;
            let slot_base = samples.len() as u32;
            roots.push(node_base);
            for n in &level.tree.nodes {
                let (l, h) = (embed(&n.lo), embed(&n.hi));
                let leaf = n.is_leaf();
                nodes.push(GpuNode {
                    lo: std::array::from_fn(|k| round_down(l[k] - centre[k])),
                    start: slot_base + n.start,
                    hi: std::array::from_fn(|k| round_up(h[k] - centre[k])),
                    end: slot_base + n.end,
                    left: if leaf { 0 } else { node_base + n.left },
                    right: if leaf { 0 } else { node_base + n.right },
                    _pad0: 0,
                    _pad1: 0,
                });
            }
            for s in &level.samples {
                let (q, m) = (embed(&s.position), embed(&s.normal));
                let parts: [(f32, f32); 3] = std::array::from_fn(|k| split(q[k] - centre[k]));
                samples.push(GpuSample {
                    hi: std::array::from_fn(|k| parts[k].0),
                    weight: s.weight as f32,
                    lo: std::array::from_fn(|k| parts[k].1),
                    a: (s.weight * s.spread) as f32,
                    normal: std::array::from_fn(|k| m[k] as f32),
                    nqn: (s.weight * s.qn) as f32,
                });
                if samples.len() as u32 > merged_base {
                    let mut c = [[0.0f64; 3]; 3];
                    let mut kk = [[0.0f64; 3]; 3];
                    for r in 0..D {
                        for col in 0..D {
                            c[r][col] = s.weight * s.cov[r][col];
                            kk[r][col] = s.weight * s.cross[r][col];
                        }
                    }
                    let f = |v: f64| v as f32;
                    second.push(GpuSecond {
                        c0: [f(c[0][0]), f(c[0][1]), f(c[0][2]), f(c[1][1])],
                        c1: [f(c[1][2]), f(c[2][2]), f(kk[0][0]), f(kk[0][1])],
                        k1: [f(kk[0][2]), f(kk[1][0]), f(kk[1][1]), f(kk[1][2])],
                        k2: [f(kk[2][0]), f(kk[2][1]), f(kk[2][2]), 0.0],
                    });
                }
            }
        }
        let limit = binding_limit(gpu);
        for (what, bytes) in [
            ("samples", std::mem::size_of_val(samples.as_slice())),
            ("nodes", std::mem::size_of_val(nodes.as_slice())),
            ("second", std::mem::size_of_val(second.as_slice())),
        ] {
            if bytes as u64 > limit {
                return Err(GpuError::Work(format!("{what}: {bytes} bytes exceed the device's storage binding limit ({limit} bytes)")));
            }
        }
        let subtree_cost = subtree_costs(&nodes, &roots);
        let mut slot_of = vec![0u32; level0.tree.len()];
        for (slot, &i) in level0.tree.order.iter().enumerate() {
            slot_of[i as usize] = slot as u32;
        }
        Ok(GpuCloud {
            nodes: create_buffer(
                gpu,
                "gls nodes",
                bytemuck::cast_slice(&nodes),
                wgpu::BufferUsages::STORAGE,
            ),
            samples: create_buffer(
                gpu,
                "gls samples",
                bytemuck::cast_slice(&samples),
                wgpu::BufferUsages::STORAGE,
            ),
            second: create_buffer(
                gpu,
                "gls second",
                bytemuck::cast_slice(&second),
                wgpu::BufferUsages::STORAGE,
            ),
            merged_base,
            roots,
            cells: pyramid.levels.iter().map(|l| l.cell).collect(),
            centre,
            dim: D,
            slot_of,
            subtree_cost,
            sample_count: samples.len(),
            node_count: nodes.len(),
            host_nodes: nodes,
        })
    }

    /// The loop iterations of the kernel's walk from `root` for a query at `p` (relative to the
    /// centre) over the annulus `r_in2 ≤ d² < r2`, with the kernel's culling tests.
    pub fn walk_cost(&self, root: u32, p: &[f64; 3], r2: f64, r_in2: f64) -> u64 {
        let margin = 1.0001;
        let mut cost = 0;
        let mut stack = vec![root];
        while let Some(id) = stack.pop() {
            cost += 1;
            let n = &self.host_nodes[id as usize];
            let (mut dmin2, mut dmax2) = (0.0, 0.0);
            for k in 0..3 {
                let (lo, hi) = (n.lo[k] as f64 - p[k], n.hi[k] as f64 - p[k]);
                let dmin = lo.max(-hi).max(0.0);
                let dmax = lo.abs().max(hi.abs());
                dmin2 += dmin * dmin;
                dmax2 += dmax * dmax;
            }
            if dmin2 >= r2 * margin || dmax2 * margin < r_in2 {
                continue;
            }
            if n.left == 0 {
                cost += (n.end - n.start) as u64 + 1;
            } else if dmax2 < r2 / margin && dmin2 >= r_in2 * margin {
                // Wholly inside the annulus: the kernel walks all of it.
                cost += self.subtree_cost[id as usize] - 1;
            } else {
                stack.push(n.right);
                stack.push(n.left);
            }
        }
        cost
    }

    /// The subtrees `m` levels below `root` (leaves above that depth stay themselves): a
    /// partition of `root`'s samples.
    pub fn frontier(&self, root: u32, m: usize) -> Vec<u32> {
        let mut f = vec![root];
        for _ in 0..m {
            f = f
                .iter()
                .flat_map(|&id| {
                    let n = &self.host_nodes[id as usize];
                    if n.left == 0 {
                        vec![id]
                    } else {
                        vec![n.left, n.right]
                    }
                })
                .collect();
        }
        f
    }
}

/// `subtree_cost` of every node (children come after their parent in depth-first order).
fn subtree_costs(nodes: &[GpuNode], _roots: &[u32]) -> Vec<u64> {
    let mut cost = vec![0u64; nodes.len()];
    for id in (0..nodes.len()).rev() {
        let n = &nodes[id];
        cost[id] = 1 + if n.left == 0 {
            (n.end - n.start) as u64 + 1
        } else {
            cost[n.left as usize] + cost[n.right as usize]
        };
    }
    cost
}

/// The two kernels. Every call owns its buffers (uniform included), so one evaluator serves
/// concurrent calls from several threads.
pub struct Evaluator {
    pub moments: MomentsKernel,
    pub fit: FitKernel,
    /// Upper bound on the points of one chunk.
    pub max_chunk: usize,
}

/// A oneshot future for `map_async`: natively the callback has already run when the device
/// poll returns; in the browser it runs from the event loop.
struct MapFuture(Arc<Mutex<MapState>>);

/// The callback's result, and the waker of the task awaiting it.
type MapState = (Option<Result<(), wgpu::BufferAsyncError>>, Option<Waker>);

impl std::future::Future for MapFuture {
    type Output = Result<(), wgpu::BufferAsyncError>;
    fn poll(self: std::pin::Pin<&mut Self>, cx: &mut std::task::Context<'_>) -> Poll<Self::Output> {
        let mut state = self.0.lock().expect("map state");
        match state.0.take() {
            Some(r) => Poll::Ready(r),
            None => {
                state.1 = Some(cx.waker().clone());
                Poll::Pending
            }
        }
    }
}

async fn read_back<T: bytemuck::Pod>(
    gpu: &Gpu,
    buffer: &wgpu::Buffer,
    count: usize,
) -> Result<Vec<T>, GpuError> {
    let bytes = (count * std::mem::size_of::<T>()) as u64;
    let slice = buffer.slice(..bytes);
    let state = Arc::new(Mutex::new((None, None::<Waker>)));
    let cb = state.clone();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let mut s = cb.lock().expect("map state");
        s.0 = Some(r);
        if let Some(w) = s.1.take() {
            w.wake();
        }
    });
    #[cfg(not(target_arch = "wasm32"))]
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| GpuError::Work(e.to_string()))?;
    #[cfg(target_arch = "wasm32")]
    let _ = gpu;
    MapFuture(state).await.map_err(|e| GpuError::Work(format!("map_async: {e}")))?;
    let view =
        slice.get_mapped_range().map_err(|e| GpuError::Work(format!("mapped range: {e:?}")))?;
    let out = bytemuck::cast_slice::<u8, T>(&view).to_vec();
    drop(view);
    buffer.unmap();
    Ok(out)
}

impl Evaluator {
    pub fn new(gpu: &Gpu) -> Evaluator {
        let wg = workgroup_size(&gpu.limits);
        Evaluator {
            moments: MomentsKernel::new(&gpu.device, wg),
            fit: FitKernel::new(&gpu.device, wg),
            max_chunk: DEFAULT_MAX_CHUNK,
        }
    }

    /// The points of one chunk with `n_slots` work slots (bins) per point on this device.
    pub fn chunk_size(&self, gpu: &Gpu, n_slots: usize) -> usize {
        let per_point = (n_slots * std::mem::size_of::<GpuBin>()) as u64;
        let by_limit = (binding_limit(gpu) / per_point.max(1)) as usize;
        self.max_chunk.min(by_limit).max(1)
    }

    /// Descriptors of the points `points` (positions `positions[i]`, the cloud the pyramid was
    /// built from) at every scale, point-major, following `plan` (`Pyramid::plan` for level of
    /// detail, `Pyramid::exact_plan` for exact evaluation).
    pub async fn evaluate_points<const D: usize>(
        &self,
        gpu: &Gpu,
        cloud: &GpuCloud,
        positions: &[Vector<D>],
        points: &[usize],
        scales: &[Real],
        plan: &[ScalePlan],
    ) -> Result<Vec<Descriptor<D>>, GpuError> {
        let s = scales.len();
        if s == 0 || s > MAX_SCALES {
            return Err(GpuError::Work(format!(
                "{s} scales: the GPU path takes 1 to {MAX_SCALES}"
            )));
        }
        if plan.len() != s {
            return Err(GpuError::Work("one plan entry per scale".into()));
        }
        if let Some(bad) = plan.iter().find(|p| p.level >= cloud.roots.len()) {
            return Err(GpuError::Work(format!(
                "the plan uses level {} but the cloud has {} levels",
                bad.level,
                cloud.roots.len()
            )));
        }
        let mut budget = WALK_BUDGET;
        loop {
            let (table, slots) = self.plan_slots(cloud, positions, points, scales, plan, budget)?;
            match self.run(gpu, cloud, positions, points, scales, &table, &slots).await? {
                Some(rows) => return Ok(rows),
                None if budget > 1000 => budget /= 2,
                None => {
                    return Err(GpuError::Work(
                        "a walk still reaches the iteration cap with the smallest budget".into(),
                    ))
                }
            }
        }
    }

    /// The scale table and the work slots: every scale's walk split into subtrees so that the
    /// walks of sampled queries stay within `budget` loop iterations.
    fn plan_slots<const D: usize>(
        &self,
        cloud: &GpuCloud,
        positions: &[Vector<D>],
        points: &[usize],
        scales: &[Real],
        plan: &[ScalePlan],
        budget: u64,
    ) -> Result<([GpuScale; MAX_SCALES], Vec<[u32; 4]>), GpuError> {
        let s = scales.len();
        let stride = (points.len() / PLAN_QUERIES).max(1);
        let probes: Vec<[f64; 3]> = points
            .iter()
            .step_by(stride)
            .map(|&i| {
                let p = embed(&positions[i]);
                std::array::from_fn(|k| p[k] - cloud.centre[k])
            })
            .collect();
        let mut table = [GpuScale::default(); MAX_SCALES];
        let mut slots: Vec<[u32; 4]> = Vec::new();
        for k in 0..s {
            let t2 = (scales[k] * scales[k]) as f32;
            let r_in2 = if plan[k].segment_start == k { 0.0 } else { table[k - 1].t2 };
            let root = cloud.roots[plan[k].level];
            let worst = |part: u32| -> u64 {
                if cloud.subtree_cost[part as usize] <= budget {
                    return 0;
                }
                let est = probes
                    .iter()
                    .map(|p| cloud.walk_cost(part, p, t2 as f64, r_in2 as f64))
                    .max()
                    .unwrap_or(0);
                est + est / 2
            };
            let mut parts = vec![root];
            for m in 0..=MAX_SPLIT_DEPTH {
                let f = cloud.frontier(root, m);
                parts = f;
                if parts.iter().all(|&p| worst(p) <= budget) {
                    break;
                }
            }
            table[k] = GpuScale {
                t: scales[k] as f32,
                t2,
                r_in2,
                segment_start: plan[k].segment_start as u32,
                slot_begin: slots.len() as u32,
                slot_count: parts.len() as u32,
                ..Default::default()
            };
            slots.extend(parts.iter().map(|&p| [k as u32, p, 0, 0]));
        }
        if slots.len() > MAX_SLOTS {
            return Err(GpuError::Work(format!("{} work slots (more than {MAX_SLOTS}): too many scales or too large a cloud for one pass", slots.len())));
        }
        Ok((table, slots))
    }

    /// One pass over every chunk; `None` if a row reports a truncated walk.
    #[allow(clippy::too_many_arguments)]
    async fn run<const D: usize>(
        &self,
        gpu: &Gpu,
        cloud: &GpuCloud,
        positions: &[Vector<D>],
        points: &[usize],
        scales: &[Real],
        table: &[GpuScale; MAX_SCALES],
        slot_list: &[[u32; 4]],
    ) -> Result<Option<Vec<Descriptor<D>>>, GpuError> {
        let s = scales.len();
        let n_slots = slot_list.len();
        let mut slots = [[0u32; 4]; MAX_SLOTS];
        slots[..n_slots].copy_from_slice(slot_list);
        // Queries in level-0 tree order.
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        order.sort_by_key(|&r| cloud.slot_of.get(points[r as usize]).copied().unwrap_or(u32::MAX));
        let chunk = self.chunk_size(gpu, n_slots);
        let max_dim = gpu.limits.max_compute_workgroups_per_dimension;
        let n_max = chunk.min(points.len()).max(1);
        let usage_rw = wgpu::BufferUsages::STORAGE;
        let queries_buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gls queries"),
            size: (n_max * std::mem::size_of::<GpuQuery>()) as u64,
            usage: usage_rw | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bins_buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gls bins"),
            size: (n_max * n_slots * std::mem::size_of::<GpuBin>()) as u64,
            usage: usage_rw,
            mapped_at_creation: false,
        });
        let out_bytes = (n_max * s * std::mem::size_of::<GpuDescriptor>()) as u64;
        let out_buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gls out"),
            size: out_bytes,
            usage: usage_rw | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gls staging"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // This call's uniform: a buffer shared between calls would let one thread's write land
        // between another's write and submit.
        let params_buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gls params"),
            size: std::mem::size_of::<GpuParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let moments_bg = self.moments.bind(
            &gpu.device,
            &params_buf,
            &cloud.nodes,
            &cloud.samples,
            &queries_buf,
            &bins_buf,
            &cloud.second,
        );
        let fit_bg = self.fit.bind(&gpu.device, &params_buf, &bins_buf, &out_buf);

        let mut rows: Vec<Option<Descriptor<D>>> = vec![None; points.len() * s];
        for part in order.chunks(chunk) {
            let n = part.len();
            let queries: Vec<GpuQuery> = part
                .iter()
                .map(|&r| {
                    let p = embed(&positions[points[r as usize]]);
                    let parts: [(f32, f32); 3] =
                        std::array::from_fn(|k| split(p[k] - cloud.centre[k]));
                    GpuQuery {
                        hi: std::array::from_fn(|k| parts[k].0),
                        lo: std::array::from_fn(|k| parts[k].1),
                        ..Default::default()
                    }
                })
                .collect();
            let params = GpuParams {
                n_queries: n as u32,
                n_scales: s as u32,
                dim: D as u32,
                n_slots: n_slots as u32,
                merged_base: cloud.merged_base,
                _pad0: 0,
                _pad1: 0,
                _pad2: 0,
                scales: *table,
                slots,
            };
            gpu.queue.write_buffer(&params_buf, 0, bytemuck::bytes_of(&params));
            gpu.queue.write_buffer(&queries_buf, 0, bytemuck::cast_slice(&queries));
            let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gls chunk"),
            });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("gls"),
                    timestamp_writes: None,
                });
                self.moments.dispatch(&mut pass, &moments_bg, (n * n_slots) as u64, max_dim);
                self.fit.dispatch(&mut pass, &fit_bg, (n * s) as u64, max_dim);
            }
            let bytes = (n * s * std::mem::size_of::<GpuDescriptor>()) as u64;
            encoder.copy_buffer_to_buffer(&out_buf, 0, &staging, 0, bytes);
            gpu.queue.submit([encoder.finish()]);
            let out: Vec<GpuDescriptor> = read_back(gpu, &staging, n * s).await?;
            if out.iter().any(|d| d.status == STATUS_TRUNCATED) {
                return Ok(None);
            }
            for (j, &r) in part.iter().enumerate() {
                for k in 0..s {
                    rows[r as usize * s + k] = Some(to_descriptor(&out[j * s + k], scales[k]));
                }
            }
        }
        Ok(Some(rows.into_iter().map(|r| r.expect("every row written")).collect()))
    }

    /// [`Evaluator::evaluate_points`], blocking (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn evaluate_points_blocking<const D: usize>(
        &self,
        gpu: &Gpu,
        cloud: &GpuCloud,
        positions: &[Vector<D>],
        points: &[usize],
        scales: &[Real],
        plan: &[ScalePlan],
    ) -> Result<Vec<Descriptor<D>>, GpuError> {
        pollster::block_on(self.evaluate_points(gpu, cloud, positions, points, scales, plan))
    }
}

/// A GPU row as the CPU's descriptor (f64; NaN and `Undefined` where the GPU said undefined or
/// produced a non-finite value).
pub fn to_descriptor<const D: usize>(g: &GpuDescriptor, t: Real) -> Descriptor<D> {
    let count = g.count.max(0.0).round() as usize;
    let status = FitStatus::from_code(g.status).unwrap_or(FitStatus::Undefined);
    if status == FitStatus::Undefined {
        return Descriptor::undefined(t, count);
    }
    let d = Descriptor {
        t,
        tau: g.tau as Real,
        eta: std::array::from_fn(|k| g.eta[k] as Real),
        kappa: g.kappa as Real,
        phi: g.phi as Real,
        dtau: g.dtau as Real,
        deta: std::array::from_fn(|k| g.deta[k] as Real),
        dkappa: g.dkappa as Real,
        v: g.v as Real,
        n_neighbors: count,
        status,
    };
    d.finite_or_undefined()
}
