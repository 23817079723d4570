//! The built-in reassembly scene: a statue-like bust on a plinth (a signed-distance model
//! generated here, deterministic, nothing downloaded), broken into [`FRAGMENTS`] fragments
//! along rough fracture surfaces, with eroded (rounded, chipped) edges and weathered faces,
//! each fragment sampled as points with normals in its own file frame, scattered on the
//! ground, with its reference (assembled) pose kept.
//!
//! How it is made:
//! - the statue: smooth union of a rounded plinth, a draped torso, shoulders, neck, head (nose,
//!   brow, chin, eye sockets, ears, hair bun); its surface is pitted by a low-amplitude noise
//!   (weathering);
//! - the break: a Voronoi partition of a domain-warped space, `label(x) = argmin_i
//!   |x + N(x) − s_i|`, with `N` a sum of random Fourier modes (two octaves: the large waves
//!   and a rough fine one), seeds spread through the solid by farthest-point choice;
//! - fragment `i` is the solid `F_i(x) = smax(statue(x), cell_i(x)) ≤ 0` where `cell_i` is the
//!   signed distance to the cell in warped space; the smooth max rounds the fracture edges
//!   (erosion), each fracture face gets its own small noise so that matching faces no longer
//!   coincide exactly, and a few spherical chips are bitten out of each fragment's rim;
//! - sampling: uniform points in the grid cells that straddle `F_i = 0`, kept inside a thin
//!   shell `|F_i| / |∇F_i| < h` (so the density is uniform per area), projected onto the
//!   surface by Newton steps; normals are `∇F_i / |∇F_i|` (pointing out of the material).

use super::SplitMix64;
use gls_core::linalg::{add, distance_squared, dot, norm, normalized, scale, sub, V3};
use pharos_registration::rigid::Rigid;

/// Number of fragments.
pub const FRAGMENTS: usize = 6;
/// Default points per fragment.
pub const DEFAULT_POINTS_PER_FRAGMENT: usize = 60_000;
const SEED: u64 = 0x5EED_0F57_A70E;

/// One fragment: points and normals in its file frame, and two poses mapping file
/// coordinates to the world.
#[derive(Clone, Debug)]
pub struct SceneFragment {
    pub id: String,
    pub positions: Vec<V3>,
    pub normals: Vec<V3>,
    /// Where the fragment lies in the scene at the start (scattered on the ground).
    pub pose: Rigid,
    /// Where it belongs in the assembled statue.
    pub reference_pose: Rigid,
}

#[derive(Clone, Debug)]
pub struct ReassemblyScene {
    pub fragments: Vec<SceneFragment>,
}

// ---------------------------------------------------------------------------------------
// signed-distance primitives

fn sd_capsule(p: &V3, a: &V3, b: &V3, r: f64) -> f64 {
    let pa = sub(p, a);
    let ba = sub(b, a);
    let h = (dot(&pa, &ba) / dot(&ba, &ba)).clamp(0.0, 1.0);
    norm(&sub(&pa, &scale(&ba, h))) - r
}

fn sd_ellipsoid(p: &V3, c: &V3, r: &V3) -> f64 {
    let q = sub(p, c);
    let k0 = norm(&[q[0] / r[0], q[1] / r[1], q[2] / r[2]]);
    let k1 = norm(&[q[0] / (r[0] * r[0]), q[1] / (r[1] * r[1]), q[2] / (r[2] * r[2])]);
    if k1 == 0.0 {
        return -r[0].min(r[1]).min(r[2]);
    }
    k0 * (k0 - 1.0) / k1
}

fn sd_round_box(p: &V3, c: &V3, half: &V3, round: f64) -> f64 {
    let q = [
        (p[0] - c[0]).abs() - half[0] + round,
        (p[1] - c[1]).abs() - half[1] + round,
        (p[2] - c[2]).abs() - half[2] + round,
    ];
    let outside = norm(&[q[0].max(0.0), q[1].max(0.0), q[2].max(0.0)]);
    outside + q[0].max(q[1]).max(q[2]).min(0.0) - round
}

fn smin(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

fn smax(a: f64, b: f64, k: f64) -> f64 {
    -smin(-a, -b, k)
}

/// A sum of random Fourier modes, 3 components (a vector noise) or used as a scalar.
#[derive(Clone, Debug)]
struct Fourier {
    /// (wave vector, phase, amplitude per component)
    modes: Vec<(V3, f64, V3)>,
}

impl Fourier {
    fn new(rng: &mut SplitMix64, count: usize, wavelength: (f64, f64), amplitude: f64) -> Fourier {
        let mut modes = Vec::with_capacity(count);
        let norm_amp = amplitude * (2.0 / count as f64).sqrt();
        for _ in 0..count {
            let dir = random_unit(rng);
            let wl = wavelength.0 + (wavelength.1 - wavelength.0) * rng.next_f64();
            let k = scale(&dir, 2.0 * std::f64::consts::PI / wl);
            let ph = rng.next_f64() * 2.0 * std::f64::consts::PI;
            let a = [gauss(rng) * norm_amp, gauss(rng) * norm_amp, gauss(rng) * norm_amp];
            modes.push((k, ph, a));
        }
        Fourier { modes }
    }

    #[inline]
    fn vector(&self, p: &V3) -> V3 {
        let mut v = [0.0; 3];
        for (k, ph, a) in &self.modes {
            let s = (dot(k, p) + ph).sin();
            v = add(&v, &scale(a, s));
        }
        v
    }

    #[inline]
    fn scalar(&self, p: &V3) -> f64 {
        self.modes.iter().map(|(k, ph, a)| a[0] * (dot(k, p) + ph).sin()).sum()
    }
}

fn gauss(rng: &mut SplitMix64) -> f64 {
    let u = rng.next_f64().max(1e-300);
    let v = rng.next_f64();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

fn random_unit(rng: &mut SplitMix64) -> V3 {
    loop {
        let v = [gauss(rng), gauss(rng), gauss(rng)];
        if let Some(u) = normalized(&v) {
            return u;
        }
    }
}

fn random_rotation(rng: &mut SplitMix64) -> Rigid {
    // uniform: a random unit quaternion
    loop {
        let q = [gauss(rng), gauss(rng), gauss(rng), gauss(rng)];
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if n > 1e-9 {
            return Rigid::from_quaternion(q, [0.0; 3]);
        }
    }
}

// ---------------------------------------------------------------------------------------
// the statue and its break

struct Model {
    weather: Fourier,
    warp: Fourier,
    rough: Fourier,
    seeds: Vec<V3>,
    /// per fragment: the noise of its fracture faces, and its chips (centre, radius)
    face_noise: Vec<Fourier>,
    chips: Vec<Vec<(V3, f64)>>,
    edge_round: f64,
}

/// The statue's signed distance (units: about 100 for the bounding-box diagonal).
fn statue(p: &V3) -> f64 {
    let plinth = sd_round_box(p, &[0.0, 0.0, 7.0], &[15.0, 12.0, 7.0], 1.5);
    // torso with drapery folds
    let mut torso = sd_ellipsoid(p, &[0.0, 0.0, 30.0], &[16.0, 10.0, 17.0]);
    torso += 0.7
        * (0.75 * p[0] + 0.35 * p[2]).sin()
        * (0.2 * p[2]).cos().abs()
        * ((p[2] - 14.0) / 30.0).clamp(0.0, 1.0);
    let shoulders = sd_capsule(p, &[-13.0, 0.0, 40.0], &[13.0, 0.0, 40.0], 5.5);
    let arm_l = sd_capsule(p, &[-15.0, 0.5, 39.0], &[-20.0, 1.5, 27.0], 4.5);
    let arm_r = sd_capsule(p, &[15.0, 0.5, 39.0], &[20.0, 1.5, 27.0], 4.5);
    let neck = sd_capsule(p, &[0.0, 0.5, 42.0], &[0.0, 1.0, 53.0], 4.6);
    let head = sd_ellipsoid(p, &[0.0, 1.5, 61.0], &[7.8, 9.2, 10.5]);
    let nose = sd_capsule(p, &[0.0, -7.6, 62.5], &[0.0, -9.6, 58.0], 1.4);
    let brow = sd_capsule(p, &[-4.2, -6.9, 64.2], &[4.2, -6.9, 64.2], 1.3);
    let chin = sd_ellipsoid(p, &[0.0, -6.0, 53.5], &[3.2, 2.5, 2.6]);
    let ear_l = sd_ellipsoid(p, &[-7.9, 2.0, 61.0], &[1.4, 2.6, 3.8]);
    let ear_r = sd_ellipsoid(p, &[7.9, 2.0, 61.0], &[1.4, 2.6, 3.8]);
    let bun = sd_ellipsoid(p, &[0.0, 7.5, 66.5], &[4.5, 4.0, 4.2]);
    let mut d = smin(plinth, torso, 3.0);
    d = smin(d, shoulders, 4.0);
    d = smin(d, smin(arm_l, arm_r, 1.0), 3.0);
    d = smin(d, neck, 3.0);
    d = smin(d, head, 3.0);
    d = smin(d, nose, 1.2);
    d = smin(d, brow, 1.5);
    d = smin(d, chin, 2.0);
    d = smin(d, smin(ear_l, ear_r, 0.5), 1.0);
    d = smin(d, bun, 2.0);
    // eye sockets and a mouth groove
    let eye_l = norm(&sub(p, &[-3.3, -8.6, 61.0])) - 1.9;
    let eye_r = norm(&sub(p, &[3.3, -8.6, 61.0])) - 1.9;
    let mouth = sd_capsule(p, &[-2.2, -8.3, 55.8], &[2.2, -8.3, 55.8], 0.55);
    d = smax(d, -eye_l, 1.0);
    d = smax(d, -eye_r, 1.0);
    smax(d, -mouth, 0.6)
}

impl Model {
    fn new() -> Model {
        let mut rng = SplitMix64::new(SEED);
        let weather = Fourier::new(&mut rng, 24, (1.5, 5.0), 0.18);
        let warp = Fourier::new(&mut rng, 10, (22.0, 40.0), 2.2);
        let rough = Fourier::new(&mut rng, 14, (3.0, 8.0), 0.35);
        // seeds: farthest-point choice among interior points
        let mut interior = Vec::new();
        while interior.len() < 3000 {
            let p = [
                -22.0 + 44.0 * rng.next_f64(),
                -13.0 + 26.0 * rng.next_f64(),
                72.0 * rng.next_f64(),
            ];
            if statue(&p) < -2.0 {
                interior.push(p);
            }
        }
        let mut seeds = vec![interior[(rng.next_u64() % interior.len() as u64) as usize]];
        while seeds.len() < FRAGMENTS {
            let far = interior
                .iter()
                .map(|p| {
                    (p, seeds.iter().map(|s| distance_squared(p, s)).fold(f64::INFINITY, f64::min))
                })
                .fold((&interior[0], -1.0), |best, x| if x.1 > best.1 { x } else { best });
            seeds.push(*far.0);
        }
        seeds.sort_by(|a, b| a[2].partial_cmp(&b[2]).unwrap()); // bottom to top: the app's order
        let face_noise =
            (0..FRAGMENTS).map(|_| Fourier::new(&mut rng, 8, (4.0, 12.0), 0.12)).collect();
        let model0 = Model {
            weather,
            warp,
            rough,
            seeds,
            face_noise,
            chips: vec![Vec::new(); FRAGMENTS],
            edge_round: 0.9,
        };
        // chips: centred on random rim points of each fragment (where two cells and the surface meet)
        let mut chips = vec![Vec::new(); FRAGMENTS];
        let mut tries = 0;
        while chips.iter().map(Vec::len).sum::<usize>() < 4 * FRAGMENTS && tries < 400_000 {
            tries += 1;
            let p = [
                -24.0 + 48.0 * rng.next_f64(),
                -14.0 + 28.0 * rng.next_f64(),
                72.0 * rng.next_f64(),
            ];
            if statue(&p).abs() > 0.6 {
                continue;
            }
            let (i, gap) = model0.nearest_two(&p);
            if gap.abs() > 0.6 || chips[i].len() >= 4 {
                continue;
            }
            chips[i].push((p, 1.0 + 1.5 * rng.next_f64()));
        }
        Model { chips, ..model0 }
    }

    fn warped(&self, p: &V3) -> V3 {
        add(&add(p, &self.warp.vector(p)), &self.rough.vector(p))
    }

    /// (label of x, signed distance in warped space to the boundary of that cell, ≤ 0).
    fn nearest_two(&self, p: &V3) -> (usize, f64) {
        let w = self.warped(p);
        let (mut i, mut best) = (0, f64::INFINITY);
        for (k, s) in self.seeds.iter().enumerate() {
            let d = distance_squared(&w, s);
            if d < best {
                best = d;
                i = k;
            }
        }
        (i, self.cell_distance(i, &w))
    }

    /// Signed distance (in warped space) to cell `i`'s boundary: > 0 outside the cell.
    fn cell_distance(&self, i: usize, w: &V3) -> f64 {
        let si = &self.seeds[i];
        let mut g = f64::NEG_INFINITY;
        for (j, sj) in self.seeds.iter().enumerate() {
            if j == i {
                continue;
            }
            let d = sub(sj, si);
            let len = norm(&d);
            // (|w − si|² − |w − sj|²) / (2 |sj − si|)
            let v = (distance_squared(w, si) - distance_squared(w, sj)) / (2.0 * len);
            g = g.max(v);
        }
        g
    }

    /// Fragment `i`'s implicit function (≤ 0 inside the material).
    fn fragment(&self, i: usize, p: &V3) -> f64 {
        let outer = statue(p) + self.weather.scalar(p);
        let w = self.warped(p);
        let cell = self.cell_distance(i, &w) + self.face_noise[i].scalar(p);
        let mut f = smax(outer, cell, self.edge_round);
        for (c, r) in &self.chips[i] {
            f = f.max(r - norm(&sub(p, c)));
        }
        f
    }
}

fn gradient(f: &dyn Fn(&V3) -> f64, p: &V3, h: f64) -> V3 {
    let mut g = [0.0; 3];
    for k in 0..3 {
        let mut a = *p;
        let mut b = *p;
        a[k] += h;
        b[k] -= h;
        g[k] = (f(&a) - f(&b)) / (2.0 * h);
    }
    g
}

/// Samples `n` points (and outward normals) on the zero set of `f` inside the box.
fn sample_surface(
    f: &dyn Fn(&V3) -> f64,
    lo: &V3,
    hi: &V3,
    n: usize,
    rng: &mut SplitMix64,
) -> (Vec<V3>, Vec<V3>) {
    let cell = 1.5;
    let dims = [
        ((hi[0] - lo[0]) / cell).ceil() as usize,
        ((hi[1] - lo[1]) / cell).ceil() as usize,
        ((hi[2] - lo[2]) / cell).ceil() as usize,
    ];
    let mut cells = Vec::new();
    for i in 0..dims[0] {
        for j in 0..dims[1] {
            for k in 0..dims[2] {
                let c = [
                    lo[0] + (i as f64 + 0.5) * cell,
                    lo[1] + (j as f64 + 0.5) * cell,
                    lo[2] + (k as f64 + 0.5) * cell,
                ];
                if f(&c).abs() < 1.6 * cell {
                    cells.push(c);
                }
            }
        }
    }
    let shell = 0.25;
    let mut pts = Vec::with_capacity(n);
    let mut nrm = Vec::with_capacity(n);
    if cells.is_empty() {
        return (pts, nrm);
    }
    let forward = |p: &V3, v: f64| -> V3 {
        let h = 1e-4;
        [
            f(&[p[0] + h, p[1], p[2]]) - v,
            f(&[p[0], p[1] + h, p[2]]) - v,
            f(&[p[0], p[1], p[2] + h]) - v,
        ]
        .map(|d| d / h)
    };
    let mut attempts = 0usize;
    while pts.len() < n && attempts < 400 * n + 100_000 {
        attempts += 1;
        let c = cells[(rng.next_u64() % cells.len() as u64) as usize];
        let mut p = [
            c[0] + (rng.next_f64() - 0.5) * cell,
            c[1] + (rng.next_f64() - 0.5) * cell,
            c[2] + (rng.next_f64() - 0.5) * cell,
        ];
        let v = f(&p);
        if v.abs() > 1.5 * shell {
            continue;
        }
        let g = forward(&p, v);
        let g2 = dot(&g, &g);
        if g2 < 1e-12 || v * v >= shell * shell * g2 {
            continue;
        }
        // chord-Newton projection onto the zero set along the first gradient
        let mut ok = false;
        let mut val = v;
        for _ in 0..6 {
            p = sub(&p, &scale(&g, val / g2));
            val = f(&p);
            if val.abs() < 1e-5 {
                ok = true;
                break;
            }
        }
        if !ok {
            continue;
        }
        let Some(nv) = normalized(&gradient(f, &p, 1e-3)) else { continue };
        pts.push(p);
        nrm.push(nv);
    }
    (pts, nrm)
}

/// The scene with `points_per_fragment` points on each fragment.
pub fn reassembly_scene(points_per_fragment: usize) -> ReassemblyScene {
    let model = Model::new();
    let seeds = fragment_seeds();
    let build = |i: usize| -> (Vec<V3>, Vec<V3>) {
        sample_fragment(&model, seeds[i], i, points_per_fragment)
    };
    #[cfg(feature = "parallel")]
    let sampled: Vec<(Vec<V3>, Vec<V3>)> = {
        use rayon::prelude::*;
        (0..FRAGMENTS).into_par_iter().map(build).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let sampled: Vec<(Vec<V3>, Vec<V3>)> = (0..FRAGMENTS).map(build).collect();
    let mut rng = pose_rng();
    let fragments = sampled
        .into_iter()
        .enumerate()
        .map(|(i, (p, n))| place_fragment(i, &p, &n, &mut rng))
        .collect();
    ReassemblyScene { fragments }
}

/// Fragment `index` (0-based, `< FRAGMENTS`) of [`reassembly_scene`], alone: the same points,
/// normals and poses, without sampling the other fragments (so that a single-threaded caller,
/// the browser's engine worker, can build the scene one fragment at a time or spread it over
/// several workers).
pub fn reassembly_fragment(index: usize, points_per_fragment: usize) -> Option<SceneFragment> {
    if index >= FRAGMENTS {
        return None;
    }
    let model = Model::new();
    let (p, n) = sample_fragment(&model, fragment_seeds()[index], index, points_per_fragment);
    let mut rng = pose_rng();
    // The pose generator draws the same numbers for every fragment (nothing depends on the
    // points), so the draws of the fragments before `index` are skipped by replaying them.
    for _ in 0..index {
        random_rotation(&mut rng);
        random_rotation(&mut rng);
    }
    Some(place_fragment(index, &p, &n, &mut rng))
}

/// The sampling seed of each fragment; the generator left after drawing them places the fragments.
fn fragment_seeds() -> Vec<u64> {
    let mut rng = SplitMix64::new(SEED ^ 0xF0F0);
    (0..FRAGMENTS).map(|_| rng.next_u64()).collect()
}

fn pose_rng() -> SplitMix64 {
    let mut rng = SplitMix64::new(SEED ^ 0xF0F0);
    for _ in 0..FRAGMENTS {
        rng.next_u64();
    }
    rng
}

fn sample_fragment(
    model: &Model,
    seed: u64,
    i: usize,
    points_per_fragment: usize,
) -> (Vec<V3>, Vec<V3>) {
    let mut r = SplitMix64::new(seed);
    let f = |p: &V3| model.fragment(i, p);
    sample_surface(&f, &[-27.0, -16.0, -2.0], &[27.0, 16.0, 74.0], points_per_fragment, &mut r)
}

/// The file frame and the two poses of fragment `i` from its world points; draws two rotations.
fn place_fragment(i: usize, world_p: &[V3], world_n: &[V3], rng: &mut SplitMix64) -> SceneFragment {
    let ring = 85.0;
    let c =
        scale(&world_p.iter().fold([0.0; 3], |s, p| add(&s, p)), 1.0 / world_p.len().max(1) as f64);
    // file frame: centred on the centroid, randomly turned
    let turn = random_rotation(rng);
    let reference = Rigid::new(turn.rotation, c); // file → world (assembled)
    let to_file = reference.inverse();
    let positions: Vec<V3> = world_p.iter().map(|p| to_file.apply(p)).collect();
    let normals: Vec<V3> = world_n.iter().map(|n| to_file.rotate(n)).collect();
    // scattered: on a ring around the plinth, resting above the ground, turned at random
    let lowest = {
        let lay = random_rotation(rng);
        (lay, positions.iter().map(|p| lay.apply(p)[2]).fold(f64::INFINITY, f64::min))
    };
    let a = 2.0 * std::f64::consts::PI * i as f64 / FRAGMENTS as f64;
    let place = [ring * a.cos(), ring * a.sin(), -lowest.1];
    let pose = Rigid::new(lowest.0.rotation, place);
    SceneFragment {
        id: format!("fragment-{:02}", i + 1),
        positions,
        normals,
        pose,
        reference_pose: reference,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pharos_registration::{align, Fragment, Tap};

    #[test]
    fn scene_is_deterministic_with_matching_fracture_faces() {
        let n = 3000;
        let s = reassembly_scene(n);
        assert_eq!(s.fragments.len(), FRAGMENTS);
        let again = reassembly_scene(n);
        assert_eq!(s.fragments[3].positions[..50], again.fragments[3].positions[..50]);
        for f in &s.fragments {
            assert_eq!(f.positions.len(), n, "{}", f.id);
            assert!(f.normals.iter().all(|v| (norm(v) - 1.0).abs() < 1e-9));
        }
        // in the reference assembly, every fragment touches another one with opposed normals
        let world: Vec<Vec<(V3, V3)>> = s
            .fragments
            .iter()
            .map(|f| {
                f.positions
                    .iter()
                    .zip(&f.normals)
                    .map(|(p, n)| (f.reference_pose.apply(p), f.reference_pose.rotate(n)))
                    .collect()
            })
            .collect();
        let trees: Vec<pharos_registration::sphere_tree::SphereTree> = world
            .iter()
            .map(|w| {
                pharos_registration::sphere_tree::SphereTree::new(
                    &w.iter().map(|x| x.0).collect::<Vec<_>>(),
                )
            })
            .collect();
        for (i, wi) in world.iter().enumerate() {
            let mut touching = 0;
            for (j, tj) in trees.iter().enumerate() {
                if i == j {
                    continue;
                }
                for (p, nrm) in wi.iter().step_by(7) {
                    if let Some((k, _)) = tj.nearest(p, 1.0) {
                        if dot(nrm, &world[j][tj.original[k] as usize].1) < -0.7 {
                            touching += 1;
                        }
                    }
                }
            }
            assert!(touching > 20, "fragment {i} touches nothing ({touching})");
        }
        // scattered poses do not overlap
        for i in 0..FRAGMENTS {
            for j in (i + 1)..FRAGMENTS {
                let d =
                    norm(&sub(&s.fragments[i].pose.translation, &s.fragments[j].pose.translation));
                assert!(d > 30.0);
            }
        }
    }

    #[test]
    fn one_fragment_alone_equals_the_scene_s() {
        let n = 800;
        let s = reassembly_scene(n);
        for i in [0, 3, FRAGMENTS - 1] {
            let f = reassembly_fragment(i, n).unwrap();
            let g = &s.fragments[i];
            assert_eq!(f.id, g.id);
            assert_eq!(f.positions, g.positions);
            assert_eq!(f.normals, g.normals);
            assert_eq!(f.pose, g.pose);
            assert_eq!(f.reference_pose, g.reference_pose);
        }
        assert!(reassembly_fragment(FRAGMENTS, n).is_none());
    }

    #[test]
    fn the_reference_assembly_is_recovered_from_rough_taps() {
        let s = reassembly_scene(6000);
        let (fa, fb) = (&s.fragments[0], &s.fragments[1]);
        // the relative reference pose of B into A's file frame
        let truth = fa.reference_pose.inverse().compose(&fb.reference_pose);
        let ga = Fragment::new(&fa.positions, &fa.normals, 30_000).unwrap();
        let gb = Fragment::new(&fb.positions, &fb.normals, 30_000).unwrap();
        // taps: B points near A at the truth, with a 1.5-unit error on A's side
        let tb = pharos_registration::sphere_tree::SphereTree::new(&fb.positions);
        let mut taps = Vec::new();
        for (k, pa) in fa.positions.iter().enumerate() {
            if taps.len() >= 4 {
                break;
            }
            let q = truth.inverse().apply(pa);
            if let Some((j, _)) = tb.nearest(&q, 0.5) {
                if taps.iter().all(|t: &Tap| norm(&sub(&t.a, pa)) > 8.0) {
                    let jitter = [1.0 * ((k % 3) as f64 - 1.0), 0.8, -0.6];
                    taps.push(Tap {
                        a: add(pa, &jitter),
                        b: fb.positions[tb.original[j] as usize],
                        normal_a: None,
                        normal_b: None,
                    });
                }
            }
        }
        assert!(taps.len() >= 3, "fragments 1 and 2 do not touch");
        let r = align(&ga, &gb, &taps, None).unwrap();
        let rot = r.pose.rotation_angle_to(&truth).to_degrees();
        let c = gb.full().tree.points[0];
        let tr = r.pose.displacement_at(&truth, &c);
        assert!(
            rot < 1.5 && tr < 1.5,
            "{rot} deg, {tr} units (taps alone: {} deg)",
            r.from_taps.pose.rotation_angle_to(&truth).to_degrees()
        );
    }
}
