// gls_fit.wgsl: the GLS descriptor and its exact scale derivatives from the per-bin moments of
// gls_moments.wgsl, one invocation per (evaluation point, scale). CPU twin: gls_core::lod
// (Moments::sums, the same combination with s from the segment's top) followed by
// gls_core::fit::descriptor; in exact mode gls_core::multiscale.
//
// Purpose. Invocation (query i, scale k) adds the bins b of k's segment up to k (each bin the
// sum of its work slots' parts) into the
// weighted sums W, Sx, Sn, Sxn, Sxx at scale t = t_k, each with its t-derivative (dual numbers
// v + d eps held in vec2 / pairs of vec3). With Delta = t^2 - t_b^2 the kernel is
// w = (Delta + s)^2 / t^4 and dw/dt = 4 (t_b^2 - s)(Delta + s) / t^5, so each bin adds
// polynomials in Delta of its moments with positive weights (no 1 - 2 + 1 cancellation).
// Then the oriented sphere fit (GLS.md "Fit at one (p, t)"):
//   u_q = 1/2 (Sxn - Sx.Sn/W) / (Sxx - |Sx|^2/W),  u_l = (Sn - 2 u_q Sx)/W,
//   u_c = -(u_l.Sx + u_q Sxx)/W,  P = |u_l|^2 - 4 u_c u_q,
//   tau = u_c/sqrt(P), eta = u_l/|u_l|, kappa = 2 u_q/sqrt(P), phi = P,
//   v = (dtau/dt)^2 + (t |deta/dt|)^2 + (t^2 dkappa/dt)^2,
// all in f32 in the local frame of the query. Status (Ponca's rule, as gls_core::fit):
// undefined (0) when the count N < dim, W <= 0, P <= 0 or the plane fallback has no gradient;
// unstable (1) when N < 2 dim; stable (2) otherwise; truncated (3) when a walk feeding the row
// reached ITERATION_CAP loop iterations (lavapipe stops it at 65535: the host reports an error).
// Undefined and truncated rows hold zeros (the host turns them into NaN; WGSL has no portable NaN).
//
// Bindings (group 0; host structs in crates/gls-gpu/src/layout.rs):
//   0  uniform               params: Params            gls_common.wgsl (shared with gls_moments)
//   1  storage, read         bins:   array<Bin>        slot-major: bins[slot * n_queries + i]
//   2  storage, read_write   out:    array<Descriptor> point-major: out[i * n_scales + k]
// Workgroup size: WG invocations along x (pipeline-overridable, default 64, lowered by the host
// to the adapter's limit). Dispatch: ceil(n_queries * n_scales / WG) workgroups, along x then y.
// Params, Scale, Bin, MAX_SCALES, MAX_SLOTS and the WG override are in gls_common.wgsl, which the
// host prepends to this file.

// Plane fallback when |Sxx - |Sx|^2/W| < PLANE_EPS * max(Sxx, |Sx|^2/W) (f64 CPU: 1e-12).
const PLANE_EPS: f32 = 1e-6;
// A walk with this many loop iterations may have been stopped by the driver (lavapipe: 65535).
const ITERATION_CAP: f32 = 60000.0;

struct Descriptor {
    eta: vec3<f32>,
    tau: f32,
    deta: vec3<f32>,
    dtau: f32,
    kappa: f32,
    dkappa: f32,
    phi: f32,
    v: f32,
    count: f32,
    status: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> bins: array<Bin>;
@group(0) @binding(2) var<storage, read_write> out: array<Descriptor>;

// Dual numbers (value, derivative).
fn dmul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(a.x * b.x, a.y * b.x + a.x * b.y);
}

fn ddiv(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let q = a.x / b.x;
    return vec2<f32>(q, (a.y - q * b.y) / b.x);
}

fn dsqrt(a: vec2<f32>) -> vec2<f32> {
    let s = sqrt(a.x);
    return vec2<f32>(s, a.y / (2.0 * s));
}

// Dot product of two dual 3-vectors given as (values, derivatives).
fn ddot(av: vec3<f32>, ad: vec3<f32>, bv: vec3<f32>, bd: vec3<f32>) -> vec2<f32> {
    return vec2<f32>(dot(av, bv), dot(ad, bv) + dot(av, bd));
}

fn undefined_row(count: f32) -> Descriptor {
    var d: Descriptor;
    d.eta = vec3<f32>(0.0);
    d.tau = 0.0;
    d.deta = vec3<f32>(0.0);
    d.dtau = 0.0;
    d.kappa = 0.0;
    d.dkappa = 0.0;
    d.phi = 0.0;
    d.v = 0.0;
    d.count = count;
    d.status = STATUS_UNDEFINED;
    d._pad0 = 0u;
    d._pad1 = 0u;
    return d;
}

@compute @workgroup_size(WG)
fn fit(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let g = gid.x + gid.y * groups.x * WG;
    let n = params.n_queries;
    let ns = params.n_scales;
    if (g >= n * ns) {
        return;
    }
    let k = g / n;
    let i = g - k * n;
    let t = params.scales[k].t;
    let t2 = t * t;
    let inv_t4 = 1.0 / (t2 * t2);
    let c = 4.0 * inv_t4 / t;

    var w = vec2<f32>(0.0);
    var sxx = vec2<f32>(0.0);
    var sxn = vec2<f32>(0.0);
    var sx_v = vec3<f32>(0.0);
    var sx_d = vec3<f32>(0.0);
    var sn_v = vec3<f32>(0.0);
    var sn_d = vec3<f32>(0.0);
    var count = 0.0;
    var most = 0.0;
    for (var b = params.scales[k].segment_start; b <= k; b = b + 1u) {
        let first = params.scales[b].slot_begin;
        for (var part = first; part < first + params.scales[b].slot_count; part = part + 1u) {
            let m = bins[part * n + i];
            count = count + m.a[0].x;
            most = max(most, m.a[0].w);
            let tb2 = params.scales[b].t2;
            let delta = max(t2 - tb2, 0.0);
            let cw = vec3<f32>(delta * delta * inv_t4, 2.0 * delta * inv_t4, inv_t4);
            let cd = vec3<f32>(c * tb2 * delta, c * (tb2 - delta), -c);
            let a = cw.x * m.a[0].xyz + cw.y * m.a[1].xyz + cw.z * m.a[2].xyz;
            let ad = cd.x * m.a[0].xyz + cd.y * m.a[1].xyz + cd.z * m.a[2].xyz;
            w = w + vec2<f32>(a.x, ad.x);
            sxx = sxx + vec2<f32>(a.y, ad.y);
            sxn = sxn + vec2<f32>(a.z, ad.z);
            sx_v = sx_v + cw.x * m.x[0].xyz + cw.y * m.x[1].xyz + cw.z * m.x[2].xyz;
            sx_d = sx_d + cd.x * m.x[0].xyz + cd.y * m.x[1].xyz + cd.z * m.x[2].xyz;
            sn_v = sn_v + cw.x * m.n[0].xyz + cw.y * m.n[1].xyz + cw.z * m.n[2].xyz;
            sn_d = sn_d + cd.x * m.n[0].xyz + cd.y * m.n[1].xyz + cd.z * m.n[2].xyz;
        }
    }
    count = round(count);
    let o = i * ns + k;
    if (most >= ITERATION_CAP) {
        var d = undefined_row(count);
        d.status = STATUS_TRUNCATED;
        out[o] = d;
        return;
    }
    let dim = f32(params.dim);
    if (count < dim || !(w.x > 0.0)) {
        out[o] = undefined_row(count);
        return;
    }
    var status = STATUS_STABLE;
    if (count < 2.0 * dim) {
        status = STATUS_UNSTABLE;
    }

    // Oriented sphere fit on dual numbers.
    let inv_w = ddiv(vec2<f32>(1.0, 0.0), w);
    let sx_sn = ddot(sx_v, sx_d, sn_v, sn_d);
    let sx_sx = ddot(sx_v, sx_d, sx_v, sx_d);
    let num = sxn - dmul(sx_sn, inv_w);
    let den1 = dmul(sx_sx, inv_w);
    let den = sxx - den1;
    var uq = vec2<f32>(0.0);
    if (abs(den.x) >= PLANE_EPS * max(sxx.x, den1.x)) {
        uq = ddiv(num, den) * 0.5;
    }
    // u_l = (Sn - 2 u_q Sx) / W, per component.
    let ul_v = (sn_v - 2.0 * uq.x * sx_v) * inv_w.x;
    let ul_dn = sn_d - 2.0 * (uq.y * sx_v + uq.x * sx_d);
    let ul_d = ul_dn * inv_w.x + (sn_v - 2.0 * uq.x * sx_v) * inv_w.y;
    let ul_ul = ddot(ul_v, ul_d, ul_v, ul_d);
    if (ul_ul.x == 0.0 && uq.x == 0.0) {
        out[o] = undefined_row(count);
        return;
    }
    let ul_sx = ddot(ul_v, ul_d, sx_v, sx_d);
    let uc = -dmul(ul_sx + dmul(uq, sxx), inv_w);
    let pratt = ul_ul - 4.0 * dmul(uc, uq);
    if (!(pratt.x > 0.0) || !(ul_ul.x > 0.0)) {
        out[o] = undefined_row(count);
        return;
    }
    let sqrt_p = dsqrt(pratt);
    let tau = ddiv(uc, sqrt_p);
    let kappa = ddiv(2.0 * uq, sqrt_p);
    // eta = u_l / |u_l| and its derivative (u_l' |u_l| - u_l |u_l|') / |u_l|^2.
    let ul_norm = dsqrt(ul_ul);
    let eta = ul_v / ul_norm.x;
    let deta = (ul_d - eta * ul_norm.y) / ul_norm.x;
    let v = tau.y * tau.y + t2 * dot(deta, deta) + (t2 * kappa.y) * (t2 * kappa.y);

    var d: Descriptor;
    d.eta = eta;
    d.tau = tau.x;
    d.deta = deta;
    d.dtau = tau.y;
    d.kappa = kappa.x;
    d.dkappa = kappa.y;
    d.phi = pratt.x;
    d.v = v;
    d.count = count;
    d.status = status;
    d._pad0 = 0u;
    d._pad1 = 0u;
    out[o] = d;
}
