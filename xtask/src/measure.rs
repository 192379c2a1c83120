//! The measurement harnesses behind the numbers of `docs/performance.md`
//! and the crates' READMEs, one module per harness, run as
//! `cargo xtask measure NAME [ARGS]`. They print measurements rather than
//! check them, so they live here and not among the crates' examples.

pub mod budget;
pub mod coverage;
pub mod fitness_throughput;
pub mod formats_throughput;
pub mod machine_peak;
pub mod memory;
pub mod read_timing;
pub mod success_rates;

use anyhow::Result;
use clap::Subcommand;
use std::path::PathBuf;

/// `cargo xtask measure …`: which harness, with its arguments.
#[derive(Subcommand, Debug)]
pub enum Harness {
    /// Global-search budget against robustness on one simulated line.
    Budget {
        /// Population size.
        pop: usize,
        /// Generations.
        gens: usize,
        /// Soundings of the global search's subsample.
        subsample: usize,
        /// Calibrations (seeds 0..SEEDS).
        seeds: usize,
    },
    /// How often the 1σ and 2σ intervals hold the truth.
    Coverage {
        /// Simulated lines.
        #[arg(default_value_t = 40)]
        seeds: usize,
        /// Pings per line.
        #[arg(default_value_t = 400)]
        pings: usize,
    },
    /// Calibration time and peak memory (VmHWM).
    Memory {
        /// Pings of the simulated line.
        #[arg(default_value_t = 2000)]
        pings: usize,
        /// An interchange directory to read instead of simulating.
        dir: Option<PathBuf>,
    },
    /// Fitness evaluations, linearisations and the subsample per second
    /// (environment: RAYON_NUM_THREADS, SVP, SURVEY, LINPARTS, ONLY_EVALS).
    FitnessThroughput {
        /// Pings of the simulated line (ignored with SURVEY).
        #[arg(default_value_t = 400)]
        pings: usize,
        /// RMS evaluations to time.
        #[arg(default_value_t = 20)]
        evals: usize,
    },
    /// This machine's multiply/add, square-root and division peak.
    MachinePeak {
        /// Seconds per run.
        #[arg(default_value_t = 1.0)]
        seconds: f64,
    },
    /// Vendor-format decoding speed on the repeated sample files.
    FormatsThroughput {
        /// Megabytes per format.
        #[arg(default_value_t = 100)]
        mb: usize,
    },
    /// Reading an interchange directory: seconds and peak RSS.
    ReadTiming {
        /// The interchange directory.
        dir: PathBuf,
        /// Reads.
        #[arg(default_value_t = 1)]
        repeats: usize,
        /// Block size of the table reader, bytes.
        block_bytes: Option<usize>,
    },
    /// Success rates of the search strategies on the standard functions.
    SuccessRates {
        /// Seeds 0..SEEDS.
        #[arg(default_value_t = 100)]
        seeds: u64,
    },
}

/// Runs one harness.
pub fn run(harness: Harness) -> Result<()> {
    match harness {
        Harness::Budget {
            pop,
            gens,
            subsample,
            seeds,
        } => budget::run(pop, gens, subsample, seeds),
        Harness::Coverage { seeds, pings } => coverage::run(seeds, pings),
        Harness::Memory { pings, dir } => memory::run(pings, dir.as_deref()),
        Harness::FitnessThroughput { pings, evals } => fitness_throughput::run(pings, evals),
        Harness::MachinePeak { seconds } => machine_peak::run(seconds),
        Harness::FormatsThroughput { mb } => formats_throughput::run(mb),
        Harness::ReadTiming {
            dir,
            repeats,
            block_bytes,
        } => read_timing::run(&dir, repeats, block_bytes)?,
        Harness::SuccessRates { seeds } => success_rates::run(seeds),
    }
    Ok(())
}
