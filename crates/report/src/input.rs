//! The report's inputs, options, summary and errors — plain data, so the
//! command line (or anything else) can fill them.

use serde::{Deserialize, Serialize};
use wobble_fitness::quality::DepthDifferenceStats;
use wobble_survey::CalibrationDocument;

use crate::ReportError;

/// One row of the parameter table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterRow {
    /// Parameter name (e.g. `latency`).
    pub name: String,
    /// Estimate, in `unit`.
    pub estimate: f64,
    /// 1σ, in `unit`, if known.
    pub sigma: Option<f64>,
    /// Unit shown (e.g. `ms`, `deg`, `m`, empty for a ratio).
    pub unit: String,
}

/// A correlation matrix with its row (= column) names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correlation {
    /// Names, in matrix order.
    pub names: Vec<String>,
    /// Square matrix, `names.len()` rows.
    pub matrix: Vec<Vec<f64>>,
}

/// Everything a report shows. Per-sounding vectors are in one order:
/// element k of each describes sounding k.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReportInput {
    /// Title of the page (e.g. the line name).
    pub title: String,
    /// Uncorrected soundings (north m, east m, depth m positive down).
    pub before: Vec<[f64; 3]>,
    /// Corrected soundings, the same soundings in the same order.
    pub after: Vec<[f64; 3]>,
    /// Ping number of each sounding (may be empty: then the default grid
    /// resolution uses consecutive spacings only).
    pub ping: Vec<u64>,
    /// Receive steering of each sounding, degrees, positive to starboard.
    pub beam_angle_deg: Vec<f64>,
    /// Roll rate at the ping's transmit time of each sounding, °/s.
    pub roll_rate_deg_s: Vec<f64>,
    /// True depth of each sounding, m, when simulated.
    pub truth_depth_m: Option<Vec<f64>>,
    /// Mean line direction, rad clockwise from north.
    pub heading_rad: f64,
    /// Latitude and longitude, degrees, of the origin of the local frame
    /// the positions are in, when the survey has a geodetic anchor: the
    /// grids are then written in the UTM zone of the anchor; without one,
    /// in the local frame.
    #[serde(default)]
    pub origin_deg: Option<[f64; 2]>,
    /// Parameter table.
    pub parameters: Vec<ParameterRow>,
    /// Correlation of the solved parameters.
    pub correlation: Option<Correlation>,
    /// RMS about the fitted surface before correction, m (NaN: unknown).
    pub rms_before_m: f64,
    /// RMS after correction, m (NaN: unknown).
    pub rms_after_m: f64,
    /// Warnings of the calibration.
    pub warnings: Vec<String>,
    /// The command line that made the report.
    pub command_line: String,
}

/// Fewest soundings a report accepts.
pub const MIN_SOUNDINGS: usize = 10;

impl ReportInput {
    /// Checks lengths and values.
    pub fn validate(&self) -> Result<(), ReportError> {
        let n = self.before.len();
        let bad = |m: String| Err(ReportError::Input(m));
        if n < MIN_SOUNDINGS {
            return bad(format!("{n} soundings; at least {MIN_SOUNDINGS} are needed"));
        }
        for (name, len) in [
            ("after", self.after.len()),
            ("beam_angle_deg", self.beam_angle_deg.len()),
            ("roll_rate_deg_s", self.roll_rate_deg_s.len()),
        ] {
            if len != n {
                return bad(format!("{name} has {len} values for {n} soundings"));
            }
        }
        if !self.ping.is_empty() && self.ping.len() != n {
            return bad(format!("ping has {} values for {n} soundings", self.ping.len()));
        }
        if let Some(t) = &self.truth_depth_m {
            if t.len() != n {
                return bad(format!("truth_depth_m has {} values for {n} soundings", t.len()));
            }
        }
        if !self.heading_rad.is_finite() {
            return bad("the heading is not finite".into());
        }
        if let Some([lat, lon]) = self.origin_deg {
            if !(lat.is_finite() && lon.is_finite() && lat.abs() <= 90.0) {
                return bad(format!("the origin ({lat}, {lon})° is not a latitude and longitude"));
            }
        }
        let finite = |v: &[[f64; 3]]| v.iter().filter(|p| p.iter().all(|x| x.is_finite())).count();
        if finite(&self.before) < MIN_SOUNDINGS || finite(&self.after) < MIN_SOUNDINGS {
            return bad("too few finite soundings".into());
        }
        if let Some(c) = &self.correlation {
            if c.matrix.len() != c.names.len() || c.matrix.iter().any(|r| r.len() != c.names.len()) {
                return bad("the correlation matrix is not square with one name per row".into());
            }
        }
        Ok(())
    }

    /// Fills the parameter table, correlation, RMS and warnings from a
    /// `calibration.json` document: the five parameters with latency in ms
    /// and yaw in degrees; the correlation from its `correlation` and
    /// `solved` fields when present.
    pub fn set_calibration(&mut self, doc: &CalibrationDocument) {
        let p = &doc.parameters;
        let s = &doc.uncertainty_1sigma;
        let row = |name: &str, estimate: f64, sigma: Option<f64>, unit: &str| ParameterRow {
            name: name.into(),
            estimate,
            sigma,
            unit: unit.into(),
        };
        self.parameters = vec![
            row("latency", p.latency_s * 1e3, s.latency_s.map(|v| v * 1e3), "ms"),
            row("roll_scale", p.roll_scale, s.roll_scale, ""),
            row(
                "yaw_misalignment",
                p.yaw_misalignment_deg,
                s.yaw_misalignment_deg,
                "deg",
            ),
            row("lever_arm_x", p.lever_arm_error_x_m, s.lever_arm_error_x_m, "m"),
            row("lever_arm_y", p.lever_arm_error_y_m, s.lever_arm_error_y_m, "m"),
        ];
        // NaN: the document does not say (a hand-written calibration).
        self.rms_before_m = doc.rms_before_m.unwrap_or(f64::NAN);
        self.rms_after_m = doc.rms_after_m.unwrap_or(f64::NAN);
        if let Some(w) = doc.extra.get("warnings").and_then(|w| w.as_array()) {
            self.warnings = w.iter().filter_map(|v| v.as_str().map(str::to_string)).collect();
        }
        let names: Option<Vec<String>> = doc.extra.get("solved").and_then(|s| {
            s.as_array()
                .map(|a| a.iter().filter_map(|v| v.as_str().map(display_name)).collect())
        });
        let matrix: Option<Vec<Vec<f64>>> = doc
            .extra
            .get("correlation")
            .and_then(|c| serde_json::from_value(c.clone()).ok());
        self.correlation = match (names, matrix) {
            (Some(names), Some(matrix)) if matrix.len() == names.len() => Some(Correlation { names, matrix }),
            _ => None,
        };
    }
}

pub(crate) fn display_name(file_key: &str) -> String {
    match file_key {
        "latency_s" => "latency",
        "roll_scale" => "roll_scale",
        "yaw_misalignment_deg" => "yaw_misalignment",
        "lever_arm_error_x_m" => "lever_arm_x",
        "lever_arm_error_y_m" => "lever_arm_y",
        other => other,
    }
    .to_string()
}

/// How the report is made. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportOptions {
    /// Grid cell size, m (`None`: [`crate::default_resolution_m`]).
    pub resolution_m: Option<f64>,
    /// Sun azimuth, degrees from north (`None`: heading + 90°, across the
    /// track from starboard).
    pub sun_azimuth_deg: Option<f64>,
    /// Sun elevation, degrees (default 25).
    pub sun_elevation_deg: f64,
    /// Vertical exaggeration of the shaded relief (`None`: chosen from the
    /// data by [`crate::relief::auto_vertical_exaggeration`]).
    pub vertical_exaggeration: Option<f64>,
    /// Radius in cells of the mean filter before shading (default 1: 3×3).
    pub shade_smoothing_cells: usize,
    /// Along-track size of the standard-deviation cells, m (default 28,
    /// the paper's).
    pub std_cell_along_m: f64,
    /// Across-track size of the standard-deviation cells, m (default 7).
    pub std_cell_across_m: f64,
    /// Fewest soundings for a standard-deviation cell to count (default 3).
    pub std_min_soundings: usize,
    /// Beam-angle bin of the profile diagnostic, degrees (default 2).
    pub beam_bin_deg: f64,
    /// Beams at least this far from nadir are "outer" in the roll-rate
    /// diagnostic, degrees (default 45).
    pub outer_beam_deg: f64,
    /// Roll-rate bin, °/s (`None`: about a fourteenth of the central 95 %
    /// range of roll rates, rounded).
    pub roll_rate_bin_deg_s: Option<f64>,
    /// Along-track lag of the ripple energy, m (default
    /// [`crate::DEFAULT_RIPPLE_LAG_M`]).
    pub ripple_lag_m: f64,
    /// Bins of the depth-difference histogram (default 61: odd, so one bin
    /// is centred on zero); the cell-std histogram uses at most 40.
    pub histogram_bins: usize,
    /// Also write the corrected soundings as `soundings_after.xyz`
    /// (default true).
    pub write_xyz: bool,
    /// Format of the depth grids (default GeoTIFF).
    #[serde(default)]
    pub grid_format: crate::GridFormat,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            resolution_m: None,
            sun_azimuth_deg: None,
            sun_elevation_deg: 25.0,
            vertical_exaggeration: None,
            shade_smoothing_cells: 1,
            std_cell_along_m: 28.0,
            std_cell_across_m: 7.0,
            std_min_soundings: 3,
            beam_bin_deg: 2.0,
            outer_beam_deg: 45.0,
            roll_rate_bin_deg_s: None,
            ripple_lag_m: crate::DEFAULT_RIPPLE_LAG_M,
            histogram_bins: 61,
            write_xyz: true,
            grid_format: crate::GridFormat::GeoTiff,
        }
    }
}

/// Largest and mean per-cell depth standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellStdSummary {
    /// Largest cell std, m.
    pub max_m: f64,
    /// Mean cell std, m.
    pub mean_m: f64,
    /// Cells counted.
    pub cells: usize,
}

/// The numbers of a report (also written as `summary.json`). Changes are
/// `100 × (after − before) / before`: negative is a reduction, as the
/// paper's −5.9 % and −11.2 %.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportSummary {
    /// Soundings in the report.
    pub soundings: usize,
    /// Grid cell size, m.
    pub resolution_m: f64,
    /// Grid columns (east).
    pub grid_nx: usize,
    /// Grid rows (north).
    pub grid_ny: usize,
    /// Filled cells before.
    pub filled_cells_before: usize,
    /// Filled cells after.
    pub filled_cells_after: usize,
    /// The CRS of the grid files, as [`wobble_survey::Crs::describe`]
    /// says it (the local frame when the survey has no geodetic anchor).
    pub grid_crs: String,
    /// Its EPSG code, if it has one.
    pub grid_epsg: Option<u32>,
    /// Per-cell depth std before (cells `std_cell_along_m` ×
    /// `std_cell_across_m` in the track frame).
    pub cell_std_before: CellStdSummary,
    /// The same after.
    pub cell_std_after: CellStdSummary,
    /// Change of the largest cell std, %.
    pub cell_std_max_change_percent: f64,
    /// Change of the mean cell std, %.
    pub cell_std_mean_change_percent: f64,
    /// Ripple energy of the track-aligned grid before, m².
    pub ripple_energy_before_m2: f64,
    /// The same after, m².
    pub ripple_energy_after_m2: f64,
    /// Change of the ripple energy, %.
    pub ripple_energy_change_percent: f64,
    /// What the depth differences are taken against: `truth` or `plane`
    /// (residuals about the fitted plane).
    pub depth_difference_reference: String,
    /// Table 1 indices of the depth differences before.
    pub depth_difference_before: DepthDifferenceStats,
    /// The same after.
    pub depth_difference_after: DepthDifferenceStats,
    /// RMS about the fitted plane of all soundings before, m.
    pub plane_rms_before_m: f64,
    /// The same after, m.
    pub plane_rms_after_m: f64,
    /// Roll-rate diagnostic slopes before (port, starboard), m per °/s.
    pub roll_rate_slope_before: (f64, f64),
    /// The same after.
    pub roll_rate_slope_after: (f64, f64),
    /// Files written, by name.
    pub files: Vec<String>,
}

/// `100 × (after − before) / before`, NaN when `before` is not positive.
pub fn change_percent(before: f64, after: f64) -> f64 {
    if before > 0.0 {
        100.0 * (after - before) / before
    } else {
        f64::NAN
    }
}
