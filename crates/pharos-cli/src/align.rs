//! `pharos align` (one pair of fragments from tapped pairs) and `pharos align-cases` (every
//! benchmark case below a directory, writing the estimates file that the benchmark's
//! `score.py` reads). The matching itself is `pharos_registration`.
use crate::error::{CliError, CliResult};
use crate::input::read_cloud;
use pharos_formats::Cloud;
use pharos_registration::{
    align, align_continuity, align_verified, Fragment, IcpParams, LineMark, Marks, Minimizer,
    SkinMark, Tap, DEFAULT_MAX_POINTS,
};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Overrides of the ICP defaults (which are derived from the fragments' size and spacing).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct Tuning {
    /// Final distance threshold d_T, in the fragments' units (default: max(1.2 % of the larger
    /// bounding-box diagonal, 2 point spacings)).
    #[arg(long = "dT")]
    pub d_t: Option<f64>,
    /// d_T as a share of the larger bounding-box diagonal (instead of --dT), as the benchmark's
    /// baselines give it (e.g. 0.05 for the thesis's ICP in its RESULTS.md).
    #[arg(long = "dT-frac", conflicts_with = "d_t")]
    pub d_t_frac: Option<f64>,
    /// First threshold of the coarse-to-fine schedule (default: 8 % of the diagonal; set it
    /// equal to --dT for the thesis's single stage).
    #[arg(long = "dT-start")]
    pub d_t_start: Option<f64>,
    /// Normal threshold o_T: pairs whose normals are not within acos(o_T) of opposite are
    /// rejected (default 0.7).
    #[arg(long = "oT")]
    pub o_t: Option<f64>,
    /// α of the combined weight B(d, c, α): 1 distance only, 0 normals only (default 0.8).
    #[arg(long)]
    pub alpha: Option<f64>,
    /// symmetric (default), plane or point (the thesis's point-to-point by quaternion).
    #[arg(long)]
    pub minimizer: Option<String>,
    /// Also pair every contact point of A with its closest point of B.
    #[arg(long)]
    pub symmetric_pairs: bool,
    /// Pair each point with the nearest point whose normal faces it, not the nearest point at
    /// all (an experiment for thin walls: BENCHMARKS.md).
    #[arg(long)]
    pub facing_nearest: bool,
    /// σ of the GLS shape factor of the pair weights (the two sides' curvature t·κ at d_T and
    /// 2 d_T must be opposite); 0 leaves it out.
    #[arg(long)]
    pub shape_sigma: Option<f64>,
    /// Points kept per fragment for matching (voxel downsampling).
    #[arg(long, default_value_t = DEFAULT_MAX_POINTS)]
    pub max_points: usize,
    /// Points of B used in the coarse stages / in the last stage.
    #[arg(long)]
    pub coarse_points: Option<usize>,
    #[arg(long)]
    pub fine_points: Option<usize>,
    /// Weight of the point-to-point term of the plane minimisers.
    #[arg(long)]
    pub point_term: Option<f64>,
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Schedules run from the taps' pose (first thresholds spread from --dT-start down to
    /// --dT); the one with the largest contact support wins.
    #[arg(long)]
    pub hypotheses: Option<usize>,
    /// Iteration cap of each coarse stage.
    #[arg(long)]
    pub coarse_stage_iterations: Option<usize>,
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Refine this many starts around the taps' pose (1 to 7: the pose and its turns by 20°
    /// about each axis) and choose by verification (contact near the taps minus penetration;
    /// the tap pose's result unless another scores 5× as much); the output then also has
    /// "verification", "score", "uncertain", "starts" and "alternatives". Without it: one
    /// start, no verification.
    #[arg(long)]
    pub starts: Option<usize>,
    /// Align eroded pieces whose breaks no longer touch: the pairs' JSON's "continuity" marks
    /// (`{"skin": [[ia…], [ib…]], "lines": [[[ia…], [ib…]], …]}`, 0-based indices of the
    /// marked skin and of each drawn line on A and B) made continuous across the gap, the break
    /// faces kept parallel, the taps close (pharos_registration::continuity), instead of the
    /// contact ICP. The output then also has "continuity" (each term's RMS, the faces' gap).
    #[arg(long)]
    pub continuity: bool,
}

#[derive(clap::Args)]
pub struct Args {
    /// Fragment A (PLY with normals): the fixed one.
    pub a: PathBuf,
    /// Fragment B (PLY with normals): the one moved onto A.
    pub b: PathBuf,
    /// `[[ia, ib], ...]` (0-based indices into A and B) or a benchmark case.json (its `pairs`).
    #[arg(long)]
    pub pairs: PathBuf,
    /// Output JSON: transform (4x4 row-major, B's coordinates into A's frame), rms,
    /// iterations, pairs_used, ms.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub tuning: Tuning,
}

#[derive(clap::Args)]
pub struct CasesArgs {
    /// A case directory or a directory with case directories below it (each with case.json).
    pub dir: PathBuf,
    /// Estimates file for score.py: {case_id: {"T": 4x4, "rms", "iterations", "pairs_used", "ms"}}.
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub tuning: Tuning,
}

impl Tuning {
    fn validate(&self) -> Result<(), CliError> {
        let pos = |v: Option<f64>, name: &str| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(CliError::input(format!("--{name} must be a positive number, got {x}")))
            }
            _ => Ok(()),
        };
        pos(self.d_t, "dT")?;
        pos(self.d_t_start, "dT-start")?;
        pos(self.d_t_frac, "dT-frac")?;
        pos(self.tolerance, "tolerance")?;
        if let Some(o) = self.o_t {
            if !(o.is_finite() && (-1.0..1.0).contains(&o)) {
                return Err(CliError::input(format!("--oT must be in [-1, 1), got {o}")));
            }
        }
        if let Some(a) = self.alpha {
            if !(a.is_finite() && (0.0..=1.0).contains(&a)) {
                return Err(CliError::input(format!("--alpha must be in [0, 1], got {a}")));
            }
        }
        if let Some(p) = self.point_term {
            if !(p.is_finite() && p >= 0.0) {
                return Err(CliError::input(format!("--point-term must be >= 0, got {p}")));
            }
        }
        if let Some(m) = &self.minimizer {
            if Minimizer::parse(m).is_none() {
                return Err(CliError::input(format!(
                    "--minimizer must be symmetric, plane or point, got '{m}'"
                )));
            }
        }
        if self.max_points < 16 {
            return Err(CliError::input("--max-points must be at least 16"));
        }
        let most = pharos_registration::hypotheses::MAX_STARTS;
        if let Some(n) = self.starts.filter(|n| !(1..=most).contains(n)) {
            return Err(CliError::input(format!("--starts must be 1 to {most}, got {n}")));
        }
        Ok(())
    }

    fn params(&self, a: &Fragment, b: &Fragment) -> IcpParams {
        let mut p = IcpParams::defaults_for(a, b);
        if let Some(d) = self.d_t.or(self.d_t_frac.map(|f| f * a.diag.max(b.diag))) {
            p.d_t = d;
            p.d_t_start = p.d_t_start.max(d);
        }
        if let Some(d) = self.d_t_start {
            p.d_t_start = d.max(p.d_t);
        }
        if let Some(o) = self.o_t {
            p.o_t = o;
        }
        if let Some(x) = self.alpha {
            p.alpha = x;
        }
        if let Some(m) = self.minimizer.as_deref().and_then(Minimizer::parse) {
            p.minimizer = m;
        }
        p.symmetric_pairs |= self.symmetric_pairs;
        p.facing_nearest |= self.facing_nearest;
        if let Some(n) = self.coarse_points {
            p.coarse_points = n.max(1);
        }
        if let Some(n) = self.fine_points {
            p.fine_points = n.max(1);
        }
        if let Some(x) = self.point_term {
            p.point_term = x;
        }
        if let Some(x) = self.shape_sigma {
            p.shape_sigma = x.max(0.0);
        }
        if let Some(n) = self.max_iterations {
            p.max_iterations = n.max(1);
        }
        if let Some(t) = self.tolerance {
            p.tolerance = t;
        }
        if let Some(h) = self.hypotheses {
            p.hypotheses = h.clamp(1, 16);
        }
        if let Some(n) = self.coarse_stage_iterations {
            p.coarse_stage_iterations = n.max(1);
        }
        p
    }
}

/// The pairs of a PAIRS.json: a bare `[[ia, ib], ...]` or an object with `pairs` (a case.json;
/// its `gt` and `params` are never read).
pub fn parse_pairs(text: &str, origin: &str) -> Result<Vec<(usize, usize)>, CliError> {
    let v: Value = serde_json::from_str(text)
        .map_err(|e| CliError::input(format!("{origin}: not JSON: {e}")))?;
    let list = match &v {
        Value::Array(_) => &v,
        Value::Object(m) => {
            m.get("pairs").ok_or_else(|| CliError::input(format!("{origin}: no \"pairs\" key")))?
        }
        _ => {
            return Err(CliError::input(format!(
                "{origin}: expected [[ia, ib], ...] or an object with \"pairs\""
            )))
        }
    };
    let Value::Array(items) = list else {
        return Err(CliError::input(format!("{origin}: \"pairs\" must be an array of [ia, ib]")));
    };
    if items.is_empty() {
        return Err(CliError::input(format!(
            "{origin}: no pairs (at least one [ia, ib] is needed)"
        )));
    }
    let index = |x: &Value, k: usize| -> Result<usize, CliError> {
        match x.as_u64() {
            Some(i) if i <= u32::MAX as u64 => Ok(i as usize),
            _ => Err(CliError::input(format!(
                "{origin}: pair {k}: indices must be non-negative integers, got {x}"
            ))),
        }
    };
    items
        .iter()
        .enumerate()
        .map(|(k, it)| match it.as_array().map(|a| a.as_slice()) {
            Some([a, b]) => Ok((index(a, k)?, index(b, k)?)),
            _ => Err(CliError::input(format!("{origin}: pair {k}: expected [ia, ib], got {it}"))),
        })
        .collect()
}

/// The continuity marks of a pairs JSON: index lists on A and B for the skin and each line.
#[derive(Debug, Default, PartialEq)]
pub struct MarkIndices {
    pub skin: Option<(Vec<usize>, Vec<usize>)>,
    pub lines: Vec<(Vec<usize>, Vec<usize>)>,
}

/// `continuity` of a pairs JSON (absent: no marks).
pub fn parse_marks(text: &str, origin: &str) -> Result<MarkIndices, CliError> {
    let v: Value = serde_json::from_str(text)
        .map_err(|e| CliError::input(format!("{origin}: not JSON: {e}")))?;
    let Some(c) = v.get("continuity") else { return Ok(MarkIndices::default()) };
    let list = |x: &Value, what: &str| -> Result<Vec<usize>, CliError> {
        let bad = || {
            CliError::input(format!(
                "{origin}: continuity {what}: expected an array of point indices"
            ))
        };
        x.as_array()
            .ok_or_else(bad)?
            .iter()
            .map(|i| {
                i.as_u64().filter(|&i| i <= u32::MAX as u64).map(|i| i as usize).ok_or_else(bad)
            })
            .collect()
    };
    let side_pair = |x: &Value, what: &str| -> Result<(Vec<usize>, Vec<usize>), CliError> {
        match x.as_array().map(|a| a.as_slice()) {
            Some([a, b]) => Ok((list(a, what)?, list(b, what)?)),
            _ => Err(CliError::input(format!(
                "{origin}: continuity {what}: expected [[on A…], [on B…]]"
            ))),
        }
    };
    let skin = c.get("skin").map(|x| side_pair(x, "skin")).transpose()?;
    let lines = match c.get("lines") {
        None => Vec::new(),
        Some(Value::Array(ls)) => ls
            .iter()
            .enumerate()
            .map(|(k, l)| side_pair(l, &format!("line {k}")))
            .collect::<Result<_, _>>()?,
        Some(_) => {
            return Err(CliError::input(format!(
                "{origin}: continuity lines: expected an array of lines"
            )))
        }
    };
    Ok(MarkIndices { skin, lines })
}

/// The marks' points, read from the clouds; an index out of range is an input error.
fn marks_of(m: &MarkIndices, ca: &Cloud, cb: &Cloud) -> Result<Marks, CliError> {
    let check = |ids: &[usize], c: &Cloud, side: &str| match ids.iter().find(|&&i| i >= c.len()) {
        Some(i) => Err(CliError::input(format!(
            "continuity: index {i} is out of range for {side} ({} points)",
            c.len()
        ))),
        None => Ok(()),
    };
    let oriented = |ids: &[usize], c: &Cloud| -> Vec<([f64; 3], [f64; 3])> {
        ids.iter().filter_map(|&i| normal(c, i).map(|n| (point(c, i), n))).collect()
    };
    let mut marks = Marks::default();
    if let Some((a, b)) = &m.skin {
        check(a, ca, "A")?;
        check(b, cb, "B")?;
        marks.skins.push(SkinMark { a: oriented(a, ca), b: oriented(b, cb) });
    }
    for (a, b) in &m.lines {
        check(a, ca, "A")?;
        check(b, cb, "B")?;
        marks.lines.push(LineMark {
            a: a.iter().map(|&i| point(ca, i)).collect(),
            b: b.iter().map(|&i| point(cb, i)).collect(),
        });
    }
    Ok(marks)
}

fn point(c: &Cloud, i: usize) -> [f64; 3] {
    [c.positions[3 * i], c.positions[3 * i + 1], c.positions[3 * i + 2]]
}

fn normal(c: &Cloud, i: usize) -> Option<[f64; 3]> {
    c.normals.as_ref().map(|n| [n[3 * i], n[3 * i + 1], n[3 * i + 2]])
}

fn read_fragment(path: &Path, max_points: usize) -> Result<(Cloud, Fragment), CliError> {
    let cloud = read_cloud(path, 3)?;
    if cloud.is_empty() {
        return Err(CliError::input(format!("{}: no points", path.display())));
    }
    let frag = Fragment::from_flat(&cloud.positions, cloud.normals.as_deref(), max_points)
        .map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    Ok((cloud, frag))
}

/// The result of one alignment, as OUT.json holds it (plus timings kept for align-cases).
struct Outcome {
    transform: [[f64; 4]; 4],
    rms: f64,
    iterations: usize,
    pairs_used: usize,
    ms: f64,
    prepare_ms: f64,
    /// With --starts: {"verification": {contact, penetration, score}, "uncertain", "alternatives"};
    /// with --continuity: {"continuity": {…}}.
    verified: Option<Value>,
}

impl Outcome {
    /// The estimate's JSON (`transform_key`: "transform" for align, "T" for align-cases).
    fn json(&self, transform_key: &str) -> Value {
        let mut v = json!({transform_key: self.transform, "rms": self.rms, "iterations": self.iterations, "pairs_used": self.pairs_used, "ms": self.ms});
        if let (Some(Value::Object(extra)), Value::Object(map)) = (&self.verified, &mut v) {
            map.extend(extra.clone());
        }
        v
    }
}

fn verification_json(v: &pharos_registration::Verification) -> Value {
    json!({"contact": v.contact, "penetration": v.penetration, "score": v.score})
}

fn align_files(
    a: &Path,
    b: &Path,
    pairs: &[(usize, usize)],
    marks: &MarkIndices,
    tuning: &Tuning,
) -> Result<Outcome, CliError> {
    let t0 = Instant::now();
    let (ca, fa) = read_fragment(a, tuning.max_points)?;
    let (cb, fb) = read_fragment(b, tuning.max_points)?;
    let prepare_ms = t0.elapsed().as_secs_f64() * 1e3;
    for (k, &(ia, ib)) in pairs.iter().enumerate() {
        if ia >= ca.len() {
            return Err(CliError::input(format!(
                "pair {k}: index {ia} is out of range for {} ({} points)",
                a.display(),
                ca.len()
            )));
        }
        if ib >= cb.len() {
            return Err(CliError::input(format!(
                "pair {k}: index {ib} is out of range for {} ({} points)",
                b.display(),
                cb.len()
            )));
        }
    }
    let taps: Vec<Tap> = pairs
        .iter()
        .map(|&(ia, ib)| Tap {
            a: point(&ca, ia),
            b: point(&cb, ib),
            normal_a: normal(&ca, ia),
            normal_b: normal(&cb, ib),
        })
        .collect();
    let params = tuning.params(&fa, &fb);
    let t1 = Instant::now();
    let pairs_error = |e| CliError::input(format!("pairs: {e}"));
    if tuning.continuity {
        let marks = marks_of(marks, &ca, &cb)?;
        let c = align_continuity(&taps, &marks, Some((&fa, &fb)), fa.diag.max(fb.diag), None)
            .map_err(pairs_error)?;
        let extra = json!({"continuity": {"tap_rms": c.tap_rms, "skin_rms": c.skin_rms, "line_rms": c.line_rms, "face_gap": c.face_gap, "face_rms": c.face_rms, "face_pairs": c.face_pairs, "marks_used": c.marks_used}});
        return Ok(Outcome {
            verified: Some(extra),
            transform: c.pose.to_rows(),
            rms: c.face_rms * fa.diag.max(fb.diag),
            iterations: c.iterations,
            pairs_used: c.face_pairs,
            ms: t1.elapsed().as_secs_f64() * 1e3,
            prepare_ms,
        });
    }
    let (r, verified) = match tuning.starts {
        None => (align(&fa, &fb, &taps, Some(&params)).map_err(pairs_error)?, None),
        Some(n) => {
            let v = align_verified(&fa, &fb, &taps, Some(&params), n).map_err(pairs_error)?;
            let alternatives: Vec<Value> = v
                .alternatives
                .iter()
                .map(|(pose, ver, score)| json!({"T": pose.to_rows(), "verification": verification_json(ver), "score": score}))
                .collect();
            let extra = json!({"verification": verification_json(&v.verification), "score": v.score, "uncertain": v.uncertain, "starts": v.starts, "alternatives": alternatives});
            (v.best, Some(extra))
        }
    };
    let ms = t1.elapsed().as_secs_f64() * 1e3;
    Ok(Outcome {
        verified,
        transform: r.pose.to_rows(),
        rms: if r.rms.is_finite() { r.rms } else { -1.0 },
        iterations: r.iterations,
        pairs_used: r.pairs_used,
        ms,
        prepare_ms,
    })
}

fn write_json(path: &Path, v: &Value) -> CliResult {
    let text =
        serde_json::to_string_pretty(v).map_err(|e| CliError::internal(format!("JSON: {e}")))?;
    std::fs::write(path, text + "\n")
        .map_err(|e| CliError::input(format!("{}: cannot write: {e}", path.display())))
}

pub fn run(a: Args) -> CliResult {
    a.tuning.validate()?;
    let text = std::fs::read_to_string(&a.pairs)
        .map_err(|e| CliError::input(format!("{}: cannot read: {e}", a.pairs.display())))?;
    let origin = a.pairs.display().to_string();
    let pairs = parse_pairs(&text, &origin)?;
    let marks = parse_marks(&text, &origin)?;
    let o = align_files(&a.a, &a.b, &pairs, &marks, &a.tuning)?;
    write_json(&a.out, &o.json("transform"))
}

/// Case directories at or below `dir` (those holding a case.json), sorted.
fn find_cases(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    if !dir.is_dir() {
        return Err(CliError::input(format!("{}: not a directory", dir.display())));
    }
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        if d.join("case.json").is_file() {
            out.push(d);
            continue;
        }
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            }
        }
    }
    out.sort();
    Ok(out)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

pub fn run_cases(a: CasesArgs) -> CliResult {
    a.tuning.validate()?;
    let cases = find_cases(&a.dir)?;
    if cases.is_empty() {
        return Err(CliError::input(format!(
            "{}: no case directories (with case.json) below it",
            a.dir.display()
        )));
    }
    let mut est = serde_json::Map::new();
    let mut times = Vec::new();
    let mut prep = Vec::new();
    let mut failed = 0;
    for dir in &cases {
        let case_json = dir.join("case.json");
        let text = std::fs::read_to_string(&case_json)
            .map_err(|e| CliError::input(format!("{}: cannot read: {e}", case_json.display())))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| CliError::input(format!("{}: not JSON: {e}", case_json.display())))?;
        let id =
            v.get("case_id").and_then(Value::as_str).map(str::to_owned).unwrap_or_else(|| {
                dir.file_name().unwrap_or_default().to_string_lossy().into_owned()
            });
        let file = |key: &str, default: &str| {
            dir.join(v.get(key).and_then(Value::as_str).unwrap_or(default))
        };
        let origin = case_json.display().to_string();
        let result = parse_pairs(&text, &origin).and_then(|pairs| {
            let marks = parse_marks(&text, &origin)?;
            let (fa, fb) = (file("fragA", "fragA.ply"), file("fragB", "fragB.ply"));
            align_files(&fa, &fb, &pairs, &marks, &a.tuning)
        });
        match result {
            Ok(o) => {
                times.push(o.ms);
                prep.push(o.prepare_ms);
                est.insert(id, o.json("T"));
            }
            Err(e) => {
                failed += 1;
                eprintln!("pharos: {id}: {e}");
                est.insert(id, Value::Null);
            }
        }
    }
    write_json(&a.out, &Value::Object(est))?;
    println!(
        "{} cases, {} failed; median alignment {:.1} ms (taps + ICP), median read + prepare {:.1} ms per case",
        cases.len(),
        failed,
        median(&mut times),
        median(&mut prep)
    );
    Ok(())
}
