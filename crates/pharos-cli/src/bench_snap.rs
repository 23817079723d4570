//! `pharos bench snap`: the tangible mode's magnet (pharos_registration::snap) from random hand
//! poses near the known solution: B turned by up to `--deg` degrees about a random axis
//! through its centre and moved by up to `--shift` of the larger diagonal in a random
//! direction (both uniform), `--draws` poses per pair. A draw counts as *snapped right* when a
//! snap is offered within 2° and 1 % of the diagonal of the solution, *snapped wrong* when
//! one is offered elsewhere, *no snap* otherwise. Pairs: the demo statue's touching fragments
//! (the points of `pharos demo reassembly`), or the benchmark cases below `--cases DIR`
//! (case.json with fragA, fragB, gt, diag, fragB_centroid).
use crate::error::{CliError, CliResult};
use crate::input::read_cloud;
use gls_core::linalg::{normalized, scale, V3};
use gls_core::rng::SplitMix64;
use pharos_demo::reassembly_scene::{reassembly_fragment, FRAGMENTS};
use pharos_registration::{snap, verify, Fragment, IcpParams, Rigid, DEFAULT_MAX_POINTS};
use serde_json::Value;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Hand poses per pair.
    #[arg(long, default_value_t = 20)]
    draws: usize,
    /// Largest turn of a hand pose from the solution (degrees).
    #[arg(long, default_value_t = 10.0)]
    deg: f64,
    /// Largest shift of B's centre, as a share of the larger diagonal.
    #[arg(long, default_value_t = 0.05)]
    shift: f64,
    /// Points per demo fragment.
    #[arg(long, default_value_t = 60_000)]
    points: usize,
    /// Benchmark cases (directories with case.json) instead of the demo statue.
    #[arg(long)]
    cases: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

struct Pair {
    name: String,
    a: Fragment,
    b: Fragment,
    truth: Rigid,
    centre_b: V3,
    diag: f64,
}

fn demo_pairs(points: usize) -> Vec<Pair> {
    let frags: Vec<_> = (0..FRAGMENTS).filter_map(|i| reassembly_fragment(i, points)).collect();
    let prepared: Vec<Fragment> = frags
        .iter()
        .map(|f| {
            Fragment::new(&f.positions, &f.normals, DEFAULT_MAX_POINTS).expect("demo fragment")
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..frags.len() {
        for j in i + 1..frags.len() {
            let truth = frags[i].reference_pose.inverse().compose(&frags[j].reference_pose);
            let (a, b) = (&prepared[i], &prepared[j]);
            let p = IcpParams::defaults_for(a, b);
            // touching at the solution: a share of B against A
            let contact = verify(a, b, &truth, p.d_t, p.o_t, 2000).contact;
            if contact < 0.02 {
                continue;
            }
            out.push(Pair {
                name: format!("{}-{}", frags[i].id, frags[j].id),
                a: a.clone(),
                b: b.clone(),
                truth,
                centre_b: b.centroid(),
                diag: a.diag.max(b.diag),
            });
        }
    }
    out
}

fn case_pairs(dir: &std::path::Path) -> Result<Vec<Pair>, CliError> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| CliError::input(format!("{}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("case.json").is_file())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for d in dirs {
        let text = std::fs::read_to_string(d.join("case.json"))
            .map_err(|e| CliError::input(format!("{}: {e}", d.display())))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| CliError::input(format!("{}/case.json: {e}", d.display())))?;
        let nums = |k: &str| -> Vec<f64> {
            let mut out = Vec::new();
            fn flat(v: &Value, out: &mut Vec<f64>) {
                match v {
                    Value::Array(a) => a.iter().for_each(|x| flat(x, out)),
                    Value::Number(n) => out.extend(n.as_f64()),
                    _ => {}
                }
            }
            flat(&v[k], &mut out);
            out
        };
        let truth = Rigid::from_row_major(&nums("gt"))
            .map_err(|e| CliError::input(format!("{}: gt: {e}", d.display())))?;
        let c = nums("fragB_centroid");
        let file = |k: &str, dflt: &str| d.join(v.get(k).and_then(Value::as_str).unwrap_or(dflt));
        let read = |p: PathBuf| -> Result<Fragment, CliError> {
            let cloud = read_cloud(&p, 3)?;
            Fragment::from_flat(&cloud.positions, cloud.normals.as_deref(), DEFAULT_MAX_POINTS)
                .map_err(|e| CliError::input(format!("{}: {e}", p.display())))
        };
        let (a, b) = (read(file("fragA", "fragA.ply"))?, read(file("fragB", "fragB.ply"))?);
        if c.len() != 3 {
            return Err(CliError::input(format!("{}: fragB_centroid", d.display())));
        }
        let diag = v["diag"].as_f64().unwrap_or(a.diag.max(b.diag));
        out.push(Pair {
            name: d.file_name().unwrap_or_default().to_string_lossy().into_owned(),
            a,
            b,
            truth,
            centre_b: [c[0], c[1], c[2]],
            diag,
        });
    }
    Ok(out)
}

fn unit(rng: &mut SplitMix64) -> V3 {
    loop {
        let v = [0, 1, 2].map(|_| 2.0 * rng.next_f64() - 1.0);
        if let Some(n) = normalized(&v) {
            return n;
        }
    }
}

pub fn run(a: Args) -> CliResult {
    if a.draws == 0 || !(a.deg >= 0.0) || !(a.shift >= 0.0) {
        return Err(CliError::input("--draws > 0, --deg and --shift ≥ 0"));
    }
    let pairs = match &a.cases {
        Some(dir) => case_pairs(dir)?,
        None => demo_pairs(a.points),
    };
    if pairs.is_empty() {
        return Err(CliError::input("no pairs to snap"));
    }
    let mut rng = SplitMix64::new(a.seed);
    println!(
        "hand poses within {:.0}° and {:.0} % of the diagonal of the solution, {} per pair",
        a.deg,
        100.0 * a.shift,
        a.draws
    );
    println!("{:<28} {:>8} {:>8} {:>8} {:>10}", "pair", "right", "wrong", "no snap", "median ms");
    let (mut right, mut wrong, mut none) = (0, 0, 0);
    let mut all_ms = Vec::new();
    for p in &pairs {
        let (mut r, mut w, mut n) = (0, 0, 0);
        let mut ms = Vec::new();
        for _ in 0..a.draws {
            let c = p.truth.apply(&p.centre_b);
            let turn = Rigid::from_rotation_vector(scale(
                &unit(&mut rng),
                (a.deg * rng.next_f64()).to_radians(),
            ));
            let about =
                Rigid::translation(c).compose(&turn).compose(&Rigid::translation(scale(&c, -1.0)));
            let shift =
                Rigid::translation(scale(&unit(&mut rng), a.shift * rng.next_f64() * p.diag));
            let hand = shift.compose(&about).compose(&p.truth);
            let t0 = Instant::now();
            let s = snap(&p.a, &p.b, &hand, None);
            ms.push(t0.elapsed().as_secs_f64() * 1000.0);
            let rot = s.pose.rotation_angle_to(&p.truth).to_degrees();
            let tr = s.pose.displacement_at(&p.truth, &p.centre_b) / p.diag * 100.0;
            match (s.snapped, rot < 2.0 && tr < 1.0) {
                (true, true) => r += 1,
                (true, false) => w += 1,
                (false, _) => n += 1,
            }
        }
        ms.sort_by(f64::total_cmp);
        println!("{:<28} {:>8} {:>8} {:>8} {:>10.1}", p.name, r, w, n, ms[ms.len() / 2]);
        (right, wrong, none) = (right + r, wrong + w, none + n);
        all_ms.extend(ms);
    }
    all_ms.sort_by(f64::total_cmp);
    let total = (right + wrong + none) as f64;
    println!(
        "all {} pairs: snapped right {:.1} %, snapped wrong {:.1} %, no snap {:.1} %; median snap {:.1} ms",
        pairs.len(),
        100.0 * right as f64 / total,
        100.0 * wrong as f64 / total,
        100.0 * none as f64 / total,
        all_ms[all_ms.len() / 2]
    );
    Ok(())
}
