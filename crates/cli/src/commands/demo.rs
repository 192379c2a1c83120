//! `wobble demo`: the paper's combined case simulated and calibrated.

use super::summary::{print_summary, run_with_progress};
use crate::input::read_survey;
use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use wobble_calibrate::CalibrationConfig;
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate as run_simulation};
use wobble_survey::InstallationPatch;
use wobble_survey::interchange;

/// Arguments of `wobble demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Seed of the simulation and the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Pings to simulate.
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Keep the simulated survey here instead of a temporary directory.
    #[arg(long)]
    pub keep: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `wobble demo`: the paper's combined case (1.02, 10 ms, 2°, 0.5 m, 0.5 m).
pub fn demo(args: DemoArgs) -> Result<()> {
    let start = Instant::now();
    let truth = ErrorParameters::PAPER_COMBINED;
    let sim = run_simulation(&SimConfig {
        seed: args.seed,
        pings: args.pings,
        errors: truth,
        ..SimConfig::default()
    })?;
    let tmp;
    let dir = match &args.keep {
        Some(d) => d.clone(),
        None => {
            tmp = tempfile::tempdir().context("creating a temporary directory")?;
            tmp.path().join("combined")
        }
    };
    interchange::write_survey_dir(&dir, &sim.survey, Some(&sim.truth))?;
    println!(
        "simulated the paper's combined case: {} pings, {} soundings, EM2040-like at 20 m, in {}",
        sim.survey.pings().len(),
        sim.survey.beam_count(),
        dir.display()
    );
    let survey = read_survey(&dir, &InstallationPatch::default())?;
    let config = CalibrationConfig {
        seed: args.seed,
        ..CalibrationConfig::default()
    };
    let cal = run_with_progress(survey, &config, args.quiet)?;
    print_summary(&cal, Some(&truth), start.elapsed().as_secs_f64());
    Ok(())
}
