//! # wobble-report
//!
//! Before/after pictures and numbers of a wobble calibration, for a
//! hydrographer to judge: gridding of soundings (mean depth per cell, the
//! resolution chosen from the data), shaded relief with a low sun across
//! the track so across-track ribs show (before, after and side by side on
//! one colour ramp), profile diagnostics (residual about a fitted plane by
//! beam angle; outer-beam residual against roll rate, the Hughes Clarke
//! 2003 latency test), histograms of depth differences and of per-cell
//! depth standard deviation (28 m × 7 m track-aligned cells, the paper's
//! §4.2 and Fig 14), a "ripple energy" number, depth grids for GIS tools
//! (GeoTIFF by default, ESRI ASCII on request; in the UTM zone of the
//! survey's geodetic anchor when it has one, else its local frame) and XYZ
//! soundings, and one self-contained HTML page with every picture in it.
//!
//! A calibration site (several lines over one seabed, calibrated with one
//! shared seabed surface) has its own report, [`write_site_report`]: the
//! surface rebuilt with the cell size and smoothing length the
//! `calibration.json` records, as a shaded relief; the residuals about it
//! before (the surface refitted at no correction) and after as maps of the
//! RMS residual per cell on one colour scale and as a histogram; the RMS
//! of each line; the parameters; and each line's own relief before and
//! after.
//!
//! Its inputs are plain data ([`ReportInput`]: before and after soundings
//! in one order, beam angles, roll rates, the parameter table), so the
//! command line or a test can fill them; [`ReportInput::from_survey`] and
//! [`ReportInput::set_calibration`] help with a survey and a
//! `calibration.json`. [`write_report`] writes everything all or nothing.
//! The charts are SVG, written into the page (and beside it as `.svg`
//! files) with their labels as real text; the maps are PNG, labelled with a
//! tiny built-in 5×7 bitmap font.
//!
//! May depend on: `wobble-survey`, `wobble-fitness`, `wobble-motion`,
//! `glam`, `png`, `tiff` (GeoTIFF), `base64`, `serde`, `serde_json`, `thiserror`; its
//! tests also on `roxmltree` (reading the charts' SVG back). Knows nothing
//! of calibration or optimisation.
//!
//! ```
//! use wobble_report::{Grid, GridFrame, ReportInput, ReportOptions, build_report, ripple_energy};
//! // A 30 m × 20 m patch of a 20 m deep seabed, 0.5 m spacing, with an
//! // along-track wave of across-track tilt ("ribs") before correction.
//! let (mut before, mut after, mut angle) = (Vec::new(), Vec::new(), Vec::new());
//! for ping in 0..60 {
//!     for beam in 0..41 {
//!         let (north, east) = (ping as f64 * 0.5, beam as f64 * 0.5 - 10.0);
//!         let rib = 0.004 * east * (north / 3.0).sin();
//!         before.push([north, east, 20.0 + rib]);
//!         after.push([north, east, 20.0]);
//!         angle.push(east.atan2(20.0).to_degrees());
//!     }
//! }
//! let track = GridFrame::Track { heading_rad: 0.0 };
//! let e_before = ripple_energy(&Grid::covering(&before, track, 0.5), 2.0);
//! let e_after = ripple_energy(&Grid::covering(&after, track, 0.5), 2.0);
//! assert!(e_after < e_before);
//!
//! let n = before.len();
//! let input = ReportInput {
//!     before,
//!     after,
//!     beam_angle_deg: angle,
//!     roll_rate_deg_s: vec![0.0; n],
//!     rms_before_m: f64::NAN,
//!     rms_after_m: f64::NAN,
//!     ..ReportInput::default()
//! };
//! let (summary, files) = build_report(&input, &ReportOptions::default()).unwrap();
//! assert!(summary.ripple_energy_after_m2 < summary.ripple_energy_before_m2);
//! assert!(files.iter().any(|f| f.name == "relief_compare.png"));
//! // wobble_report::write_report(dir, &input, &options) writes them to a directory.
//! ```

mod canvas;
pub mod diagnostics;
mod error;
mod font;
mod geotiff;
mod grid;
mod grid_files;
mod html;
mod input;
mod maps;
mod plots;
pub mod relief;
mod report;
mod site;
mod survey;
mod svg;
mod write;

pub use error::ReportError;
pub use geotiff::GEOTIFF_NODATA;
pub use grid::{
    DEFAULT_RIPPLE_LAG_M, Grid, GridFrame, GridGeometry, MAX_GRID_SIDE, MIN_DEFAULT_RESOLUTION_M, default_resolution_m,
    ripple_energy, ripple_energy_of_points, write_xyz, xyz_text,
};
pub use grid_files::{GridFormat, UnknownGridFormat};
pub use html::{PAPER_MAX_STD_CHANGE_PERCENT, PAPER_MEAN_STD_CHANGE_PERCENT};
pub use input::{
    CellStdSummary, Correlation, MIN_SOUNDINGS, ParameterRow, ReportInput, ReportOptions, ReportSummary, change_percent,
};
pub use relief::{ReliefStyle, render_relief_compare_png, render_relief_png};
pub use report::{REPORT_FILES, build_report, write_report};
pub use site::{
    ResidualMapSummary, SITE_REPORT_FILES, SiteLine, SiteLineSummary, SiteReportInput, SiteReportOptions,
    SiteReportSummary, SiteSurfaceSettings, build_site_report, site_line_relief_file, write_site_report,
};
pub use survey::{KeyedSounding, ROLL_RATE_HALF_WINDOW_S, line_heading_rad, roll_rate_deg_s};
pub use write::{ReportFile, TEMP_PREFIX};
