//! `wobble demo`: a calibration site simulated and calibrated: a reciprocal
//! pair over sand waves with the paper's combined errors, the shared
//! seabed surface's estimate beside the truth and beside what a plane per
//! line says.

use super::summary::progress_bar;
use crate::input::read_survey;
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use wobble_calibrate::{CalibrationConfig, Parameter, ProgressEvent, SiteOptions, calibrate_site};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, line_name, simulate_site};
use wobble_survey::InstallationPatch;

/// Arguments of `wobble demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Seed of the simulation and the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Pings to simulate per line.
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Keep the simulated site here (one directory per line) instead of a temporary directory.
    #[arg(long)]
    pub keep: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The demo's seabed: 0.3 m sand waves of 25 m wavelength, crests 70° to
/// the first line, and 5 cm of roughness.
const SAND_WAVES: (f64, f64) = (0.3, 25.0);

/// `wobble demo`.
pub fn demo(args: DemoArgs) -> Result<()> {
    let start = Instant::now();
    let truth = ErrorParameters::PAPER_COMBINED;
    let line = SimConfig {
        pings: args.pings,
        errors: truth,
        sand_waves: Some(SAND_WAVES),
        sand_wave_crest_direction_rad: Some((SimConfig::default().heading_deg + 70.0).to_radians()),
        roughness_m: 0.05,
        ..SimConfig::default()
    };
    let site = simulate_site(&SiteConfig {
        seed: args.seed,
        line,
        ..SiteConfig::default()
    })?;
    let tmp;
    let dir = match &args.keep {
        Some(d) => d.clone(),
        None => {
            tmp = tempfile::tempdir().context("creating a temporary directory")?;
            tmp.path().join("site")
        }
    };
    wobble_sim::write_site(&dir, &site)?;
    // Read back, as a user's lines would be.
    let surveys = (0..site.lines.len())
        .map(|index| read_survey(&dir.join(line_name(index)), &InstallationPatch::default()))
        .collect::<Result<Vec<_>>>()?;
    println!(
        "simulated a calibration site: a reciprocal pair of {} pings each ({} soundings), EM2040-like at 20 m, \
         over {} m sand waves of {} m wavelength and 5 cm roughness, the paper's combined errors, in {}",
        args.pings,
        surveys.iter().map(|s| s.beam_count()).sum::<usize>(),
        SAND_WAVES.0,
        SAND_WAVES.1,
        dir.display()
    );
    let config = CalibrationConfig {
        seed: args.seed,
        ..CalibrationConfig::default()
    };
    let bar = progress_bar(args.quiet);
    bar.set_message("a plane per line first");
    let result = calibrate_site(&surveys, &config, &SiteOptions::default(), &mut |e| match e {
        ProgressEvent::Global { generation, of, .. } => {
            bar.set_length(of as u64);
            bar.set_position(generation as u64);
        }
        ProgressEvent::Refine { iteration, rms_m } => {
            bar.set_message(format!(
                "shared seabed surface, iteration {iteration}, RMS {rms_m:.5} m"
            ));
        }
        ProgressEvent::Stage(stage) => bar.set_message(stage.describe()),
    });
    bar.finish_and_clear();
    let result = result.context("calibrating the site")?;
    let s = &result.surface;
    println!(
        "one seabed surface shared by both lines: {} nodes of {} m, smoothing length {} m, relief {:.3} m RMS\n",
        s.nodes, s.cell_m, s.smoothing_m, s.relief_m
    );
    println!(
        "{:<18} {:>12} {:>24} {:>24} {:>5}",
        "parameter", "truth", "shared surface ± 1σ", "a plane per line ± 1σ", "unit"
    );
    let t = truth.to_all_array();
    let (site_values, plane_values) = (
        result.calibration.parameters.to_all_array(),
        result.planes.parameters.to_all_array(),
    );
    let with_sigma = |p: Parameter, v: f64, s: Option<f64>| match s {
        Some(s) => format!("{:.5} ± {:.5}", p.to_display(v), p.to_display(s)),
        None => format!("{:.5} ± n/a", p.to_display(v)),
    };
    for p in Parameter::ALL
        .into_iter()
        .filter(|p| !p.is_site() || result.calibration.solved.contains(*p) || t[p.index()] != 0.0)
    {
        let k = p.index();
        println!(
            "{:<18} {:>12.5} {:>24} {:>24} {:>5}",
            p.cli_name(),
            p.to_display(t[k]),
            with_sigma(p, site_values[k], result.calibration.sigma[k]),
            with_sigma(p, plane_values[k], result.planes.sigma[k]),
            p.display_unit()
        );
    }
    println!(
        "\nRMS about the shared surface: {:.4} m before, {:.4} m after ({:.1} s in all)",
        result.calibration.rms_before_m,
        result.calibration.rms_after_m,
        start.elapsed().as_secs_f64()
    );
    for w in &result.calibration.warnings {
        println!("warning: {w}");
    }
    println!(
        "\nover relief a plane turns the seabed into bias; lines run both ways over one seabed let a shared \
         surface follow the relief but not the wobble. Your own site: `wobble calibrate LINE1 LINE2 --joint`"
    );
    Ok(())
}
