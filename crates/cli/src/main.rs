//! `wobble`: calibrate multibeam wobble errors (roll scale, latency, yaw
//! misalignment, lever arms) from the flatness of the seabed.
//!
//! The command-line face of the workspace: argument parsing, progress bars,
//! human output. May use every wobble crate; holds no algorithms of its own.

mod batch;
mod commands;
mod input;
mod inspect;
mod memory;
mod pipe;
mod report;
mod timings;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Automatic calibration of motion-sensor integration errors ("wobble") in
/// multibeam bathymetry.
#[derive(Parser, Debug)]
#[command(name = "wobble", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate the paper's combined case, calibrate it and print the truth beside the estimate.
    Demo(commands::DemoArgs),
    /// Simulate a survey line with known wobble errors into an interchange directory.
    Simulate(commands::SimulateArgs),
    /// Simulate a calibration site: several lines through one point over one seabed.
    SimulateSite(commands::SimulateSiteArgs),
    /// Estimate the wobble parameters of a survey line, or of a calibration site with the patch test's.
    Calibrate(commands::CalibrateArgs),
    /// Expected σ of each parameter for the classic calibration-site line patterns at a depth and swath.
    PlanSite(commands::PlanSiteArgs),
    /// Apply a calibration: write corrected soundings.
    Apply(commands::ApplyArgs),
    /// Apply a calibration and grid the soundings: GeoTIFF (or ESRI ASCII) depth in a projected CRS.
    Grid(commands::GridArgs),
    /// Shaded relief before and after, diagnostics and an HTML report of a calibration.
    Report(report::ReportArgs),
    /// Calibrate many lines independently, in parallel, with a summary table.
    Batch(batch::BatchArgs),
    /// Summarise a Kongsberg .all/.kmall or GSF file: datagrams, pings, beams, attitude, time span, depths.
    Inspect(inspect::InspectArgs),
}

fn main() {
    memory::single_allocator_arena();
    pipe::default_sigpipe();
    let cli = Cli::parse();
    let result: Result<()> = match cli.command {
        Command::Demo(a) => commands::demo(a),
        Command::Simulate(a) => commands::simulate(a),
        Command::SimulateSite(a) => commands::simulate_site(a),
        Command::Calibrate(a) => commands::calibrate(a),
        Command::PlanSite(a) => commands::plan_site(a),
        Command::Apply(a) => commands::apply(a),
        Command::Grid(a) => commands::grid(a),
        Command::Report(a) => report::report(a),
        Command::Batch(a) => batch::batch(a),
        Command::Inspect(a) => inspect::inspect(a),
    };
    if let Err(e) = result {
        eprintln!("error: {}", describe(&e));
        std::process::exit(1);
    }
}

/// The error and its causes, each once: library errors often repeat their
/// source's text in their own message, so causes already said are skipped.
pub(crate) fn describe(e: &anyhow::Error) -> String {
    let mut message = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !message.contains(&text) {
            message.push_str(": ");
            message.push_str(&text);
        }
    }
    message
}
