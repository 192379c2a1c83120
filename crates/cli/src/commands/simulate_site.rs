//! `wobble simulate-site`: a calibration site (several lines through one
//! centre over one seabed) into one interchange directory per line.

use super::simulate::LineArgs;
use crate::input::print_warnings;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use wobble_app::SiteSimulationOptions;
use wobble_sim::SitePattern;

/// Site patterns on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PatternArg {
    /// One track run both ways: h, h+180°, h, …
    Reciprocal,
    /// Two crossing tracks run both ways: h, h+90°, h+180°, h+270°, …
    Cross,
    /// N lines spread evenly over 180°.
    Star,
}

/// Arguments of `wobble simulate-site`.
#[derive(Args, Debug)]
#[command(
    allow_negative_numbers = true,
    after_help = "On a site --seed is the site's (each line's seed is drawn from it), --heading-deg the \
                  first line's, --line-centre the point every line passes at its middle ping (default: \
                  the origin), and the seabed options make one seabed for every line."
)]
pub struct SimulateSiteArgs {
    /// Output directory: OUTDIR/line1, OUTDIR/line2, … (interchange directories, each with its
    /// own truth.json) and OUTDIR/truth.json for the whole site.
    pub outdir: PathBuf,
    /// How the lines are laid out (all through --line-centre, default the origin).
    #[arg(long, value_enum, default_value_t = PatternArg::Reciprocal)]
    pub pattern: PatternArg,
    /// Number of lines.
    #[arg(long, default_value_t = SiteSimulationOptions::default().lines)]
    pub lines: usize,
    /// Seconds between one line's last attitude record and the next line's first.
    #[arg(long, default_value_t = SiteSimulationOptions::default().turn_s)]
    pub turn_s: f64,
    /// The lines' options (see the note after the options).
    #[command(flatten)]
    pub line: LineArgs,
}

/// `wobble simulate-site`.
pub fn simulate_site(args: SimulateSiteArgs) -> Result<()> {
    let options = SiteSimulationOptions {
        pattern: match args.pattern {
            PatternArg::Reciprocal => SitePattern::Reciprocal,
            PatternArg::Cross => SitePattern::Cross,
            PatternArg::Star => SitePattern::Star,
        },
        lines: args.lines,
        turn_s: args.turn_s,
        line: args.line.options()?,
    };
    let run = options.config()?;
    print_warnings(&run.warnings);
    let site = run.simulate(&args.outdir)?;
    let headings: Vec<String> = site
        .line_configs
        .iter()
        .map(|c| format!("{:.0}°", c.heading_deg))
        .collect();
    println!(
        "wrote {}: {} {} lines (headings {}), {} soundings, one seabed; truth.json for the site",
        args.outdir.display(),
        site.lines.len(),
        run.config.pattern.name(),
        headings.join(", "),
        site.lines.iter().map(|s| s.survey.beam_count()).sum::<usize>()
    );
    Ok(())
}
