//! The split-half check: the line's first and second half calibrated alone,
//! each parameter's difference set against the halves' combined σ.
//!
//! The σ a calibration reports (s²(JᵀJ)⁻¹) holds when the residuals about
//! the surface are independent noise. Seabed relief the surface cannot
//! follow, or an error the model lacks, makes them correlated, and the σ
//! then says nothing of the real error. Two halves of one line share the
//! installation, so a well-modelled line gives halves that agree within
//! their σ; halves that differ by more than [`SplitHalf::LIMIT_SIGMA`]
//! combined σ show that the σ cannot be trusted for that parameter.
//!
//! [`calibrate_supported`] acts on the check: a parameter the halves do
//! not support is not estimated (it stays at its `start` value, no error
//! by default), the others are solved again and checked again, until every
//! parameter left is supported or none is.

use wobble_survey::Survey;

use crate::calibrate::{Calibration, calibrate};
use crate::config::CalibrationConfig;
use crate::error::{CalibrateError, Insufficient};
use crate::params::{Parameter, ParameterSet};
use crate::warning::{Warning, WarningCode};

/// One parameter compared between the halves (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfComparison {
    /// The parameter.
    pub parameter: Parameter,
    /// Estimate of the first half.
    pub first: f64,
    /// Estimate of the second half.
    pub second: f64,
    /// `second − first`.
    pub difference: f64,
    /// `√(σ₁² + σ₂²)`, the σ of the difference if the halves' σ held.
    pub combined_sigma: f64,
    /// `|difference| / combined_sigma`.
    pub z: f64,
    /// Either half ended on a search bound for this parameter.
    pub on_bound: bool,
}

impl HalfComparison {
    /// The halves agree within [`SplitHalf::LIMIT_SIGMA`] and neither
    /// ended on a bound.
    pub fn consistent(&self) -> bool {
        !self.on_bound && self.z.is_finite() && self.z <= SplitHalf::LIMIT_SIGMA
    }
}

/// The two halves' calibrations and their comparison.
#[derive(Debug, Clone)]
pub struct SplitHalf {
    /// Ping positions of the first half, `start..end`.
    pub first_pings: (usize, usize),
    /// Ping positions of the second half.
    pub second_pings: (usize, usize),
    /// The first half calibrated alone.
    pub first: Calibration,
    /// The second half calibrated alone.
    pub second: Calibration,
    /// Every solved parameter with a σ in both halves, in set order.
    pub comparisons: Vec<HalfComparison>,
}

impl SplitHalf {
    /// Halves farther apart than this many combined σ are inconsistent.
    pub const LIMIT_SIGMA: f64 = 3.0;

    /// The parameters whose halves disagree (or ended on a bound).
    pub fn inconsistent(&self) -> Vec<Parameter> {
        self.comparisons
            .iter()
            .filter(|c| !c.consistent())
            .map(|c| c.parameter)
            .collect()
    }
}

/// Calibrates the first and second half of the pings `config` selects
/// (all, or its `ping_range`) alone, with `config` otherwise unchanged, and
/// compares them.
pub fn split_half(survey: &Survey, config: &CalibrationConfig) -> Result<SplitHalf, CalibrateError> {
    let (start, end) = config
        .selection
        .ping_range
        .unwrap_or((0, survey.pings().len()))
        .clamp_to(survey.pings().len());
    let mid = start + (end - start) / 2;
    let half = |range: (usize, usize)| {
        let mut c = config.clone();
        c.selection.ping_range = Some(range);
        calibrate(survey, &c, &mut |_| {})
    };
    let (first_pings, second_pings) = ((start, mid), (mid, end));
    let first = half(first_pings)?;
    let second = half(second_pings)?;
    let comparisons = compare(&first, &second, config);
    Ok(SplitHalf {
        first_pings,
        second_pings,
        first,
        second,
        comparisons,
    })
}

/// Per solved parameter with a σ in both calibrations.
fn compare(first: &Calibration, second: &Calibration, config: &CalibrationConfig) -> Vec<HalfComparison> {
    let (values_1, values_2) = (first.parameters.to_array(), second.parameters.to_array());
    config
        .solve
        .members()
        .into_iter()
        .filter_map(|parameter| {
            let i = parameter.index();
            let (s1, s2) = (first.sigma[i]?, second.sigma[i]?);
            let (a, b) = (values_1[i], values_2[i]);
            let combined_sigma = s1.hypot(s2);
            let on_bound = [a, b].iter().any(|&v| config.bounds.on_bound(parameter, v));
            Some(HalfComparison {
                parameter,
                first: a,
                second: b,
                difference: b - a,
                combined_sigma,
                z: (b - a).abs() / combined_sigma,
                on_bound,
            })
        })
        .collect()
}

/// A calibration of only the parameters the line supports.
#[derive(Debug, Clone)]
pub struct SupportedCalibration {
    /// The final calibration: every solved parameter's halves agree.
    pub calibration: Calibration,
    /// Every split-half check made, in order: the first on the requested
    /// parameters, each next one on those left.
    pub checks: Vec<SplitHalf>,
    /// The parameters not estimated, in the order they were dropped.
    pub dropped: Vec<Parameter>,
}

impl SplitHalf {
    /// This check as a `calibration.json` value (display units: latency in
    /// ms, yaw in degrees, as the CLI prints them; `unit` names them).
    pub fn to_json(&self) -> serde_json::Value {
        let rows: Vec<serde_json::Value> = self
            .comparisons
            .iter()
            .map(|c| {
                let p = c.parameter;
                serde_json::json!({
                    "parameter": p.file_key(),
                    "unit": p.display_unit(),
                    "first": p.to_display(c.first),
                    "second": p.to_display(c.second),
                    "difference": p.to_display(c.difference),
                    "combined_sigma": p.to_display(c.combined_sigma),
                    "z": c.z,
                    "on_bound": c.on_bound,
                    "consistent": c.consistent(),
                })
            })
            .collect();
        serde_json::json!({
            "first_pings": [self.first_pings.0, self.first_pings.1],
            "second_pings": [self.second_pings.0, self.second_pings.1],
            "limit_sigma": Self::LIMIT_SIGMA,
            "parameters": rows,
        })
    }
}

impl SupportedCalibration {
    /// One warning per parameter not estimated, saying why.
    pub fn warnings(&self) -> Vec<Warning> {
        self.checks
            .iter()
            .flat_map(|h| h.comparisons.iter().filter(|c| !c.consistent()))
            .map(|c| {
                let why = if c.on_bound {
                    "a half ended on its search bound".to_string()
                } else {
                    format!(
                        "the halves differ by {:.1} combined σ (more than {})",
                        c.z,
                        SplitHalf::LIMIT_SIGMA
                    )
                };
                Warning::new(
                    WarningCode::SplitHalfDisagrees,
                    format!(
                        "{}: not estimated (held at no error): {why}; the line does not support this estimate",
                        c.parameter.cli_name()
                    ),
                )
            })
            .collect()
    }
}

/// Calibrates `survey` with only the parameters of `config.solve` whose
/// halves agree ([`split_half`]): the others are dropped (held at
/// `config.start`) and the rest solved and checked again, until all left
/// agree. Refuses with [`CalibrateError::InsufficientData`] naming them
/// when no parameter is supported.
pub fn calibrate_supported(
    survey: &Survey,
    config: &CalibrationConfig,
) -> Result<SupportedCalibration, CalibrateError> {
    let mut solve = config.solve;
    let mut checks = Vec::new();
    let mut dropped = Vec::new();
    loop {
        let mut c = config.clone();
        c.solve = solve;
        let check = split_half(survey, &c)?;
        let inconsistent = check.inconsistent();
        checks.push(check);
        if inconsistent.is_empty() {
            let calibration = calibrate(survey, &c, &mut |_| {})?;
            return Ok(SupportedCalibration {
                calibration,
                checks,
                dropped,
            });
        }
        let left: Vec<Parameter> = solve
            .members()
            .into_iter()
            .filter(|p| !inconsistent.contains(p))
            .collect();
        dropped.extend(inconsistent);
        if left.is_empty() {
            return Err(Insufficient::NoneSupported {
                limit_sigma: SplitHalf::LIMIT_SIGMA,
                dropped,
            }
            .into());
        }
        solve = left.into_iter().fold(ParameterSet::none(), ParameterSet::with);
    }
}

/// A ping range clamped to `n` pings.
trait ClampTo {
    fn clamp_to(self, n: usize) -> (usize, usize);
}

impl ClampTo for (usize, usize) {
    fn clamp_to(self, n: usize) -> (usize, usize) {
        let end = self.1.min(n);
        (self.0.min(end), end)
    }
}
