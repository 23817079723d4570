//! gls-core's pertinence and similarity on the demo object: the pertinent scales are the
//! feature sizes, and the prior over scales chooses which layer of the object (letters or
//! fine texture) a query finds.
use gls_core::fit::Descriptor;
use gls_core::math::Real;
use gls_core::pertinence::pertinence;
use gls_core::scales::{scale_set, Spacing};
use gls_core::similarity::{dissimilarity, scale_free};

/// The demo object (pharos_demo::analysis_object, full density): a box prior over the
/// coarse scales isolates the raised letters; one over the finest scales isolates the fine
/// egg-crate pattern, at the query's phase, letters or not (GLS.md "Dissimilarity": the detail
/// layer vs the large-scale layer of one object). Queries against every 20th point.
#[test]
fn on_the_demo_the_prior_isolates_the_letters_or_the_fine_pattern() {
    use gls_core::multiscale::MultiScale;
    use gls_core::point_set::PointSet;
    use pharos_demo::analysis_object::{
        analysis_object_with_letters, sample_parameters, AnalysisSurface, DEFAULT_POINTS,
        TEXTURE_AMPLITUDE,
    };
    let (pos, nrm, letter) = analysis_object_with_letters(DEFAULT_POINTS);
    let uv = sample_parameters(DEFAULT_POINTS);
    let set = PointSet::new(pos, nrm).unwrap();
    let tmin = gls_core::scales::default_scales(&set).unwrap()[0];
    let scales =
        gls_core::scales::scale_set(tmin, 10.0 * tmin, 20, gls_core::scales::Spacing::Geometric)
            .unwrap();
    let ms = MultiScale::new(&set);
    let candidates: Vec<usize> = (0..DEFAULT_POINTS).step_by(20).collect();
    let surface = AnalysisSurface::new();
    let phase = |i: usize| surface.texture(uv[i].0, uv[i].1).0 / TEXTURE_AMPLITUDE;
    // D from `q` to the candidates over the scales [lo, hi]; the `frac` lowest selected.
    let select = |q: usize, lo: usize, hi: usize, frac: f64| -> Vec<usize> {
        let sub: Vec<Real> = scales[lo..=hi].to_vec();
        let h = vec![1.0 / sub.len() as Real; sub.len()];
        let tri = |rows: &[Descriptor<3>]| rows.iter().map(scale_free).collect::<Vec<_>>();
        let p = tri(&ms.evaluate_points(&[q], &sub));
        let rows = ms.evaluate_points(&candidates, &sub);
        let mut d: Vec<(Real, usize)> = candidates
            .iter()
            .enumerate()
            .map(|(r, &i)| {
                (dissimilarity(&p, &tri(&rows[r * sub.len()..(r + 1) * sub.len()]), &h), i)
            })
            .filter(|(d, _)| d.is_finite())
            .collect();
        d.sort_by(|a, b| a.0.total_cmp(&b.0));
        d.truncate((frac * candidates.len() as f64) as usize);
        d.into_iter().map(|(_, i)| i).collect()
    };
    let share = |sel: &[usize], f: &dyn Fn(usize) -> bool| {
        sel.iter().filter(|&&i| f(i)).count() as f64 / sel.len() as f64
    };
    let on_letter = |i: usize| letter[i] > 0.5;
    let base_rate = share(&candidates, &on_letter);

    // Coarse prior (t ≥ 0.03, stroke-sized), from a point on the top of a letter.
    let q = (0..DEFAULT_POINTS).find(|&i| letter[i] == 1.0).unwrap();
    let lo = scales.iter().position(|&t| t >= 0.03).unwrap();
    let sel = select(q, lo, 19, base_rate);
    let precision = share(&sel, &on_letter);
    println!("coarse prior [{:.4}, {:.4}] from point {q}: {} selected, {:.1}% on letters (base rate {:.1}%)",
        scales[lo], scales[19], sel.len(), 100.0 * precision, 100.0 * base_rate);
    assert!(precision > 0.9, "coarse prior: only {precision} of the selection is on letters");

    // Fine prior (the 4 smallest scales), from a texture peak away from the letters.
    let q = (0..DEFAULT_POINTS)
        .filter(|&i| letter[i] == 0.0)
        .max_by(|&a, &b| phase(a).total_cmp(&phase(b)))
        .unwrap();
    let sel = select(q, 0, 3, 0.05);
    let same_phase = share(&sel, &|i| phase(i) > 0.5);
    let letters = share(&sel, &on_letter);
    let span = sel.iter().map(|&i| uv[i].0).fold(Real::NEG_INFINITY, Real::max)
        - sel.iter().map(|&i| uv[i].0).fold(Real::INFINITY, Real::min);
    println!("fine prior [{:.4}, {:.4}] from point {q}: {} selected, {:.1}% at the query's texture phase, {:.1}% on letters, u span {span:.2}",
        scales[0], scales[3], sel.len(), 100.0 * same_phase, 100.0 * letters);
    assert!(same_phase > 0.9, "fine prior: only {same_phase} at the texture peak phase");
    assert!(
        letters > 0.02 && span > 2.0,
        "fine prior: the pattern is not found all over ({letters}, {span})"
    );
}

/// The demo object (full density, 20 scales from the 15-neighbour scale to 10 times it): off
/// the letters, the strongest pertinent scale is that of the fine texture (bumps 0.0125
/// across); on the letters' tops, that of the strokes (0.024 wide at the top, 0.048 at the foot).
#[test]
fn on_the_demo_the_strongest_pertinent_scale_is_the_feature_size() {
    use gls_core::multiscale::MultiScale;
    use gls_core::point_set::PointSet;
    use pharos_demo::analysis_object::{analysis_object_with_letters, DEFAULT_POINTS};
    let (pos, nrm, letter) = analysis_object_with_letters(DEFAULT_POINTS);
    let set = PointSet::new(pos, nrm).unwrap();
    let tmin = gls_core::scales::default_scales(&set).unwrap()[0];
    let scales = scale_set(tmin, 10.0 * tmin, 20, Spacing::Geometric).unwrap();
    let ms = MultiScale::new(&set);
    let points: Vec<usize> = (0..DEFAULT_POINTS).step_by(50).collect();
    let rows = ms.evaluate_points(&points, &scales);
    let (mut base, mut base_hit, mut top, mut top_hit) = (0, 0, 0, 0);
    for (r, &i) in points.iter().enumerate() {
        let v: Vec<Real> = rows[r * 20..(r + 1) * 20].iter().map(|d| d.v).collect();
        let best = pertinence(&scales, &v).scales.first().map(|p| p.t);
        if letter[i] == 0.0 {
            base += 1;
            base_hit += usize::from(best.is_some_and(|t| (0.008..=0.014).contains(&t)));
        } else if letter[i] == 1.0 {
            top += 1;
            top_hit += usize::from(best.is_some_and(|t| (0.017..=0.046).contains(&t)));
        }
    }
    let (fb, ft) = (base_hit as Real / base as Real, top_hit as Real / top as Real);
    println!("texture scale off the letters: {:.1}% of {base}; stroke scale on letter tops: {:.1}% of {top}", 100.0 * fb, 100.0 * ft);
    assert!(fb > 0.6 && ft > 0.5, "{fb} {ft}");
}
