//! Writes a report for a simulated line: simulate with injected wobble
//! errors, calibrate, apply, report.
//!
//! ```text
//! cargo run --release -p wobble-report --example demo_report -- [OUT_DIR] \
//!     [--case combined|none|sand|rough] [--pings N] [--seed S] [--resolution M]
//!     [--ve EXAGGERATION] [--sun-elevation DEG] [--sun-azimuth DEG]
//! ```
//!
//! Without `OUT_DIR`, the report goes to `wobble-demo-report` in the
//! temporary directory (so that CI can run it with no arguments).

use std::path::PathBuf;
use std::time::Instant;
use wobble_calibrate::{CalibrationConfig, CorrectedSounding, apply_calibration, calibrate};
use wobble_motion::ErrorParameters;
use wobble_report::{KeyedSounding, ReportInput, ReportOptions, write_report};
use wobble_sim::{SimConfig, simulate};

fn keyed(s: &[CorrectedSounding]) -> Vec<KeyedSounding> {
    s.iter()
        .map(|s| KeyedSounding {
            ping: s.ping,
            beam: s.beam,
            north_m: s.north_m,
            east_m: s.east_m,
            depth_m: s.depth_m,
        })
        .collect()
}

fn combined() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let mut dir: Option<PathBuf> = None;
    let (mut case, mut pings, mut seed, mut resolution) = ("combined".to_string(), 300usize, 7u64, None);
    let mut options = ReportOptions::default();
    let mut k = 1;
    while k < args.len() {
        let value = |k: usize| -> Result<&str, String> {
            args.get(k + 1)
                .map(String::as_str)
                .ok_or_else(|| format!("{} needs a value", args[k]))
        };
        match args[k].as_str() {
            "--case" => {
                case = value(k)?.to_string();
                k += 1;
            }
            "--pings" => {
                pings = value(k)?.parse()?;
                k += 1;
            }
            "--seed" => {
                seed = value(k)?.parse()?;
                k += 1;
            }
            "--resolution" => {
                resolution = Some(value(k)?.parse::<f64>()?);
                k += 1;
            }
            "--ve" => {
                options.vertical_exaggeration = Some(value(k)?.parse()?);
                k += 1;
            }
            "--sun-elevation" => {
                options.sun_elevation_deg = value(k)?.parse()?;
                k += 1;
            }
            "--sun-azimuth" => {
                options.sun_azimuth_deg = Some(value(k)?.parse()?);
                k += 1;
            }
            "-h" | "--help" => {
                println!(
                    "usage: demo_report [OUT_DIR] [--case combined|none|sand|rough] [--pings N] [--seed S] [--resolution M] [--ve X] [--sun-elevation DEG] [--sun-azimuth DEG]"
                );
                return Ok(());
            }
            other if dir.is_none() && !other.starts_with('-') => dir = Some(other.into()),
            other => return Err(format!("unexpected argument `{other}`").into()),
        }
        k += 1;
    }
    let dir = dir.unwrap_or_else(|| std::env::temp_dir().join("wobble-demo-report"));
    let mut config = SimConfig {
        pings,
        seed,
        errors: combined(),
        ..SimConfig::default()
    };
    match case.as_str() {
        "combined" => {}
        "none" => config.errors = ErrorParameters::NONE,
        "sand" => config.sand_waves = Some((0.3, 25.0)),
        "rough" => config.roughness_m = 0.2,
        other => return Err(format!("unknown case `{other}`").into()),
    }
    let t = Instant::now();
    let sim = simulate(&config)?;
    let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {})?;
    println!(
        "calibrated in {:.1} s: latency {:.2} ms, roll scale {:.5}, yaw {:.3}°, lever arms {:.3} m, {:.3} m; rms {:.4} → {:.4} m",
        t.elapsed().as_secs_f64(),
        cal.parameters.latency_s * 1e3,
        cal.parameters.roll_scale,
        cal.parameters.yaw_misalignment_rad.to_degrees(),
        cal.parameters.lever_arm_error_x_m,
        cal.parameters.lever_arm_error_y_m,
        cal.rms_before_m,
        cal.rms_after_m
    );
    let (before, _) = apply_calibration(&sim.survey, &ErrorParameters::NONE);
    let (after, _) = apply_calibration(&sim.survey, &cal.parameters);
    let truth: Vec<f64> = sim.true_soundings.iter().map(|p| p[2]).collect();
    let mut input = ReportInput::from_survey(&sim.survey, &keyed(&before), &keyed(&after), Some(&truth))?;
    input.set_calibration(&cal.to_document());
    input.title = format!("simulated EM2040 line, case {case}, {pings} pings, seed {seed}");
    input.command_line = args.join(" ");
    options.resolution_m = resolution;
    let summary = write_report(&dir, &input, &options)?;
    println!(
        "wrote {} ({}×{} cells of {} m): cell std max {:.4} → {:.4} m ({:+.1} %), mean {:.4} → {:.4} m ({:+.1} %), ripple {:.3e} → {:.3e} m² ({:+.1} %)",
        dir.join("report.html").display(),
        summary.grid_nx,
        summary.grid_ny,
        summary.resolution_m,
        summary.cell_std_before.max_m,
        summary.cell_std_after.max_m,
        summary.cell_std_max_change_percent,
        summary.cell_std_before.mean_m,
        summary.cell_std_after.mean_m,
        summary.cell_std_mean_change_percent,
        summary.ripple_energy_before_m2,
        summary.ripple_energy_after_m2,
        summary.ripple_energy_change_percent
    );
    Ok(())
}
