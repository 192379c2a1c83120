//! Warnings about a calibration: a stable code a script can act on, and the
//! sentence a user reads. calibration.json keeps the sentences in
//! `warnings` and the codes, in the same order, in `warning_codes`.

use serde::Serialize;

/// What a warning is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WarningCode {
    /// A parameter ended on its search bound.
    OnBound,
    /// A parameter's σ is a large part of its bounds.
    PoorlyDetermined,
    /// A parameter needs more pitch motion than the line has.
    NeedsPitch,
    /// A parameter needs more roll motion than the line has.
    NeedsRoll,
    /// Two parameters trade off against each other.
    Correlated,
    /// Selected soundings whose recorded geometry has no solution were left out.
    Unsolvable,
    /// One line over relief a plane cannot follow.
    Relief,
    /// The covariance is singular: no σ.
    NoUncertainty,
    /// A site cannot determine a parameter: it was not reported.
    NotObservable,
    /// A site determines a parameter too poorly to report it.
    TooUncertain,
    /// A parameter's estimate follows the seabed surface's smoothness: its
    /// σ was widened to cover that, or it was not reported.
    SetBySmoothing,
    /// A parameter's estimate is biased by the soundings' own noise: its σ
    /// was widened to cover that, or it was not reported.
    SetByNoise,
    /// The site refinement stopped at its iteration limit.
    NotConverged,
    /// The halves of a line disagree on a parameter: it was not estimated.
    SplitHalfDisagrees,
}

impl WarningCode {
    /// The code as calibration.json writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::OnBound => "on_bound",
            Self::PoorlyDetermined => "poorly_determined",
            Self::NeedsPitch => "needs_pitch",
            Self::NeedsRoll => "needs_roll",
            Self::Correlated => "correlated",
            Self::Unsolvable => "unsolvable",
            Self::Relief => "relief",
            Self::NoUncertainty => "no_uncertainty",
            Self::NotObservable => "not_observable",
            Self::TooUncertain => "too_uncertain",
            Self::SetBySmoothing => "set_by_smoothing",
            Self::SetByNoise => "set_by_noise",
            Self::NotConverged => "not_converged",
            Self::SplitHalfDisagrees => "split_half_disagrees",
        }
    }
}

/// One warning.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// What it is about.
    pub code: WarningCode,
    /// What the user reads.
    pub message: String,
}

impl Warning {
    /// A warning of `code` saying `message`.
    pub fn new(code: WarningCode, message: impl Into<String>) -> Self {
        Self {
            code,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_the_serde_names() {
        for code in [
            WarningCode::OnBound,
            WarningCode::PoorlyDetermined,
            WarningCode::NeedsPitch,
            WarningCode::NeedsRoll,
            WarningCode::Correlated,
            WarningCode::Unsolvable,
            WarningCode::Relief,
            WarningCode::NoUncertainty,
            WarningCode::NotObservable,
            WarningCode::TooUncertain,
            WarningCode::SetBySmoothing,
            WarningCode::SetByNoise,
            WarningCode::NotConverged,
            WarningCode::SplitHalfDisagrees,
        ] {
            assert_eq!(serde_json::to_value(code).expect("serialises"), code.as_str());
        }
    }
}
