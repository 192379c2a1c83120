//! Measures fitness throughput: `cargo xtask measure fitness-throughput [PINGS] [EVALS]`.
//! Also times a five-parameter linearisation (`linearize`, as the
//! refinement calls it: base plus five perturbations; with exact
//! derivatives and with forward differences only), and an RMS evaluation of
//! a 2000-sounding subsample (the global search's size). With
//! `LINPARTS=1`, also linearisations of parameter subsets; with
//! `ONLY_EVALS=1`, only the evaluations (for counting their instructions,
//! `docs/performance.md`).
//!
//! Rays through a sound-speed profile: `SVP=1` simulates the line with the
//! simulator's profile (10 points), `SVP=N` (N ≥ 2) with that profile
//! resampled at N points (piecewise linear, so the same rays through N − 1
//! layers, as a dense vendor profile), and `SURVEY=DIR` reads an
//! interchange directory instead of simulating (then `pings` is ignored).
use std::time::Instant;
use wobble_beam::SoundSpeedProfile;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};
use wobble_survey::Survey;

/// `profile` resampled at `points` depths from its first to its last, by
/// its own linear interpolation.
fn resampled(profile: &SoundSpeedProfile, points: usize) -> SoundSpeedProfile {
    let d = profile.depths_m();
    let (z0, z1) = (d[0], d[d.len() - 1]);
    let depths: Vec<f64> = (0..points)
        .map(|k| z0 + (z1 - z0) * k as f64 / (points - 1) as f64)
        .collect();
    let speeds = depths.iter().map(|&z| profile.speed_at(z)).collect();
    SoundSpeedProfile::new(depths, speeds).expect("valid")
}

/// The survey to measure (see the module docs).
fn survey(pings: usize) -> Survey {
    if let Some(dir) = std::env::var_os("SURVEY") {
        return wobble_survey::interchange::read_survey_dir(std::path::Path::new(&dir)).expect("reads");
    }
    let svp: usize = std::env::var("SVP").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    let sim = simulate(&SimConfig {
        pings,
        dropout_fraction: 0.0,
        svp: svp > 0,
        ..SimConfig::default()
    })
    .expect("sim");
    let survey = sim.survey;
    match survey.svp() {
        Some(profile) if svp >= 2 => Survey::new(
            survey.installation().clone(),
            survey.attitude().clone(),
            survey.navigation().clone(),
            survey.pings().to_vec(),
            Some(resampled(profile, svp)),
        )
        .expect("valid"),
        _ => survey,
    }
}

/// Times `evals` RMS evaluations of a line of `pings` pings, then the
/// linearisations and the subsample (see the module docs).
pub fn run(pings: usize, evals: usize) {
    let t = Instant::now();
    let survey = survey(pings);
    let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
    let eval = FitnessEvaluator::from_soundings(&survey, &soundings, SurfaceKind::Plane, 0.06).expect("prep");
    eprintln!(
        "setup {:.2} s, {} soundings, {}",
        t.elapsed().as_secs_f64(),
        eval.len(),
        match survey.svp() {
            Some(p) => format!("profile of {} points", p.depths_m().len()),
            None => "straight rays".into(),
        }
    );
    let p = ErrorParameters {
        latency_s: 0.01,
        roll_scale: 1.02,
        yaw_misalignment_rad: 0.03,
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
        ..Default::default()
    };
    let _ = eval.rms_m(&p);
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..evals {
        let q = ErrorParameters {
            latency_s: 0.01 + i as f64 * 1e-5,
            ..p
        };
        acc += eval.rms_m(&q);
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{} soundings x {} evals: {:.3} s, {:.1} M sounding-evals/s, {:.1} ns/sounding (checksum {acc:.6})",
        eval.len(),
        evals,
        dt,
        eval.len() as f64 * evals as f64 / dt / 1e6,
        dt / (eval.len() as f64 * evals as f64) * 1e9
    );
    if std::env::var_os("ONLY_EVALS").is_some() {
        return;
    }
    let perturbed: Vec<ErrorParameters> = [
        (1e-4, 0.0, 0.0, 0.0, 0.0),
        (0.0, 1e-6, 0.0, 0.0, 0.0),
        (0.0, 0.0, 1e-6, 0.0, 0.0),
        (0.0, 0.0, 0.0, 1e-4, 0.0),
        (0.0, 0.0, 0.0, 0.0, 1e-4),
    ]
    .iter()
    .map(|&(l, r, y, x, yy)| ErrorParameters {
        latency_s: p.latency_s + l,
        roll_scale: p.roll_scale + r,
        yaw_misalignment_rad: p.yaw_misalignment_rad + y,
        lever_arm_error_x_m: p.lever_arm_error_x_m + x,
        lever_arm_error_y_m: p.lever_arm_error_y_m + yy,
        ..Default::default()
    })
    .collect();
    let steps = [1e-4, 1e-6, 1e-6, 1e-4, 1e-4];
    let t = Instant::now();
    let runs = evals.div_ceil(5).max(1);
    let mut check = 0.0;
    for _ in 0..runs {
        check += eval.linearize(&p, &perturbed, &steps).map_or(f64::NAN, |l| l.sum_sq_m2);
    }
    let dt = t.elapsed().as_secs_f64();
    // The same with every derivative a forward difference (steps off by
    // 1e-9, so that none is recognised as exact).
    let disguised: Vec<f64> = steps.iter().map(|h| h * (1.0 + 1e-9)).collect();
    let t_fd = Instant::now();
    for _ in 0..runs {
        check += eval
            .linearize(&p, &perturbed, &disguised)
            .map_or(f64::NAN, |l| l.sum_sq_m2);
    }
    let dt_fd = t_fd.elapsed().as_secs_f64();
    println!(
        "linearize with forward differences only: {:.3} s each, {:.1} ns/sounding",
        dt_fd / runs as f64,
        dt_fd / (runs as f64 * eval.len() as f64) * 1e9
    );
    println!(
        "linearize (5 parameters) x {runs}: {:.3} s each, {:.1} ns/sounding (checksum {check:.9})",
        dt / runs as f64,
        dt / (runs as f64 * eval.len() as f64) * 1e9
    );
    // A global-search-sized evaluator: 2000 soundings spread over the line
    // (every k-th), as the calibrator's random subsample is.
    let stride = (soundings.len() / 2000).max(1);
    let subset: Vec<_> = soundings.iter().step_by(stride).take(2000).copied().collect();
    let small = FitnessEvaluator::from_soundings(&survey, &subset, SurfaceKind::Plane, 0.06).expect("prep");
    let t = Instant::now();
    let small_evals = 800;
    let mut check = 0.0;
    for i in 0..small_evals {
        let q = ErrorParameters {
            latency_s: 0.01 + i as f64 * 1e-6,
            ..p
        };
        check += small.rms_m(&q);
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{} soundings ({} transmit events) x {small_evals} evals: {:.3} s, {:.1} µs each, {:.1} ns/sounding (checksum {check:.6})",
        small.len(),
        subset
            .iter()
            .map(|s| s.ping)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        dt,
        dt / small_evals as f64 * 1e6,
        dt / (small_evals as f64 * small.len() as f64) * 1e9
    );
    if std::env::var_os("LINPARTS").is_some() {
        for (name, idx) in [
            ("none", vec![]),
            ("latency only", vec![0usize]),
            ("exact four", vec![1, 2, 3, 4]),
            ("lever x only", vec![3]),
            ("yaw only", vec![2]),
        ] {
            let pp: Vec<ErrorParameters> = idx.iter().map(|&i| perturbed[i]).collect();
            let hh: Vec<f64> = idx.iter().map(|&i| steps[i]).collect();
            let t = Instant::now();
            for _ in 0..5 {
                let _ = eval.linearize(&p, &pp, &hh);
            }
            println!(
                "{name}: {:.1} ns/sounding",
                t.elapsed().as_secs_f64() / (5.0 * eval.len() as f64) * 1e9
            );
        }
    }
}
