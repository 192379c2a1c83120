//! `wobble calibrate L1 L2 … --joint`: the lines of a site calibrated with
//! one parameter vector, on one shared seabed surface when they overlap (a
//! plane per line otherwise, or when asked for), then each line alone
//! against the joint estimate, and the calibration.json document of it all.
//!
//! [`calibrate_joint`] gives a [`JointRun`] (the estimate with each line's
//! own calibration made), [`JointRun::check_lines`] a [`CheckedJoint`],
//! whose [`CheckedJoint::to_document`] is the file the CLI writes. On a
//! site each line alone is calibrated from the soundings the planes stage
//! prepared, before the shared surface, so that the surveys can be released
//! before the surface's factorisation, the largest work space
//! ([`calibrate_joint_releasing`] lets a face return that memory).

use crate::{AppError, CalibrateOptions, Surface};
use wobble_calibrate::{
    CalibrateError, Calibration, CalibrationConfig, Parameter, PerLine, ProgressEvent, SiteCalibration,
};
use wobble_survey::{CalibrationDocument, Installation, Survey};

/// Whether `line_count` lines calibrated jointly with `options` are first
/// tried on one shared seabed surface: several lines, and no plane or
/// quadric asked for.
pub fn uses_site_surface(line_count: usize, options: &CalibrateOptions) -> bool {
    line_count > 1 && matches!(options.surface, None | Some(Surface::Seabed))
}

/// The joint estimate.
#[derive(Debug, Clone)]
pub enum JointEstimate {
    /// One shared seabed surface.
    Site(Box<SiteCalibration>),
    /// One parameter vector, a plane (or quadric) per line.
    Planes(Box<Calibration>),
}

/// Each line calibrated alone against the joint estimate.
#[derive(Debug, Clone)]
pub struct LineChecks {
    /// Each line's own calibration (the wobble errors, with its own plane or
    /// quadric), or why it has none.
    pub per_line: PerLine,
    /// Lines whose own estimate differs from the joint one by more than 3
    /// combined σ: (line index, parameter, difference in combined σ).
    pub inconsistent: Vec<(usize, Parameter, f64)>,
}

/// A parameter of the planes stage of a site, against the site estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanesComparison {
    /// The parameter.
    pub parameter: Parameter,
    /// Its estimate with a plane per line (SI).
    pub planes: f64,
    /// That estimate's 1σ (SI), when available.
    pub planes_sigma: Option<f64>,
    /// Planes minus site, in combined σ, when both have a σ.
    pub minus_site_sigmas: Option<f64>,
}

/// The lines calibrated jointly, and each line alone.
#[derive(Debug, Clone)]
pub struct JointRun {
    /// The lines' names, in order.
    pub names: Vec<String>,
    /// The first line's installation as recorded.
    recorded_installation: Installation,
    /// The estimate.
    pub estimate: JointEstimate,
    /// Why the shared seabed surface, tried by default, gave way to a plane
    /// per line for the wobble errors: the lines do not overlap.
    pub no_overlap: Option<CalibrateError>,
    /// Each line alone.
    checks: LineChecks,
}

/// The lines calibrated jointly and checked alone.
#[derive(Debug, Clone)]
pub struct CheckedJoint {
    /// The lines' names, in order.
    pub names: Vec<String>,
    /// The first line's installation as recorded (the one the corrected
    /// installation starts from).
    pub recorded_installation: Installation,
    /// The estimate.
    pub estimate: JointEstimate,
    /// See [`JointRun::no_overlap`].
    pub no_overlap: Option<CalibrateError>,
    /// Each line alone.
    pub checks: LineChecks,
}

impl JointEstimate {
    /// The joint calibration (on a site, the one with the shared surface).
    pub fn calibration(&self) -> &Calibration {
        match self {
            Self::Site(site) => &site.calibration,
            Self::Planes(joint) => joint,
        }
    }

    /// On a site, each parameter of the planes stage against the site
    /// estimate (what the seabed's relief does to a plane per line); empty
    /// with planes.
    pub fn planes_comparison(&self) -> Vec<PlanesComparison> {
        let Self::Site(site) = self else {
            return Vec::new();
        };
        let (site_values, plane_values) = (
            site.calibration.parameters.to_all_array(),
            site.planes.parameters.to_all_array(),
        );
        site.planes
            .solved
            .members()
            .into_iter()
            .map(|p| {
                let k = p.index();
                let minus_site_sigmas = match (site.planes.sigma[k], site.calibration.sigma[k]) {
                    (Some(a), Some(b)) => Some((plane_values[k] - site_values[k]) / (a * a + b * b).sqrt()),
                    _ => None,
                };
                PlanesComparison {
                    parameter: p,
                    planes: plane_values[k],
                    planes_sigma: site.planes.sigma[k],
                    minus_site_sigmas,
                }
            })
            .collect()
    }
}

impl JointRun {
    /// What the CLI notes when the lines did not overlap and a plane per
    /// line was used instead (`None` otherwise).
    pub fn fallback_note(&self) -> Option<String> {
        self.no_overlap.as_ref().map(|e| {
            format!(
                "{e}; calibrating the wobble errors with a plane per line instead (no boresight or sound speed \
                 without a shared seabed)"
            )
        })
    }

    /// The first line's installation as recorded.
    pub fn recorded_installation(&self) -> &Installation {
        &self.recorded_installation
    }

    /// The run with each line's own calibration and the lines that disagree
    /// with the joint estimate.
    pub fn check_lines(self) -> CheckedJoint {
        CheckedJoint {
            names: self.names,
            recorded_installation: self.recorded_installation,
            estimate: self.estimate,
            no_overlap: self.no_overlap,
            checks: self.checks,
        }
    }
}

impl CheckedJoint {
    /// The calibration.json document: the joint estimate (on a site with
    /// `seabed_surface`, `observability` and `planes_estimate`), the lines'
    /// names, each line's own calibration and the inconsistent lines.
    pub fn to_document(&self) -> CalibrationDocument {
        let mut doc = match &self.estimate {
            JointEstimate::Site(site) => site.to_document(),
            JointEstimate::Planes(joint) => joint.to_document(),
        };
        wobble_calibrate::add_per_line(&mut doc, &self.names, &self.checks.per_line, &self.checks.inconsistent);
        doc
    }
}

/// Calibrates `lines` (name, survey) with one parameter vector. Several
/// lines without a plane or quadric asked for ([`uses_site_surface`]) are
/// calibrated on one shared seabed surface, all nine parameters unless
/// `options.solve` says otherwise; if they do not overlap and neither the
/// surface nor a site error was asked for, the wobble errors are
/// calibrated with a plane per line instead ([`JointRun::no_overlap`]
/// says why). Otherwise a plane (or quadric) per line, which cannot
/// determine the site errors.
pub fn calibrate_joint(
    lines: Vec<(String, Survey)>,
    options: &CalibrateOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<JointRun, AppError> {
    calibrate_joint_releasing(lines, options, progress, &mut || {})
}

/// [`calibrate_joint`], calling `surveys_released` once the surveys are
/// dropped on a site (before the shared surface's factorisation), e.g. to
/// hand freed memory back to the system.
pub fn calibrate_joint_releasing(
    lines: Vec<(String, Survey)>,
    options: &CalibrateOptions,
    progress: &mut dyn FnMut(ProgressEvent),
    surveys_released: &mut dyn FnMut(),
) -> Result<JointRun, AppError> {
    if lines.is_empty() {
        return Err(AppError::NothingRead);
    }
    let (names, surveys): (Vec<String>, Vec<Survey>) = lines.into_iter().unzip();
    if uses_site_surface(surveys.len(), options) {
        let config = options.site_config()?;
        match wobble_calibrate::prepare_site_and_lines(&surveys, &config, &options.site_options(), progress) {
            Ok((prepared, per_line)) => {
                let recorded_installation = surveys[0].installation().clone();
                // Surveys the site's calibration does not read again can go
                // before the surface's factorisation.
                let kept = if prepared.needs_surveys() {
                    Some(surveys)
                } else {
                    drop(surveys);
                    surveys_released();
                    None
                };
                let site = prepared
                    .calibrate(kept.as_deref(), progress)
                    .map_err(AppError::CalibrateSite)?;
                let inconsistent = wobble_calibrate::inconsistent_lines(&per_line, &config, &site.calibration);
                return Ok(JointRun {
                    names,
                    recorded_installation,
                    estimate: JointEstimate::Site(Box::new(site)),
                    no_overlap: None,
                    checks: LineChecks { per_line, inconsistent },
                });
            }
            Err(e @ CalibrateError::NoOverlap { .. })
                if options.surface.is_none() && !options.solve.is_some_and(|s| s.has_site()) =>
            {
                let config = CalibrationConfig {
                    solve: config.solve.wobble_part(),
                    ..config
                };
                return planes(names, surveys, config, Some(e), progress);
            }
            Err(source) => return Err(AppError::CalibrateSite(source)),
        }
    }
    let config = options.config()?;
    if config.solve.has_site() {
        return Err(AppError::SiteErrorsNeedASite);
    }
    planes(names, surveys, config, None, progress)
}

/// The joint calibration with a plane (or quadric) per line, with its
/// per-line checks.
fn planes(
    names: Vec<String>,
    surveys: Vec<Survey>,
    config: CalibrationConfig,
    no_overlap: Option<CalibrateError>,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<JointRun, AppError> {
    let joint = wobble_calibrate::calibrate_joint(&surveys, &config, progress).map_err(AppError::CalibrateJoint)?;
    Ok(JointRun {
        names,
        recorded_installation: surveys[0].installation().clone(),
        estimate: JointEstimate::Planes(Box::new(joint.joint)),
        no_overlap,
        checks: LineChecks {
            per_line: joint.per_line,
            inconsistent: joint.inconsistent,
        },
    })
}
