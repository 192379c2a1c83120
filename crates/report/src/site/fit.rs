//! The shared seabed surface refitted to the lines at one set of
//! parameters, and the RMS of its residuals.

use super::RecordedSettings;
use crate::ReportError;
use wobble_fitness::FitnessEvaluator;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteError, SiteSurface};
use wobble_motion::ErrorParameters;

/// A surface fitted to the lines at one set of parameters, with what the
/// report needs of it (the site surface itself borrows the evaluators).
pub(super) struct Fit {
    pub(super) cell_m: f64,
    pub(super) smoothing_m: f64,
    pub(super) density_per_m2: f64,
    /// (north, east, depth) of every node, m.
    pub(super) nodes: Vec<[f64; 3]>,
    pub(super) offsets_m: Vec<f64>,
    pub(super) overlap: Vec<f64>,
    /// Per line: (north, east, residual) of each sounding, m.
    pub(super) residuals: Vec<Vec<[f64; 3]>>,
}

fn site_error(what: &str, e: &SiteError) -> ReportError {
    ReportError::Input(format!("the seabed surface cannot be fitted {what}: {e}"))
}

/// The surface fitted at `params`, its grid laid out at the first of
/// `layouts` under which every sounding stays on the grid.
pub(super) fn fit(
    evaluators: &[&FitnessEvaluator],
    layouts: &[ErrorParameters],
    params: &ErrorParameters,
    cell_m: Option<f64>,
    smoothing_m: Option<f64>,
    recorded: &RecordedSettings,
    what: &str,
) -> Result<Fit, ReportError> {
    let mut last = SiteError::NoSoundings;
    for layout in layouts {
        let defaults = SeabedSurfaceConfig::default();
        let config = SeabedSurfaceConfig {
            cell_m,
            pad_m: recorded.pad_m.unwrap_or(defaults.pad_m),
            line_offsets: recorded.line_offsets.unwrap_or(defaults.line_offsets),
            ..defaults
        };
        let surface = match SiteSurface::new(evaluators.to_vec(), layout, &config) {
            Ok(s) => s,
            Err(e @ (SiteError::OffGrid | SiteError::Unsolvable)) => {
                last = e;
                continue;
            }
            Err(e) => return Err(site_error(what, &e)),
        };
        let smoothing = smoothing_m.unwrap_or(4.0 * surface.grid().cell_m());
        let attempt = surface.fit_surfaces(params, &[smoothing]).and_then(|estimates| {
            let estimate = estimates.into_iter().next().ok_or(SiteError::NoSoundings)?;
            let residuals = surface.residuals(params, &estimate)?;
            Ok((estimate, residuals))
        });
        let (estimate, residuals) = match attempt {
            Ok(r) => r,
            Err(e @ (SiteError::OffGrid | SiteError::Unsolvable)) => {
                last = e;
                continue;
            }
            Err(e) => return Err(site_error(what, &e)),
        };
        let grid = surface.grid();
        let nodes = (0..grid.nodes())
            .map(|i| {
                let (n, e) = grid.node_location(i);
                [n, e, estimate.surface[i]]
            })
            .collect();
        return Ok(Fit {
            cell_m: grid.cell_m(),
            smoothing_m: smoothing,
            density_per_m2: surface.density_per_m2(),
            nodes,
            offsets_m: estimate.offsets_m.clone(),
            overlap: surface.line_overlap().to_vec(),
            residuals,
        });
    }
    Err(site_error(what, &last))
}

pub(super) fn rms_of(points: &[[f64; 3]]) -> f64 {
    let (sum, n) = points
        .iter()
        .filter(|p| p[2].is_finite())
        .fold((0.0, 0usize), |(s, n), p| (s + p[2] * p[2], n + 1));
    if n == 0 { f64::NAN } else { (sum / n as f64).sqrt() }
}
