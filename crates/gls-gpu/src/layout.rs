//! The buffer structs shared with `shaders/*.wgsl`, `#[repr(C)]` + [`Pod`], byte for byte the
//! WGSL structs of the same name. WGSL's `vec3<f32>` has 16-byte alignment and 12-byte size,
//! so every `vec3` here is a `[f32; 3]` followed by a 4-byte scalar that fills its last lane;
//! padding that carries nothing is named `_pad*` and written as zero. The sizes are checked at
//! compile time and against naga's layout of the shaders in `tests/shaders.rs`.

use bytemuck::{Pod, Zeroable};
use gls_core::fit::FitStatus;

/// Scales per dispatch: the length of the uniform `Params::scales` table.
pub const MAX_SCALES: usize = 64;

/// Work slots per dispatch (a scale's walk split in parts): the length of `Params::slots`.
pub const MAX_SLOTS: usize = 256;

/// The kernels flag a row fed by a walk of at least this many loop iterations
/// (`ITERATION_CAP` in gls_fit.wgsl): Mesa's lavapipe stops an invocation after 65535.
pub const ITERATION_CAP: u64 = 60000;

/// Depth limit of the kernels' traversal stack (`STACK` in gls_moments.wgsl): a kd-tree
/// deeper than `STACK − 1` is refused by the host.
pub const STACK: usize = 32;

/// Fit status codes written by gls_fit.wgsl (`STATUS_*` in gls_common.wgsl): gls-core's one
/// encoding, [`FitStatus::code`].
pub const STATUS_STABLE: u32 = FitStatus::Stable.code();
pub const STATUS_UNSTABLE: u32 = FitStatus::Unstable.code();
pub const STATUS_UNDEFINED: u32 = FitStatus::Undefined.code();
/// A walk feeding the row reached [`ITERATION_CAP`]: the host splits the walks further and reruns.
pub const STATUS_TRUNCATED: u32 = 3;

/// One scale of the dispatch. 32 bytes: 6 used words, 2 words of padding (the uniform
/// array stride must be a multiple of 16).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuScale {
    /// t (f32).
    pub t: f32,
    /// t² rounded once to f32: the ball test is `d² < t2`.
    pub t2: f32,
    /// Inner radius² of the scale's bin: t_{k−1}² inside a segment, 0 at its first scale.
    pub r_in2: f32,
    /// First scale of the segment (consecutive scales on one level).
    pub segment_start: u32,
    /// The scale's work slots: `slots[slot_begin .. slot_begin + slot_count]`.
    pub slot_begin: u32,
    pub slot_count: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// The uniform of both kernels: 32 bytes of counts (5 used, 3 padding words), the scale table,
/// the work-slot table (`[scale, subtree root node, 0, 0]`; a vec4 each for the 16-byte uniform
/// stride, the last two words padding). Size 32 + 64 × 32 + 256 × 16 = 6176 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuParams {
    /// Evaluation points in this chunk.
    pub n_queries: u32,
    pub n_scales: u32,
    /// 2 or 3: the dimension of the status thresholds (a 2D set is embedded with z = 0).
    pub dim: u32,
    pub n_slots: u32,
    /// First sample slot of the merged levels: a merged sample's [`GpuSecond`] is
    /// `second[slot − merged_base]`.
    pub merged_base: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    pub scales: [GpuScale; MAX_SCALES],
    pub slots: [[u32; 4]; MAX_SLOTS],
}

/// A kd-tree node (all levels in one buffer). 48 bytes: `start` fills the last lane of `lo`,
/// `end` that of `hi`; the last two words are padding to a 16-byte stride.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuNode {
    /// Box corner, relative to the cloud centre, rounded down to f32.
    pub lo: [f32; 3],
    /// First sample slot (absolute).
    pub start: u32,
    /// Box corner, relative to the cloud centre, rounded up to f32.
    pub hi: [f32; 3],
    /// One past the last sample slot.
    pub end: u32,
    /// Children (absolute node indices); `left == 0` marks a leaf.
    pub left: u32,
    pub right: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// A pyramid sample (a point on level 0). 48 bytes, no padding: the scalars fill the vec3 lanes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSample {
    /// Position relative to the cloud centre: `hi = f32(q)`, `lo = f32(q − hi)`.
    pub hi: [f32; 3],
    /// Merged point count N.
    pub weight: f32,
    pub lo: [f32; 3],
    /// N · mean |q_i − c|² (0 on level 0).
    pub a: f32,
    /// Mean normal (not renormalised).
    pub normal: [f32; 3],
    /// N · mean (q_i − c)·n_i (0 on level 0).
    pub nqn: f32,
}

/// The second-order terms of a merged sample (weight N > 1). 64 bytes, one padding word:
/// `c0 = N·(C_xx, C_xy, C_xz, C_yy)`, `c1 = (N·C_yz, N·C_zz, N·K_xx, N·K_xy)`,
/// `k1 = N·(K_xz, K_yx, K_yy, K_yz)`, `k2 = (N·K_zx, N·K_zy, N·K_zz, 0)`, with C the covariance of
/// the merged positions and `K[r][c] = mean δ_r ν_c` their cross-covariance with the normals.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuSecond {
    pub c0: [f32; 4],
    pub c1: [f32; 4],
    pub k1: [f32; 4],
    pub k2: [f32; 4],
}

/// An evaluation point, split like [`GpuSample`]. 32 bytes: one padding word after each vec3.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuQuery {
    pub hi: [f32; 3],
    pub _pad0: f32,
    pub lo: [f32; 3],
    pub _pad1: f32,
}

/// The moments of one (query, scale) bin. 144 bytes: nine vec4, the 4th lane of each is padding
/// (written 0). `a[j] = (Σ s^j N, Σ s^j N (d² + spread), Σ s^j N (x·m + qn))`, `x[j] = Σ s^j N x`,
/// `n[j] = Σ s^j N m`; `a[0][3]` is the walk's loop iteration count (an upper bound).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuBin {
    pub a: [[f32; 4]; 3],
    pub x: [[f32; 4]; 3],
    pub n: [[f32; 4]; 3],
}

/// One output row. 64 bytes: `tau` fills the last lane of `eta`, `dtau` that of `deta`; two
/// padding words at the end.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuDescriptor {
    pub eta: [f32; 3],
    pub tau: f32,
    pub deta: [f32; 3],
    pub dtau: f32,
    pub kappa: f32,
    pub dkappa: f32,
    pub phi: f32,
    pub v: f32,
    /// Summed weight of the neighbours (the neighbour count on level 0).
    pub count: f32,
    /// [`STATUS_UNDEFINED`], [`STATUS_UNSTABLE`] or [`STATUS_STABLE`].
    pub status: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

const _: () = {
    assert!(std::mem::size_of::<GpuScale>() == 32);
    assert!(std::mem::size_of::<GpuParams>() == 32 + 32 * MAX_SCALES + 16 * MAX_SLOTS);
    assert!(std::mem::size_of::<GpuSecond>() == 64);
    assert!(std::mem::size_of::<GpuNode>() == 48);
    assert!(std::mem::size_of::<GpuSample>() == 48);
    assert!(std::mem::size_of::<GpuQuery>() == 32);
    assert!(std::mem::size_of::<GpuBin>() == 144);
    assert!(std::mem::size_of::<GpuDescriptor>() == 64);
};

/// `(name, size in bytes)` of every buffer struct, for the layout test against naga.
pub const STRUCT_SIZES: [(&str, usize); 8] = [
    ("Second", std::mem::size_of::<GpuSecond>()),
    ("Scale", std::mem::size_of::<GpuScale>()),
    ("Params", std::mem::size_of::<GpuParams>()),
    ("Node", std::mem::size_of::<GpuNode>()),
    ("Sample", std::mem::size_of::<GpuSample>()),
    ("Query", std::mem::size_of::<GpuQuery>()),
    ("Bin", std::mem::size_of::<GpuBin>()),
    ("Descriptor", std::mem::size_of::<GpuDescriptor>()),
];
