// gls_common.wgsl: the declarations every GLS kernel shares. Not a kernel: the host
// (crates/gls-gpu/src/kernels.rs) prepends this file to gls_moments.wgsl and gls_fit.wgsl
// (WGSL has no include), so the two kernels cannot disagree on these layouts.
//
// Purpose. The per-dispatch parameters (Params, with the per-scale table Scale and the work
// slots), the per-(query, work slot) bin of moments that gls_moments.wgsl writes and
// gls_fit.wgsl reads (Bin), their size limits, and the workgroup-size override.
// Bindings: none here; each kernel declares its own (its opening comment lists them). The host
// structs are in crates/gls-gpu/src/layout.rs (GpuParams, GpuScale, GpuBin), byte for byte.
// Workgroup size: the override WG (default 64) that both kernels use for x; the host lowers it
// to the adapter's max_compute_invocations_per_workgroup.

override WG: u32 = 64u;

// Fit status codes of a row: gls-core's FitStatus::code (0 stable, 1 unstable, 2 undefined,
// the wasm rows' encoding), and 3 for a row fed by a walk that reached ITERATION_CAP (the host
// splits the walks and reruns). crates/gls-gpu/tests/shaders.rs holds them to the Rust values.
const STATUS_STABLE: u32 = 0u;
const STATUS_UNSTABLE: u32 = 1u;
const STATUS_UNDEFINED: u32 = 2u;
const STATUS_TRUNCATED: u32 = 3u;

const MAX_SCALES: u32 = 64u;
const MAX_SLOTS: u32 = 256u;

struct Scale {
    t: f32,
    t2: f32,
    r_in2: f32,
    segment_start: u32,
    slot_begin: u32,
    slot_count: u32,
    _pad0: u32,
    _pad1: u32,
}

// A work slot: (scale k, root node of the subtree this part walks, 0, 0).
struct Params {
    n_queries: u32,
    n_scales: u32,
    dim: u32,
    n_slots: u32,
    // First sample slot of the merged levels (level 1 on): second[slot - merged_base].
    merged_base: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    scales: array<Scale, MAX_SCALES>,
    slots: array<vec4<u32>, MAX_SLOTS>,
}

// a[j] = (sum s^j N, sum s^j N (d^2 + spread), sum s^j N (x.m + qn), 0); x[j], n[j] = (sum, 0);
// a[0].w = the walk's loop iterations.
struct Bin {
    a: array<vec4<f32>, 3>,
    x: array<vec4<f32>, 3>,
    n: array<vec4<f32>, 3>,
}
