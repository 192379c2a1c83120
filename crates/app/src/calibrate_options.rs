//! `wobble calibrate`'s options and the configurations they build: the
//! parameters to solve, the search, the surface, the sounding selection,
//! and on a site the shared seabed surface's cell and smoothing length.

use crate::AppError;
use wobble_calibrate::{CalibrationConfig, GlobalMethod, ParameterSet, SiteOptions};
use wobble_fitness::seabed::SeabedSurfaceConfig;
use wobble_fitness::{SelectionConfig, SurfaceKind};

/// The surface fitted to the soundings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// A least-squares plane per line (the paper).
    Plane,
    /// A bi-quadratic surface per line (paper §5.3).
    Quadric,
    /// One seabed surface shared by the lines of a site.
    Seabed,
}

/// How to calibrate. `Default` is `wobble calibrate`'s defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrateOptions {
    /// Global search.
    pub method: GlobalMethod,
    /// Seed of the global search.
    pub seed: u64,
    /// Parameters to solve (`None`: the five wobble errors on a line, all
    /// nine on a site, leaving out what the lines cannot determine).
    pub solve: Option<ParameterSet>,
    /// Surface (`None`: a plane on a line, the shared seabed surface on a
    /// site whose lines overlap).
    pub surface: Option<Surface>,
    /// Ping positions `A..B` to use.
    pub pings: Option<(usize, usize)>,
    /// Keep only beams with |across-track distance| at most this, m.
    pub max_across_m: Option<f64>,
    /// Keep only beams with |rx steering| in `MIN..=MAX`, degrees.
    pub beam_angles: Option<(f64, f64)>,
    /// Keep only areas whose fitted curvature is below the threshold
    /// (paper §5.1).
    pub flat_area: bool,
    /// Keep equal numbers of port and starboard beams per ping.
    pub symmetric: bool,
    /// Estimate only what both halves of the line support.
    pub split_half: bool,
    /// Seabed surface of a site: cell size, m (`None`: from the sounding
    /// density).
    pub cell_m: Option<f64>,
    /// Seabed surface of a site: smoothing length, m (`None`: chosen from
    /// a ladder by the noise estimate).
    pub smoothing_m: Option<f64>,
}

impl Default for CalibrateOptions {
    fn default() -> Self {
        let config = CalibrationConfig::default();
        Self {
            method: config.method,
            seed: config.seed,
            solve: None,
            surface: None,
            pings: None,
            max_across_m: None,
            beam_angles: None,
            flat_area: false,
            symmetric: false,
            split_half: false,
            cell_m: None,
            smoothing_m: None,
        }
    }
}

impl CalibrateOptions {
    /// The configuration of a line's (or a joint, plane-per-line)
    /// calibration: the five wobble errors unless `solve` says otherwise.
    pub fn config(&self) -> Result<CalibrationConfig, AppError> {
        if let Some((first, end)) = self.pings {
            if end <= first {
                return Err(AppError::InvalidPings { first, end });
            }
        }
        if let Some((min, max)) = self.beam_angles {
            if !(0.0 <= min && min < max && max <= 90.0) {
                return Err(AppError::InvalidBeamAngles { min, max });
            }
        }
        Ok(CalibrationConfig {
            solve: self.solve.unwrap_or_default(),
            method: self.method,
            seed: self.seed,
            surface: match self.surface {
                Some(Surface::Quadric) => SurfaceKind::Quadric,
                _ => SurfaceKind::Plane,
            },
            selection: SelectionConfig {
                ping_range: self.pings,
                symmetric: self.symmetric,
                max_across_track_m: self.max_across_m,
                min_abs_beam_angle_deg: self.beam_angles.map_or(0.0, |r| r.0),
                max_abs_beam_angle_deg: self.beam_angles.map_or(90.0, |r| r.1),
                flat_area: self.flat_area.then(Default::default),
                ..SelectionConfig::default()
            },
            ..CalibrationConfig::default()
        })
    }

    /// The configuration of a site's calibration on one shared seabed
    /// surface: [`Self::config`], solving all nine unless `solve` says
    /// otherwise.
    pub fn site_config(&self) -> Result<CalibrationConfig, AppError> {
        Ok(CalibrationConfig {
            solve: self.solve.unwrap_or_else(ParameterSet::site),
            ..self.config()?
        })
    }

    /// The shared seabed surface's settings on a site (the lengths are
    /// checked by `wobble_calibrate::calibrate_site`).
    pub fn site_options(&self) -> SiteOptions {
        SiteOptions {
            surface: SeabedSurfaceConfig {
                cell_m: self.cell_m,
                ..SeabedSurfaceConfig::default()
            },
            smoothing_m: self.smoothing_m,
            ..SiteOptions::default()
        }
    }
}
