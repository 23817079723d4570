//! The reassembly half of the facade: fragments prepared for matching and held by the engine
//! worker ([`Aligner`]), the alignment of two of them from tapped pairs (the same
//! pharos_registration pipeline as `pharos align`: taps → Horn, or the normals for 1–2
//! pairs → weighted ICP, with the defaults derived from the fragments), and the built-in
//! fractured statue ([`demo_reassembly_fragment`], the points of `pharos demo reassembly`).
//!
//! Objects are keyed by strings chosen by the caller. A single fragment is prepared once from
//! its points; a group (several fragments validated together, matched as one object) is the
//! union of its members' points, each moved by its pose into the group's frame, prepared when
//! the group is formed. Matching never changes a prepared object, so one prepared group serves
//! every pairing until it changes.
use gls_core::linalg::{dot, V3};
use pharos_demo::reassembly_scene::{reassembly_fragment, FRAGMENTS};
use pharos_registration::{
    align_continuity, align_verified, snap, Fragment, IcpParams, LineMark, Marks, PairsMethod,
    Rigid, SkinMark, Tap, DEFAULT_MAX_POINTS,
};
use std::collections::HashMap;
use wasm_bindgen::prelude::*;

/// Numbers per tap pair in [`Aligner::align`]'s `taps`: `a`, `normal_a`, `b`, `normal_b`.
pub const TAP_STRIDE: usize = 12;

struct Source {
    positions: Vec<V3>,
    normals: Vec<V3>,
}

struct Object {
    fragment: Fragment,
}

/// Fragments (and groups of fragments) prepared for matching.
#[wasm_bindgen]
#[derive(Default)]
pub struct Aligner {
    /// The points of every fragment added, in its own frame (what groups are merged from).
    sources: HashMap<String, Source>,
    /// Prepared objects: each fragment under its own key, and the groups.
    objects: HashMap<String, Object>,
    max_points: usize,
}

fn to_v3(flat: &[f64]) -> Vec<V3> {
    flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

fn js(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

#[wasm_bindgen]
impl Aligner {
    /// An empty aligner; `max_points` caps the matching points per object (voxel
    /// downsampling; 0 for the default of `pharos align`, 30 000).
    #[wasm_bindgen(constructor)]
    pub fn new(max_points: usize) -> Aligner {
        Aligner {
            max_points: if max_points == 0 { DEFAULT_MAX_POINTS } else { max_points.max(16) },
            ..Default::default()
        }
    }

    /// Adds (or replaces) fragment `id` from flat `x y z` and unit `nx ny nz` in its own frame
    /// and prepares it under the key `id`. Returns the number of matching points kept.
    pub fn add_fragment(
        &mut self,
        id: &str,
        positions: &[f64],
        normals: &[f64],
    ) -> Result<usize, JsError> {
        if !positions.len().is_multiple_of(3) || normals.len() != positions.len() {
            return Err(JsError::new(&format!(
                "{id}: positions ({}) and normals ({}) must be the same multiple of 3",
                positions.len(),
                normals.len()
            )));
        }
        let src = Source { positions: to_v3(positions), normals: to_v3(normals) };
        let fragment = Fragment::new(&src.positions, &src.normals, self.max_points)
            .map_err(|e| JsError::new(&format!("{id}: {e}")))?;
        let kept = fragment.len();
        self.sources.insert(id.to_string(), src);
        self.objects.insert(id.to_string(), Object { fragment });
        Ok(kept)
    }

    /// Prepares the group `key`: the fragments `members` (ids joined by `\n`), member `k` moved by
    /// the row-major 4×4 `poses[16k..16k + 16]` (its coordinates into the group's frame).
    /// Returns the number of matching points kept.
    pub fn add_group(&mut self, key: &str, members: &str, poses: &[f64]) -> Result<usize, JsError> {
        let ids: Vec<&str> = members.split('\n').filter(|s| !s.is_empty()).collect();
        if ids.is_empty() || poses.len() != 16 * ids.len() {
            return Err(JsError::new(&format!(
                "group {key}: {} members but {} pose values (16 each)",
                ids.len(),
                poses.len()
            )));
        }
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        for (k, id) in ids.iter().enumerate() {
            let src = self
                .sources
                .get(*id)
                .ok_or_else(|| JsError::new(&format!("group {key}: no fragment {id}")))?;
            let pose = Rigid::from_row_major(&poses[16 * k..16 * k + 16])
                .map_err(|e| JsError::new(&format!("group {key}, {id}: {e}")))?;
            positions.extend(src.positions.iter().map(|p| pose.apply(p)));
            normals.extend(src.normals.iter().map(|n| pose.rotate(n)));
        }
        let fragment = Fragment::new(&positions, &normals, self.max_points)
            .map_err(|e| JsError::new(&format!("group {key}: {e}")))?;
        let kept = fragment.len();
        self.objects.insert(key.to_string(), Object { fragment });
        Ok(kept)
    }

    pub fn has(&self, key: &str) -> bool {
        self.objects.contains_key(key)
    }

    /// Forgets a prepared group (fragments stay).
    pub fn remove_group(&mut self, key: &str) {
        if !self.sources.contains_key(key) {
            self.objects.remove(key);
        }
    }

    /// Aligns object `b` onto object `a` from tap pairs: `taps` holds [`TAP_STRIDE`] numbers per
    /// pair (`a` point, `a` normal, `b` point, `b` normal, each in its object's frame; a zero
    /// normal means none). The pose maps `b`'s coordinates into `a`'s frame.
    pub fn align(&self, a: &str, b: &str, taps: &[f64]) -> Result<AlignResult, JsError> {
        let (oa, ob) = self.pair(a, b)?;
        let taps = parse_taps(taps)?;
        let params = IcpParams::defaults_for(&oa.fragment, &ob.fragment);
        // One start (the taps' pose), verified: the same pose as `pharos align`, with its
        // contact and penetration (pharos_registration::verify) for the result pane.
        let v = align_verified(&oa.fragment, &ob.fragment, &taps, Some(&params), 1).map_err(js)?;
        let r = v.best;
        let (contact_a, contact_b) = contact(&oa.fragment, &ob.fragment, &r.pose, &params);
        Ok(AlignResult {
            transform: r.pose.to_row_major().to_vec(),
            rms: if r.rms.is_finite() { r.rms } else { -1.0 },
            iterations: r.iterations,
            pairs_used: r.pairs_used,
            converged: r.converged,
            method: match r.from_taps.method {
                PairsMethod::Horn => "horn",
                PairsMethod::LineAndNormals => "line-and-normals",
                PairsMethod::OnePairAndNormal => "one-pair-and-normal",
            }
            .to_string(),
            d_t: params.d_t,
            contact_a,
            contact_b,
            contact_share: v.verification.contact,
            penetration: v.verification.penetration,
        })
    }
    /// Several starts around the taps' pose, each refined and verified
    /// (pharos_registration::align_verified with `starts`, at most 7): the winner first, then
    /// the distinct alternatives, with the flag that says the choice is uncertain.
    pub fn hypotheses(
        &self,
        a: &str,
        b: &str,
        taps: &[f64],
        starts: usize,
    ) -> Result<Hypotheses, JsError> {
        let (oa, ob) = self.pair(a, b)?;
        let taps = parse_taps(taps)?;
        let v =
            align_verified(&oa.fragment, &ob.fragment, &taps, None, starts.max(1)).map_err(js)?;
        let mut h = Hypotheses { uncertain: v.uncertain, starts: v.starts, ..Default::default() };
        let poses = std::iter::once((v.best.pose, v.verification, v.score)).chain(v.alternatives);
        for (pose, ver, score) in poses {
            h.transforms.extend(pose.to_row_major());
            h.contact.push(ver.contact);
            h.penetration.push(ver.penetration);
            h.score.push(score);
        }
        Ok(h)
    }

    /// Aligns eroded pieces whose breaks no longer touch (pharos_registration::continuity):
    /// the marked skin and the drawn lines made continuous across the gap, the break faces
    /// kept parallel, the taps close. `skin_a`, `skin_b`: 6 numbers per marked skin point
    /// (`x y z nx ny nz`, each object's frame); `lines_a`, `lines_b`: 3 per line point, the
    /// lines one after another, `line_counts`: 2 per line (its points on `a`, on `b`; the k-th
    /// line of `a` continues into the k-th of `b`).
    #[allow(clippy::too_many_arguments)]
    pub fn align_continuity(
        &self,
        a: &str,
        b: &str,
        taps: &[f64],
        skin_a: &[f64],
        skin_b: &[f64],
        lines_a: &[f64],
        lines_b: &[f64],
        line_counts: &[u32],
    ) -> Result<ContinuityResult, JsError> {
        let (oa, ob) = self.pair(a, b)?;
        let taps = parse_taps(taps)?;
        let marks = parse_marks(skin_a, skin_b, lines_a, lines_b, line_counts)?;
        let diag = oa.fragment.diag.max(ob.fragment.diag);
        let c = align_continuity(&taps, &marks, Some((&oa.fragment, &ob.fragment)), diag, None)
            .map_err(js)?;
        Ok(ContinuityResult {
            transform: c.pose.to_row_major().to_vec(),
            tap_rms: c.tap_rms,
            skin_rms: c.skin_rms,
            line_rms: c.line_rms,
            face_gap: c.face_gap,
            face_rms: c.face_rms,
            face_pairs: c.face_pairs,
            marks_used: c.marks_used,
            iterations: c.iterations,
        })
    }

    fn pair(&self, a: &str, b: &str) -> Result<(&Object, &Object), JsError> {
        let get = |k: &str| {
            self.objects.get(k).ok_or_else(|| JsError::new(&format!("no prepared object {k}")))
        };
        Ok((get(a)?, get(b)?))
    }

    /// The tangible mode's magnet (pharos_registration::snap): the ICP from the hand pose
    /// `hand` (row-major 4×4, `b`'s coordinates into `a`'s frame) and whether the pose it
    /// reaches is offered as the snap (enough contact, within reach of the hand).
    pub fn snap(&self, a: &str, b: &str, hand: &[f64]) -> Result<SnapResult, JsError> {
        let (oa, ob) = self.pair(a, b)?;
        let hand =
            Rigid::from_row_major(hand).map_err(|e| JsError::new(&format!("hand pose: {e}")))?;
        let params = IcpParams::defaults_for(&oa.fragment, &ob.fragment);
        let s = snap(&oa.fragment, &ob.fragment, &hand, Some(&params));
        Ok(SnapResult {
            d_t: params.d_t,
            transform: s.pose.to_row_major().to_vec(),
            rms: if s.rms.is_finite() { s.rms } else { -1.0 },
            iterations: s.iterations,
            support: s.verification.contact,
            penetration: s.verification.penetration,
            snapped: s.snapped,
        })
    }
}

/// The answer of [`Aligner::snap`].
#[wasm_bindgen]
pub struct SnapResult {
    d_t: f64,
    transform: Vec<f64>,
    rms: f64,
    iterations: usize,
    support: f64,
    penetration: f64,
    snapped: bool,
}

#[wasm_bindgen]
impl SnapResult {
    /// Row-major 4×4: where the ICP went from the hand pose (B into A's frame).
    #[wasm_bindgen(getter)]
    pub fn transform(&self) -> Vec<f64> {
        self.transform.clone()
    }
    /// RMS distance of the last ICP pairs (−1 when there were none).
    #[wasm_bindgen(getter)]
    pub fn rms(&self) -> f64 {
        self.rms
    }
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> usize {
        self.iterations
    }
    /// Share of B's points in contact with A at the pose (pharos_registration::verify).
    #[wasm_bindgen(getter)]
    pub fn support(&self) -> f64 {
        self.support
    }
    /// Share of B's points inside A's solid at the pose.
    #[wasm_bindgen(getter)]
    pub fn penetration(&self) -> f64 {
        self.penetration
    }
    /// The pose is offered as the snap.
    #[wasm_bindgen(getter)]
    pub fn snapped(&self) -> bool {
        self.snapped
    }
    /// The ICP's final distance threshold `d_T` (the gauge's scale).
    #[wasm_bindgen(getter)]
    pub fn d_t(&self) -> f64 {
        self.d_t
    }
}

/// Tap pairs from [`TAP_STRIDE`] numbers each (a zero normal means none).
fn parse_taps(taps: &[f64]) -> Result<Vec<Tap>, JsError> {
    if taps.is_empty() || !taps.len().is_multiple_of(TAP_STRIDE) {
        return Err(JsError::new(&format!(
            "taps: {} numbers are not whole pairs of {TAP_STRIDE}",
            taps.len()
        )));
    }
    let normal = |c: &[f64]| -> Option<V3> {
        let n = [c[0], c[1], c[2]];
        (dot(&n, &n) > 0.0).then_some(n)
    };
    Ok(taps
        .chunks_exact(TAP_STRIDE)
        .map(|c| Tap {
            a: [c[0], c[1], c[2]],
            normal_a: normal(&c[3..6]),
            b: [c[6], c[7], c[8]],
            normal_b: normal(&c[9..12]),
        })
        .collect())
}

/// The continuity marks from their flat buffers ([`Aligner::align_continuity`]).
fn parse_marks(
    skin_a: &[f64],
    skin_b: &[f64],
    lines_a: &[f64],
    lines_b: &[f64],
    counts: &[u32],
) -> Result<Marks, JsError> {
    let oriented = |flat: &[f64], side: &str| -> Result<Vec<(V3, V3)>, JsError> {
        if !flat.len().is_multiple_of(6) || flat.iter().any(|x| !x.is_finite()) {
            return Err(JsError::new(&format!(
                "skin on {side}: {} numbers are not whole finite points of 6",
                flat.len()
            )));
        }
        Ok(flat.chunks_exact(6).map(|c| ([c[0], c[1], c[2]], [c[3], c[4], c[5]])).collect())
    };
    let mut marks = Marks::default();
    let (sa, sb) = (oriented(skin_a, "a")?, oriented(skin_b, "b")?);
    if !sa.is_empty() || !sb.is_empty() {
        marks.skins.push(SkinMark { a: sa, b: sb });
    }
    let total = |k: usize| counts.iter().skip(k).step_by(2).map(|&n| n as usize).sum::<usize>();
    if !counts.len().is_multiple_of(2)
        || 3 * total(0) != lines_a.len()
        || 3 * total(1) != lines_b.len()
        || lines_a.iter().chain(lines_b).any(|x| !x.is_finite())
    {
        return Err(JsError::new(&format!(
            "lines: {} counts for {} and {} finite numbers (3 per point, 2 counts per line)",
            counts.len(),
            lines_a.len(),
            lines_b.len()
        )));
    }
    let (mut ia, mut ib) = (0, 0);
    for c in counts.chunks_exact(2) {
        let (na, nb) = (3 * c[0] as usize, 3 * c[1] as usize);
        marks
            .lines
            .push(LineMark { a: to_v3(&lines_a[ia..ia + na]), b: to_v3(&lines_b[ib..ib + nb]) });
        ia += na;
        ib += nb;
    }
    Ok(marks)
}

/// The answer of [`Aligner::align_continuity`]: the pose (row-major 4×4, `b` into `a`) and
/// what each term leaves at it (RMS in units of the larger diagonal; `face_gap`: the faces'
/// mean gap, same unit).
#[wasm_bindgen]
pub struct ContinuityResult {
    transform: Vec<f64>,
    tap_rms: f64,
    skin_rms: f64,
    line_rms: f64,
    face_gap: f64,
    face_rms: f64,
    face_pairs: usize,
    marks_used: usize,
    iterations: usize,
}

#[wasm_bindgen]
impl ContinuityResult {
    #[wasm_bindgen(getter)]
    pub fn transform(&self) -> Vec<f64> {
        self.transform.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn tap_rms(&self) -> f64 {
        self.tap_rms
    }
    #[wasm_bindgen(getter)]
    pub fn skin_rms(&self) -> f64 {
        self.skin_rms
    }
    #[wasm_bindgen(getter)]
    pub fn line_rms(&self) -> f64 {
        self.line_rms
    }
    #[wasm_bindgen(getter)]
    pub fn face_gap(&self) -> f64 {
        self.face_gap
    }
    #[wasm_bindgen(getter)]
    pub fn face_rms(&self) -> f64 {
        self.face_rms
    }
    #[wasm_bindgen(getter)]
    pub fn face_pairs(&self) -> usize {
        self.face_pairs
    }
    #[wasm_bindgen(getter)]
    pub fn marks_used(&self) -> usize {
        self.marks_used
    }
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> usize {
        self.iterations
    }
}

/// The answer of [`Aligner::hypotheses`]: per pose (the winner first) its row-major 4×4 (16
/// numbers each in `transforms`), contact and penetration shares, and choice score.
#[wasm_bindgen]
#[derive(Default)]
pub struct Hypotheses {
    transforms: Vec<f64>,
    contact: Vec<f64>,
    penetration: Vec<f64>,
    score: Vec<f64>,
    uncertain: bool,
    starts: usize,
}

#[wasm_bindgen]
impl Hypotheses {
    #[wasm_bindgen(getter)]
    pub fn transforms(&self) -> Vec<f64> {
        self.transforms.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn contact(&self) -> Vec<f64> {
        self.contact.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn penetration(&self) -> Vec<f64> {
        self.penetration.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn score(&self) -> Vec<f64> {
        self.score.clone()
    }
    /// A distinct alternative scores nearly as well as the winner (or better).
    #[wasm_bindgen(getter)]
    pub fn uncertain(&self) -> bool {
        self.uncertain
    }
    /// Starts refined.
    #[wasm_bindgen(getter)]
    pub fn starts(&self) -> usize {
        self.starts
    }
}

/// The contact surface at `pose`, for display: the points of A's and of B's coarse level
/// (B's moved into A's frame) with a point of the other fragment within `d_T` whose normal is
/// opposed (`n_a · R n_b < −o_T`, the ICP's gate). Flat xyz in A's frame, f32.
fn contact(a: &Fragment, b: &Fragment, pose: &Rigid, p: &IcpParams) -> (Vec<f32>, Vec<f32>) {
    let la = a.level_near(p.coarse_points);
    let lb = b.level_near(p.coarse_points);
    let inv = pose.inverse();
    let mut out_a = Vec::new();
    for (q, n) in la.tree.points.iter().zip(&la.normals) {
        let qb = inv.apply(q);
        if let Some((j, _)) = lb.tree.nearest(&qb, p.d_t) {
            if dot(&inv.rotate(n), &lb.normals[j]) < -p.o_t {
                out_a.extend(q.iter().map(|&v| v as f32));
            }
        }
    }
    let mut out_b = Vec::new();
    for (q, n) in lb.tree.points.iter().zip(&lb.normals) {
        let qa = pose.apply(q);
        if let Some((j, _)) = la.tree.nearest(&qa, p.d_t) {
            if dot(&pose.rotate(n), &la.normals[j]) < -p.o_t {
                out_b.extend(qa.iter().map(|&v| v as f32));
            }
        }
    }
    (out_a, out_b)
}

/// One alignment: the pose of B into A's frame and the figures of the ICP.
#[wasm_bindgen]
pub struct AlignResult {
    transform: Vec<f64>,
    rms: f64,
    iterations: usize,
    pairs_used: usize,
    converged: bool,
    method: String,
    d_t: f64,
    contact_a: Vec<f32>,
    contact_b: Vec<f32>,
    contact_share: f64,
    penetration: f64,
}

#[wasm_bindgen]
impl AlignResult {
    /// Share of B's points in contact with A (within `d_T`, normals opposed).
    #[wasm_bindgen(getter)]
    pub fn contact_share(&self) -> f64 {
        self.contact_share
    }
    /// Share of B's points inside A's solid by more than `d_T` (seen from A's normals).
    #[wasm_bindgen(getter)]
    pub fn penetration(&self) -> f64 {
        self.penetration
    }
    /// Row-major 4×4, B's coordinates into A's frame.
    #[wasm_bindgen(getter)]
    pub fn transform(&self) -> Vec<f64> {
        self.transform.clone()
    }
    /// RMS distance of the contact pairs (−1 when there were none).
    #[wasm_bindgen(getter)]
    pub fn rms(&self) -> f64 {
        self.rms
    }
    #[wasm_bindgen(getter)]
    pub fn iterations(&self) -> usize {
        self.iterations
    }
    #[wasm_bindgen(getter)]
    pub fn pairs_used(&self) -> usize {
        self.pairs_used
    }
    #[wasm_bindgen(getter)]
    pub fn converged(&self) -> bool {
        self.converged
    }
    /// How the start pose came from the taps: "horn", "line-and-normals" or "one-pair-and-normal".
    #[wasm_bindgen(getter)]
    pub fn method(&self) -> String {
        self.method.clone()
    }
    /// The final distance threshold `d_T` used.
    #[wasm_bindgen(getter)]
    pub fn d_t(&self) -> f64 {
        self.d_t
    }
    /// Contact points of A (flat xyz, A's frame).
    #[wasm_bindgen(getter)]
    pub fn contact_a(&self) -> Vec<f32> {
        self.contact_a.clone()
    }
    /// Contact points of B, moved into A's frame.
    #[wasm_bindgen(getter)]
    pub fn contact_b(&self) -> Vec<f32> {
        self.contact_b.clone()
    }
}

/// Number of fragments of the built-in fractured statue.
#[wasm_bindgen]
pub fn demo_reassembly_fragments() -> usize {
    FRAGMENTS
}

/// One fragment of the built-in fractured statue
/// (pharos_demo::reassembly_scene::reassembly_fragment): the points of `pharos demo
/// reassembly` when `points` is its default (60 000), in the same order.
#[wasm_bindgen]
pub fn demo_reassembly_fragment(index: usize, points: usize) -> Result<DemoFragment, JsError> {
    let f = reassembly_fragment(index, points.max(1)).ok_or_else(|| {
        JsError::new(&format!("demo fragment {index} does not exist ({FRAGMENTS} fragments)"))
    })?;
    Ok(DemoFragment {
        id: f.id,
        positions: f.positions.into_iter().flatten().collect(),
        normals: f.normals.into_iter().flatten().collect(),
        pose: f.pose.to_row_major().to_vec(),
        reference_pose: f.reference_pose.to_row_major().to_vec(),
    })
}

/// [`demo_reassembly_fragment`] as a [`crate::PointCloud`] in the fragment's own frame (exact
/// normals), for the analysis view ("open this fragment in the analysis").
#[wasm_bindgen]
pub fn demo_reassembly_cloud(index: usize, points: usize) -> Result<crate::PointCloud, JsError> {
    let f = reassembly_fragment(index, points.max(1)).ok_or_else(|| {
        JsError::new(&format!("demo fragment {index} does not exist ({FRAGMENTS} fragments)"))
    })?;
    Ok(crate::PointCloud {
        positions: f.positions.into_iter().flatten().collect(),
        normals: Some(f.normals.into_iter().flatten().collect()),
        colors: None,
        triangles: None,
        format: "demo".into(),
        normals_source: "exact".into(),
        note: String::new(),
    })
}

/// A demo fragment: points and normals in its own frame, and two poses (row-major 4×4, its
/// coordinates to the world): scattered on the ground, and in the assembled statue.
#[wasm_bindgen]
pub struct DemoFragment {
    id: String,
    positions: Vec<f64>,
    normals: Vec<f64>,
    pose: Vec<f64>,
    reference_pose: Vec<f64>,
}

#[wasm_bindgen]
impl DemoFragment {
    #[wasm_bindgen(getter)]
    pub fn id(&self) -> String {
        self.id.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Vec<f64> {
        self.positions.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn normals(&self) -> Vec<f64> {
        self.normals.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn pose(&self) -> Vec<f64> {
        self.pose.clone()
    }
    #[wasm_bindgen(getter)]
    pub fn reference_pose(&self) -> Vec<f64> {
        self.reference_pose.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pharos_demo::reassembly_scene::reassembly_scene;

    fn rows(m: &[f64]) -> Rigid {
        Rigid::from_row_major(m).unwrap()
    }

    #[test]
    fn a_demo_fragment_as_a_point_cloud() {
        let c = demo_reassembly_cloud(1, 300).unwrap_or_else(|_| panic!("cloud"));
        let f = demo_reassembly_fragment(1, 300).unwrap_or_else(|_| panic!("fragment"));
        assert_eq!(c.positions, f.positions);
        assert_eq!(c.normals.as_deref(), Some(&f.normals[..]));
    }

    #[test]
    fn the_demo_fragments_are_the_scene_s() {
        let s = reassembly_scene(500);
        let f = demo_reassembly_fragment(2, 500).unwrap_or_else(|_| panic!("fragment"));
        assert_eq!(f.id, "fragment-03");
        let flat: Vec<f64> = s.fragments[2].positions.iter().flatten().copied().collect();
        assert_eq!(f.positions, flat);
        assert_eq!(f.reference_pose, s.fragments[2].reference_pose.to_row_major());
        assert_eq!(f.pose, s.fragments[2].pose.to_row_major());
    }

    /// Taps from the reference assembly give the reference pose, for a pair of fragments and for
    /// a group matched against a third fragment.
    #[test]
    fn aligning_from_reference_taps_recovers_the_reference() {
        let s = reassembly_scene(6000);
        let mut al = Aligner::new(0);
        for f in &s.fragments {
            let p: Vec<f64> = f.positions.iter().flatten().copied().collect();
            let n: Vec<f64> = f.normals.iter().flatten().copied().collect();
            assert!(al.add_fragment(&f.id, &p, &n).unwrap_or_else(|_| panic!("add")) > 1000);
        }
        // truth: b's frame into a's frame
        let truth = |a: usize, b: usize| {
            s.fragments[a].reference_pose.inverse().compose(&s.fragments[b].reference_pose)
        };
        let taps_for = |a: usize, b: usize, into_a: &Rigid| -> Vec<f64> {
            let t = truth(a, b);
            let tree = pharos_registration::sphere_tree::SphereTree::new(&s.fragments[a].positions);
            let mut out: Vec<f64> = Vec::new();
            let mut chosen: Vec<V3> = Vec::new();
            for (k, pb) in s.fragments[b].positions.iter().enumerate().step_by(13) {
                let q = t.apply(pb);
                if let Some((j, _)) = tree.nearest(&q, 0.4) {
                    let pa = s.fragments[a].positions[tree.original[j] as usize];
                    if chosen.iter().all(|c| gls_core::linalg::distance_squared(c, &pa) > 64.0) {
                        chosen.push(pa);
                        let pa = into_a.apply(&pa);
                        out.extend_from_slice(&[pa[0] + 0.5, pa[1] - 0.3, pa[2], 0.0, 0.0, 0.0]);
                        out.extend_from_slice(&[pb[0], pb[1], pb[2], 0.0, 0.0, 0.0]);
                        let _ = k;
                    }
                }
                if chosen.len() == 3 {
                    break;
                }
            }
            out
        };
        let taps = taps_for(0, 1, &Rigid::IDENTITY);
        assert_eq!(taps.len(), 3 * TAP_STRIDE, "fragments 1 and 2 touch");
        let r = al.align("fragment-01", "fragment-02", &taps).unwrap_or_else(|_| panic!("align"));
        let got = rows(&r.transform);
        assert!(got.rotation_angle_to(&truth(0, 1)).to_degrees() < 2.0);
        assert!(
            r.rms >= 0.0 && r.iterations > 0 && !r.contact_a.is_empty() && !r.contact_b.is_empty()
        );
        assert_eq!(r.method, "horn");

        // the group {1, 2} in fragment 1's frame, matched against fragment 3 (which touches 1 or 2)
        let g = [truth(0, 0).to_row_major(), truth(0, 1).to_row_major()].concat();
        al.add_group("g", "fragment-01\nfragment-02", &g).unwrap_or_else(|_| panic!("group"));
        assert!(al.has("g"));
        let mut best = None;
        for a in [0, 1] {
            let t = taps_for(a, 2, &truth(0, a));
            if t.len() == 3 * TAP_STRIDE {
                best = Some(t);
                break;
            }
        }
        let taps = best.expect("fragment 3 touches fragment 1 or 2");
        let r = al.align("g", "fragment-03", &taps).unwrap_or_else(|_| panic!("align group"));
        assert!(rows(&r.transform).rotation_angle_to(&truth(0, 2)).to_degrees() < 2.0);
        al.remove_group("g");
        assert!(!al.has("g") && al.has("fragment-01"));
    }
}
