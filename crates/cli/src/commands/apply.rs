//! `wobble apply`: corrected soundings from a calibration.

use crate::input::read_survey_head;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use wobble_calibrate::apply_calibration;
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, interchange};

/// Output formats of `wobble apply`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SoundingFormat {
    /// CSV with header: ping,beam,north_m,east_m,depth_m.
    Csv,
    /// ASCII XYZ: east north depth, space separated (GIS x = east, y = north).
    Xyz,
}

/// Arguments of `wobble apply`.
#[derive(Args, Debug)]
pub struct ApplyArgs {
    /// Input: an interchange directory, a .wbs survey, or a Kongsberg .all/.kmall or GSF file.
    pub input: PathBuf,
    /// calibration.json to apply.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Output file of corrected soundings.
    #[arg(long)]
    pub out: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SoundingFormat::Csv)]
    pub format: SoundingFormat,
    /// Receive head of a vendor file with several (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..))]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

/// `wobble apply`.
pub fn apply(args: ApplyArgs) -> Result<()> {
    let survey = read_survey_head(&args.input, args.head, &args.installation.patch()?)?;
    let doc = CalibrationDocument::read(&args.calibration)?;
    let params = ErrorParameters::from(doc.parameters);
    let (soundings, skipped) = apply_calibration(&survey, &params);
    if soundings.is_empty() {
        bail!("no sounding could be corrected");
    }
    let mut text = String::with_capacity(soundings.len() * 48);
    match args.format {
        SoundingFormat::Csv => {
            text.push_str("ping,beam,north_m,east_m,depth_m\n");
            for s in &soundings {
                text.push_str(&format!(
                    "{},{},{:.4},{:.4},{:.4}\n",
                    s.ping, s.beam, s.north_m, s.east_m, s.depth_m
                ));
            }
        }
        SoundingFormat::Xyz => {
            for s in &soundings {
                text.push_str(&format!("{:.4} {:.4} {:.4}\n", s.east_m, s.north_m, s.depth_m));
            }
        }
    }
    interchange::write_atomically(&args.out, text.as_bytes())
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} corrected soundings to {}",
        soundings.len(),
        args.out.display()
    );
    if skipped > 0 {
        eprintln!(
            "warning: {skipped} soundings could not be corrected (outside the attitude record or no geometric solution)"
        );
    }
    Ok(())
}
