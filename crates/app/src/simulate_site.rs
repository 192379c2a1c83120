//! `wobble simulate-site`'s options: a calibration site, several lines
//! through one centre over one seabed, written one directory per line.

use crate::{AppError, LineConfig, LineOptions};
use std::path::{Path, PathBuf};
use wobble_sim::{Site, SiteConfig, SitePattern};

/// What to simulate on a site. `Default` is `wobble simulate-site`'s: a
/// reciprocal pair of [`LineOptions::default`] lines, 60 s apart.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteSimulationOptions {
    /// How the lines are laid out.
    pub pattern: SitePattern,
    /// Number of lines.
    pub lines: usize,
    /// Seconds between one line's last attitude record and the next line's first.
    pub turn_s: f64,
    /// The lines' options: `seed` is the site's (each line's seed is drawn
    /// from it), `heading_deg` the first line's, `line_centre` the point
    /// every line passes at its middle ping, and the seabed options make
    /// one seabed for every line.
    pub line: LineOptions,
}

impl Default for SiteSimulationOptions {
    fn default() -> Self {
        let site = SiteConfig::default();
        Self {
            pattern: site.pattern,
            lines: site.lines,
            turn_s: site.turn_s,
            line: LineOptions::default(),
        }
    }
}

impl SiteSimulationOptions {
    /// The simulator's configuration of the site and the warnings of
    /// reading the input its installation was taken from.
    pub fn config(&self) -> Result<SiteRun, AppError> {
        let LineConfig { config: line, warnings } = self.line.config()?;
        let config = SiteConfig {
            pattern: self.pattern,
            lines: self.lines,
            seed: line.seed,
            seabed_seed: line.seabed_seed,
            centre_m: line.line_centre_m.unwrap_or((0.0, 0.0)),
            turn_s: self.turn_s,
            line,
        };
        Ok(SiteRun { config, warnings })
    }
}

/// A site's simulator configuration and the warnings of reading the input
/// its installation was taken from.
#[derive(Debug, Clone)]
pub struct SiteRun {
    /// The configuration.
    pub config: SiteConfig,
    /// Warnings of reading `installation_from` (none without it).
    pub warnings: Vec<String>,
}

impl SiteRun {
    /// `wobble simulate-site`: the site simulated and written, `OUTDIR/lineK`
    /// per line (each an interchange directory with its truth.json) and
    /// the site's truth.json in `outdir`.
    pub fn simulate(&self, outdir: &Path) -> Result<Site, AppError> {
        let site = wobble_sim::simulate_site(&self.config).map_err(AppError::SimulateSite)?;
        wobble_sim::write_site(outdir, &site)?;
        Ok(site)
    }
}

/// The line directories of a site written to `outdir`, in the order the
/// lines were run.
pub fn line_dirs(outdir: &Path, site: &Site) -> Vec<PathBuf> {
    (0..site.lines.len())
        .map(|i| outdir.join(wobble_sim::line_name(i)))
        .collect()
}
