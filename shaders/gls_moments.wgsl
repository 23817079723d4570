// gls_moments.wgsl: per-bin moments of the GLS neighbourhood sums, one invocation per
// (evaluation point, work slot). CPU twin: gls_core::lod (Pyramid::fill_sums and
// LevelBlocks::accumulate_leaf, which take s from the segment's top scale instead of per bin);
// exact mode is the plan with every scale on level 0, the pyramid's point set itself.
//
// Purpose. A work slot is (scale k, subtree): the host splits the kd-tree of scale k's pyramid
// level into parts (subtrees) when one walk could exceed its iteration budget (Mesa's lavapipe
// stops any invocation after 65535 loop iterations in all: gallivm's loop limiter). This
// kernel counts its iterations (an upper bound) so that gls_fit.wgsl flags a row fed by a
// walk that reached the cap. Invocation (query i, slot) walks its subtree (flat buffers: nodes
// with a box, a contiguous range of sample slots and child links) and, over the samples with
// r_in(k) <= d < t_k, accumulates for j = 0, 1, 2 and s = t_k^2 - d^2
//     a_j = sum s^j N (1, d^2 + spread, x.m + qn),   x_j = sum s^j N x,   n_j = sum s^j N m
// where N is the sample's weight (its merged point count, 1 on level 0), m its mean normal and
// x its position in the local frame centred at the query. A merged sample (N > 1) stands for
// its points' sums expanded to second order about its centroid (the formulas in the doc of
// LevelBlocks::accumulate_leaf, with s taken per bin here). r_in(k) = t_{k-1} inside a segment
// of scales on the same level, 0 at a segment's first scale. gls_fit.wgsl adds the parts and
// the bins. The 4th lane of a_0 carries the walk's loop iteration count.
// The local frame keeps f32 accurate: every position is stored as two f32 (hi + lo, relative
// to the cloud's centre) and x = (q.hi - p.hi) + (q.lo - p.lo), whose first difference is
// exact for nearby points, so x carries f32 precision relative to |x| (not to the cloud size).
//
// Bindings (group 0; host structs in crates/gls-gpu/src/layout.rs):
//   0  uniform               params:  Params         counts, the per-scale and per-slot tables
//   1  storage, read         nodes:   array<Node>    every level, absolute child/slot indices
//   2  storage, read         samples: array<Sample>  every level, in kd-tree slot order
//   3  storage, read         queries: array<Query>   evaluation points of this chunk
//   4  storage, read_write   bins:    array<Bin>     slot-major: bins[slot * n_queries + i]
//   5  storage, read         second:  array<Second>  merged samples' covariances (read when N > 1)
// Workgroup size: WG invocations along x (pipeline-overridable, default 64; the host lowers it
// to the adapter's max_compute_invocations_per_workgroup). Dispatch: ceil(n_queries * n_slots
// / WG) workgroups, laid out along x then y when x would pass max_compute_workgroups_per_dimension.
// Invocations are slot-major, so the lanes of one SIMD group walk the same subtree at the same
// radius for neighbouring queries (coherent traversal).
// Params, Scale, Bin, MAX_SCALES, MAX_SLOTS and the WG override are in gls_common.wgsl, which the
// host prepends to this file.

const STACK: u32 = 32u;
// Relative margin of the box culling tests (the sample test itself is exact in f32).
const MARGIN: f32 = 1.0001;

struct Node {
    lo: vec3<f32>,
    start: u32,
    hi: vec3<f32>,
    end: u32,
    left: u32,
    right: u32,
    _pad0: u32,
    _pad1: u32,
}

// N = weight, a = N mean|delta|^2, nqn = N mean(delta.n) (both 0 on level 0).
struct Sample {
    hi: vec3<f32>,
    weight: f32,
    lo: vec3<f32>,
    a: f32,
    normal: vec3<f32>,
    nqn: f32,
}

// Second-order terms of a merged sample (N = weight > 1): c = N Cov(delta) (xx xy xz yy yz zz),
// k = N Cov(delta, nu) row-major (k[r][c] = N mean delta_r nu_c); the last lane is padding.
struct Second {
    c0: vec4<f32>,
    c1: vec4<f32>,
    k1: vec4<f32>,
    k2: vec4<f32>,
}

struct Query {
    hi: vec3<f32>,
    _pad0: f32,
    lo: vec3<f32>,
    _pad1: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> nodes: array<Node>;
@group(0) @binding(2) var<storage, read> samples: array<Sample>;
@group(0) @binding(3) var<storage, read> queries: array<Query>;
@group(0) @binding(4) var<storage, read_write> bins: array<Bin>;
@group(0) @binding(5) var<storage, read> second: array<Second>;

@compute @workgroup_size(WG)
fn moments(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let g = gid.x + gid.y * groups.x * WG;
    let n = params.n_queries;
    if (g >= n * params.n_slots) {
        return;
    }
    let slot = g / n;
    let i = g - slot * n;
    let k = params.slots[slot].x;
    let sc = params.scales[k];
    let p_hi = queries[i].hi;
    let p_lo = queries[i].lo;
    let r2 = sc.t2;
    let rin2 = sc.r_in2;

    var a0 = vec3<f32>(0.0);
    var a1 = vec3<f32>(0.0);
    var a2 = vec3<f32>(0.0);
    var x0 = vec3<f32>(0.0);
    var x1 = vec3<f32>(0.0);
    var x2 = vec3<f32>(0.0);
    var n0 = vec3<f32>(0.0);
    var n1 = vec3<f32>(0.0);
    var n2 = vec3<f32>(0.0);

    var iterations = 0u;
    var stack: array<u32, STACK>;
    stack[0] = params.slots[slot].y;
    var top = 1u;
    loop {
        if (top == 0u) {
            break;
        }
        iterations = iterations + 1u;
        top = top - 1u;
        let node = nodes[stack[top]];
        // The box in the local frame.
        let lo = (node.lo - p_hi) - p_lo;
        let hi = (node.hi - p_hi) - p_lo;
        let dmin = max(max(lo, -hi), vec3<f32>(0.0));
        if (dot(dmin, dmin) >= r2 * MARGIN) {
            continue;
        }
        let dmax = max(abs(lo), abs(hi));
        if (dot(dmax, dmax) * MARGIN < rin2) {
            continue;
        }
        if (node.left == 0u) {
            iterations = iterations + (node.end - node.start) + 1u;
            for (var s = node.start; s < node.end; s = s + 1u) {
                let q = samples[s];
                let x = (q.hi - p_hi) + (q.lo - p_lo);
                let d2 = dot(x, x);
                if (d2 < r2 && d2 >= rin2) {
                    let sv = r2 - d2;
                    let w0 = q.weight;
                    let m = q.normal;
                    if (w0 > 1.0) {
                        let e = second[s - params.merged_base];
                        // C x and K^T x with C symmetric, K row-major.
                        let cx = vec3<f32>(dot(vec3<f32>(e.c0.x, e.c0.y, e.c0.z), x), dot(vec3<f32>(e.c0.y, e.c0.w, e.c1.x), x), dot(vec3<f32>(e.c0.z, e.c1.x, e.c1.y), x));
                        let kx = vec3<f32>(dot(vec3<f32>(e.c1.z, e.k1.y, e.k2.x), x), dot(vec3<f32>(e.c1.w, e.k1.z, e.k2.y), x), dot(vec3<f32>(e.k1.x, e.k1.w, e.k2.z), x));
                        let big_a = q.a;
                        let b = 4.0 * dot(x, cx);
                        let xm = dot(x, m);
                        let xn0 = w0 * xm + q.nqn;
                        let e1 = big_a * xm + 2.0 * (dot(x, kx) + dot(m, cx));
                        let c1 = w0 * sv - big_a;
                        let c2 = sv * (c1 - big_a) + b;
                        let sa = sv * big_a;
                        a0 = a0 + vec3<f32>(w0, w0 * d2 + big_a, xn0);
                        a1 = a1 + vec3<f32>(c1, d2 * c1 + sa - b, sv * xn0 - e1);
                        a2 = a2 + vec3<f32>(c2, d2 * c2 + sv * (sa - 2.0 * b), sv * (sv * xn0 - 2.0 * e1) + b * xm);
                        x0 = x0 + w0 * x;
                        x1 = x1 + c1 * x - 2.0 * cx;
                        x2 = x2 + c2 * x - (4.0 * sv) * cx;
                        n0 = n0 + w0 * m;
                        n1 = n1 + c1 * m - 2.0 * kx;
                        n2 = n2 + c2 * m - (4.0 * sv) * kx;
                    } else {
                        let w1 = w0 * sv;
                        let w2 = w1 * sv;
                        let f = vec3<f32>(w0, w0 * d2 + q.a, w0 * dot(x, m) + q.nqn);
                        a0 = a0 + f;
                        a1 = a1 + sv * f;
                        a2 = a2 + (sv * sv) * f;
                        x0 = x0 + w0 * x;
                        x1 = x1 + w1 * x;
                        x2 = x2 + w2 * x;
                        n0 = n0 + w0 * m;
                        n1 = n1 + w1 * m;
                        n2 = n2 + w2 * m;
                    }
                }
            }
        } else if (top + 2u <= STACK) {
            stack[top] = node.right;
            stack[top + 1u] = node.left;
            top = top + 2u;
        }
    }

    var b: Bin;
    b.a[0] = vec4<f32>(a0, f32(iterations));
    b.a[1] = vec4<f32>(a1, 0.0);
    b.a[2] = vec4<f32>(a2, 0.0);
    b.x[0] = vec4<f32>(x0, 0.0);
    b.x[1] = vec4<f32>(x1, 0.0);
    b.x[2] = vec4<f32>(x2, 0.0);
    b.n[0] = vec4<f32>(n0, 0.0);
    b.n[1] = vec4<f32>(n1, 0.0);
    b.n[2] = vec4<f32>(n2, 0.0);
    bins[g] = b;
}
