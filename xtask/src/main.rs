//! `cargo xtask`: project automation (see the library's modules).

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "xtask", about = "wobble project automation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Regenerate fixtures/ deterministically (or check them with --check).
    Simulate {
        /// Fail if the committed fixtures differ from what the generator makes now.
        #[arg(long)]
        check: bool,
    },
    /// Run the paper's experiments and write docs/results.md.
    PaperTables {
        /// Seeds per repeated case.
        #[arg(long, default_value_t = 10)]
        seeds: u64,
        /// Pings per simulated line (8 Hz: 800 pings ≈ 100 s, ≈ 2·10^5 soundings).
        #[arg(long, default_value_t = 800)]
        pings: usize,
        /// Realisations per case of the relief table.
        #[arg(long, default_value_t = 4)]
        relief_seeds: u64,
        /// Random relief sites of the coverage table.
        #[arg(long, default_value_t = 40)]
        coverage_sites: usize,
        /// Pings per line of the coverage sites.
        #[arg(long, default_value_t = 400)]
        coverage_pings: usize,
    },
    /// Run the patch-test experiments and rewrite their sections of docs/results.md.
    PatchTest {
        /// Realisations per seabed.
        #[arg(long, default_value_t = 4)]
        seeds: u64,
        /// Pings per line.
        #[arg(long, default_value_t = 400)]
        pings: usize,
        /// Random sites of the coverage table.
        #[arg(long, default_value_t = 40)]
        coverage_sites: usize,
    },
    /// Run a measurement harness (docs/performance.md, the crates' READMEs).
    Measure {
        #[command(subcommand)]
        harness: xtask::measure::Harness,
    },
    /// Compare the georeferencing of the real Kongsberg files with the
    /// sonar's own soundings and print the tables of docs/validation.md.
    ValidateFormats {
        /// The sample-data directory (default: ../shared/data beside the workspace).
        dir: Option<PathBuf>,
        /// Also the mean differences per file.
        #[arg(long)]
        means: bool,
        /// Also the tables of the diagnostic geometries.
        #[arg(long)]
        diagnostics: bool,
        /// Also per-sector means and the differences fitted against across-track.
        #[arg(long)]
        breakdown: bool,
        /// Also the mount-angle and timing sensitivity scans.
        #[arg(long)]
        mount_scan: bool,
    },
    /// Print the sound-speed profile of a vendor file as an interchange svp.csv.
    SvpCsv {
        /// A vendor file (.all, .kmall, .gsf) or any input `wobble` reads.
        file: PathBuf,
    },
}

fn main() -> Result<()> {
    let root = xtask::workspace_root();
    match Cli::parse().command {
        Command::Simulate { check: true } => {
            xtask::fixtures::check(&root.join("fixtures"))?;
            println!("fixtures are up to date");
        }
        Command::Simulate { check: false } => {
            let bytes = xtask::fixtures::write(&root.join("fixtures"))?;
            println!("wrote fixtures/ ({:.1} MB)", bytes as f64 / 1e6);
        }
        Command::PaperTables {
            seeds,
            pings,
            relief_seeds,
            coverage_sites,
            coverage_pings,
        } => {
            let text = xtask::paper::run(seeds, pings, relief_seeds, coverage_sites, coverage_pings)?;
            let path = root.join("docs/results.md");
            let old = std::fs::read_to_string(&path).unwrap_or_default();
            std::fs::write(&path, xtask::paper::with_notes(&text, &old))?;
            println!("wrote {}", path.display());
        }
        Command::PatchTest {
            seeds,
            pings,
            coverage_sites,
        } => {
            let mut sections = String::new();
            xtask::patch_test::write(&mut sections, seeds, pings, coverage_sites)?;
            let path = root.join("docs/results.md");
            let text = std::fs::read_to_string(&path)?;
            std::fs::write(&path, xtask::patch_test::splice(&text, &sections))?;
            println!("wrote the patch-test sections of {}", path.display());
        }
        Command::Measure { harness } => xtask::measure::run(harness)?,
        Command::ValidateFormats {
            dir,
            means,
            diagnostics,
            breakdown,
            mount_scan,
        } => {
            let dir = dir.unwrap_or_else(xtask::validate_formats::default_data_dir);
            let extras = xtask::validate_formats::Extras {
                means,
                diagnostics,
                breakdown,
                mount_scan,
            };
            xtask::validate_formats::run(&dir, extras);
        }
        Command::SvpCsv { file } => xtask::svp_csv::run(&file)?,
    }
    Ok(())
}
