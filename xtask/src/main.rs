//! `cargo xtask`: project automation (see the library's modules).

use anyhow::Result;
use clap::{Parser, Subcommand};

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
            std::fs::write(&path, text)?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
