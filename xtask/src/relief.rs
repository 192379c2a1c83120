//! The relief tables of `docs/results.md`: calibration over seabeds with
//! relief, one line with a plane, a reciprocal pair with a plane per line,
//! and sites of two and three lines with one shared seabed surface; the
//! flat control; and the coverage of the reported σ over random relief
//! sites.

use anyhow::Result;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::time::Instant;
use wobble_calibrate::{Calibration, CalibrationConfig, SiteOptions, calibrate, calibrate_site};
use wobble_motion::ErrorParameters;
use wobble_sim::{BankConfig, SimConfig, SiteConfig, SitePattern, simulate_site};
use wobble_survey::Survey;

/// A seabed of the relief table, as simulator options on a line template.
struct Case {
    name: &'static str,
    apply: fn(&mut SimConfig),
}

const CASES: [Case; 5] = [
    Case {
        name: "0.3 m sand waves (25 m), crests 70° to the track, + 5 cm roughness",
        apply: |c| {
            c.sand_waves = Some((0.3, 25.0));
            c.sand_wave_crest_direction_rad = Some((c.heading_deg + 70.0).to_radians());
            c.roughness_m = 0.05;
        },
    },
    Case {
        name: "0.3 m sand waves (25 m), crests 30° to the track, + 5 cm roughness",
        apply: |c| {
            c.sand_waves = Some((0.3, 25.0));
            c.sand_wave_crest_direction_rad = Some((c.heading_deg + 30.0).to_radians());
            c.roughness_m = 0.05;
        },
    },
    Case {
        name: "0.1 m roughness (4–40 m wavelengths)",
        apply: |c| c.roughness_m = 0.1,
    },
    Case {
        name: "a bank 1 m high, 60 m wide",
        apply: |c| {
            c.bank = Some(BankConfig {
                height_m: 1.0,
                width_m: 60.0,
                crest_direction_rad: None,
            })
        },
    },
    Case {
        name: "flat (control)",
        apply: |_| {},
    },
];

/// What is calibrated and how.
#[derive(Clone, Copy)]
enum Method {
    OneLinePlane,
    PairPlanes,
    PairSurface,
    ThreeLinesSurface,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Self::OneLinePlane => "1 line, plane",
            Self::PairPlanes => "reciprocal pair, a plane per line",
            Self::PairSurface => "reciprocal pair, shared surface",
            Self::ThreeLinesSurface => "3 lines (pair + crossing), shared surface",
        }
    }
}

/// Display units: ms, ×10⁻³, °, cm, cm; in `ErrorParameters::to_array`'s order.
const SCALE: [f64; 5] = [1e3, 1e3, 180.0 / std::f64::consts::PI, 100.0, 100.0];
const HEADERS: &str = "latency (ms) | roll scale (×10⁻³) | yaw (°) | lever x (cm) | lever y (cm)";

fn site(line: &SimConfig, pattern: SitePattern, lines: usize, seed: u64) -> Result<Vec<Survey>> {
    let site = simulate_site(&SiteConfig {
        pattern,
        lines,
        seed,
        line: line.clone(),
        ..SiteConfig::default()
    })?;
    Ok(site.lines.into_iter().map(|s| s.survey).collect())
}

/// The estimate of `method` on the three-line site `lines` (headings h,
/// h + 90°, h + 180°): one line is the first, the reciprocal pair the first
/// and third, so every method sees the same seabed, motion and noise.
fn estimate(method: Method, lines: &[Survey]) -> Result<Calibration> {
    let config = CalibrationConfig::default();
    let pair = [lines[0].clone(), lines[2].clone()];
    Ok(match method {
        Method::OneLinePlane => calibrate(&lines[0], &config, &mut |_| {})?,
        Method::PairPlanes => wobble_calibrate::calibrate_joint(&pair, &config, &mut |_| {})?.joint,
        Method::PairSurface => calibrate_site(&pair, &config, &SiteOptions::default(), &mut |_| {})?.calibration,
        Method::ThreeLinesSurface => calibrate_site(lines, &config, &SiteOptions::default(), &mut |_| {})?.calibration,
    })
}

/// Writes the relief sections into `md`.
pub fn write(
    md: &mut String,
    realisations: u64,
    pings: usize,
    coverage_sites: usize,
    coverage_pings: usize,
) -> Result<()> {
    let started = Instant::now();
    let truth = ErrorParameters::PAPER_COMBINED;
    writeln!(
        md,
        "## Relief — a plane against one seabed surface shared by the lines of a site\n"
    )?;
    writeln!(
        md,
        "The combined errors over seabeds with relief, {realisations} realisations each (site seeds 1…{realisations}; \
         motion, noise and the seabed's random parts differ), {pings} pings per line (EM2040-like, 20 m). Lines of a \
         site run through one centre: three lines at headings 30°, 120° and 210° (the `cross` pattern): one line is the first, the reciprocal pair the first and the third, so every calibration sees the same seabed, motion and noise. \
         RMS error against the truth over the realisations, and in brackets the RMS of (estimate − truth)/σ \
         (1 expected when σ is honest). \"shared surface\" is `wobble calibrate L1 L2 --joint` (`calibrate_site`: \
         a regularised grid surface estimated with the errors, its smoothing length from the noise ladder).\n"
    )?;
    writeln!(md, "| seabed | calibration | {HEADERS} |")?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for case in &CASES {
        let mut line = SimConfig {
            pings,
            errors: truth,
            ..SimConfig::default()
        };
        (case.apply)(&mut line);
        let methods = [
            Method::OneLinePlane,
            Method::PairPlanes,
            Method::PairSurface,
            Method::ThreeLinesSurface,
        ];
        let mut sq = [[0.0; 5]; 4];
        let mut z2 = [[0.0; 5]; 4];
        for seed in 1..=realisations {
            let lines = site(&line, SitePattern::Cross, 3, seed)?;
            for (m, &method) in methods.iter().enumerate() {
                let cal = estimate(method, &lines)?;
                let (e, t) = (cal.parameters.to_array(), truth.to_array());
                for k in 0..5 {
                    sq[m][k] += (e[k] - t[k]).powi(2);
                    z2[m][k] += ((e[k] - t[k]) / cal.sigma[k].unwrap_or(f64::NAN)).powi(2);
                }
            }
        }
        let n = realisations.max(1) as f64;
        for (m, method) in methods.iter().enumerate() {
            let cells: Vec<String> = (0..5)
                .map(|k| format!("{:.3} ({:.1})", (sq[m][k] / n).sqrt() * SCALE[k], (z2[m][k] / n).sqrt()))
                .collect();
            writeln!(md, "| {} | {} | {} |", case.name, method.name(), cells.join(" | "))?;
        }
        eprintln!("relief: {} done ({:.0} s)", case.name, started.elapsed().as_secs_f64());
    }
    writeln!(md)?;
    coverage(md, coverage_sites, coverage_pings)?;
    writeln!(md, "Relief sections: {:.0} s.\n", started.elapsed().as_secs_f64())?;
    Ok(())
}

/// Random relief sites with random errors: how often the truth is within
/// 1σ and 2σ of the site estimate.
fn coverage(md: &mut String, sites: usize, pings: usize) -> Result<()> {
    writeln!(md, "## Honest uncertainties over relief — {sites} random sites\n")?;
    writeln!(
        md,
        "Each site: a random seabed (sand waves 0.1–0.4 m of 15–40 m wavelength with random crests and 0–5 cm \
         roughness, or 0.05–0.15 m roughness, or a bank 0.5–1.5 m high and 40–80 m wide, or flat), random errors \
         (latency ±20 ms, roll scale 0.98–1.02, yaw ±3°, lever arms ±1 m), a reciprocal pair or three lines, \
         {pings} pings per line; calibrated with the shared surface. Random draws from seed 2024.\n"
    )?;
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut within = [[0usize; 2]; 5];
    let mut z2 = [0.0; 5];
    let mut done = 0;
    for index in 0..sites {
        let errors = ErrorParameters {
            latency_s: rng.random_range(-0.02..0.02),
            roll_scale: rng.random_range(0.98..1.02),
            yaw_misalignment_rad: rng.random_range(-3f64..3.0).to_radians(),
            lever_arm_error_x_m: rng.random_range(-1.0..1.0),
            lever_arm_error_y_m: rng.random_range(-1.0..1.0),
            ..ErrorParameters::NONE
        };
        let mut line = SimConfig {
            pings,
            errors,
            heading_deg: rng.random_range(0.0..360.0),
            ..SimConfig::default()
        };
        match rng.random_range(0..4) {
            0 => {
                line.sand_waves = Some((rng.random_range(0.1..0.4), rng.random_range(15.0..40.0)));
                line.sand_wave_crest_direction_rad = Some(rng.random_range(0.0..std::f64::consts::PI));
                line.roughness_m = rng.random_range(0.0..0.05);
            }
            1 => line.roughness_m = rng.random_range(0.05..0.15),
            2 => {
                line.bank = Some(BankConfig {
                    height_m: rng.random_range(0.5..1.5),
                    width_m: rng.random_range(40.0..80.0),
                    crest_direction_rad: Some(rng.random_range(0.0..std::f64::consts::PI)),
                })
            }
            _ => {}
        }
        let (pattern, count) = if rng.random::<bool>() {
            (SitePattern::Reciprocal, 2)
        } else {
            (SitePattern::Cross, 3)
        };
        let seed = 5000 + index as u64;
        let lines = site(&line, pattern, count, seed)?;
        let cal = calibrate_site(
            &lines,
            &CalibrationConfig::default(),
            &SiteOptions::default(),
            &mut |_| {},
        )?
        .calibration;
        let (e, t) = (cal.parameters.to_array(), errors.to_array());
        for k in 0..5 {
            let z = (e[k] - t[k]) / cal.sigma[k].unwrap_or(f64::NAN);
            within[k][0] += usize::from(z.abs() <= 1.0);
            within[k][1] += usize::from(z.abs() <= 2.0);
            z2[k] += z * z;
        }
        done += 1;
        eprintln!("coverage: site {done}/{sites}");
    }
    writeln!(
        md,
        "| parameter | within 1σ (68 % expected) | within 2σ (95 % expected) | RMS of (estimate − truth)/σ (1 expected) |"
    )?;
    writeln!(md, "|---|---|---|---|")?;
    let names = [
        "latency",
        "roll scale",
        "yaw misalignment",
        "lever arm x",
        "lever arm y",
    ];
    for k in 0..5 {
        let pct = |c: usize| 100.0 * c as f64 / done.max(1) as f64;
        writeln!(
            md,
            "| {} | {}/{done} ({:.0} %) | {}/{done} ({:.0} %) | {:.2} |",
            names[k],
            within[k][0],
            pct(within[k][0]),
            within[k][1],
            pct(within[k][1]),
            (z2[k] / done.max(1) as f64).sqrt()
        )?;
    }
    writeln!(md)?;
    Ok(())
}
