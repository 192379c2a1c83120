//! The paper's experiments (placeholder filled below).

use anyhow::Result;

/// Runs the experiments and returns docs/results.md.
pub fn run(_seeds: u64, _pings: usize) -> Result<String> {
    anyhow::bail!("not yet")
}
