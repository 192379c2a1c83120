//! What the smoothing and noise checks do with a move they measured: a σ
//! widened to cover it, or a site error left out when the widened σ is more
//! than it may report.

use crate::observability::{self, LeftOutReason};
use crate::params::{Parameter, ParameterSet};
use faer::Mat;

/// A parameter whose σ a check widened and which is still reported.
pub(super) struct Widened {
    /// Its position in the solved set.
    pub(super) index: usize,
    /// The parameter.
    pub(super) parameter: Parameter,
    /// The move the check measured (signed, SI).
    pub(super) shift: f64,
    /// Its σ before, SI.
    pub(super) sigma: f64,
    /// Its σ after, `√(σ² + shift²)`, SI.
    pub(super) widened: f64,
}

/// For each solved parameter (`set`'s members, `shifts` in their order)
/// that moved by more than `limit_sigmas` of its σ: its row and column of
/// the covariance `c` scaled so that its σ becomes `√(σ² + shift²)` (the
/// correlations kept). A site error whose widened σ exceeds its reportable
/// σ is then not reported (taken out of `report`, left out with
/// `reason(|shift|, σ)`, still in the adjustment as a nuisance). Returns
/// the others still reported, for the check's warnings.
pub(super) fn widen_to_cover(
    c: &mut Mat<f64>,
    set: &ParameterSet,
    shifts: &[f64],
    limit_sigmas: f64,
    report: &mut ParameterSet,
    left_out: &mut Vec<observability::LeftOut>,
    reason: impl Fn(f64, f64) -> LeftOutReason,
) -> Vec<Widened> {
    let mut kept = Vec::new();
    for (index, (&parameter, &shift)) in set.members().iter().zip(shifts).enumerate() {
        let sigma = c[(index, index)].max(0.0).sqrt();
        if !(shift.abs() > limit_sigmas * sigma) {
            continue;
        }
        let widened = sigma.hypot(shift);
        let factor = widened / sigma.max(f64::MIN_POSITIVE);
        for j in 0..c.nrows() {
            c[(index, j)] *= factor;
            c[(j, index)] *= factor;
        }
        if !report.contains(parameter) {
            continue;
        }
        if parameter.is_site() && widened > observability::reportable_sigma(parameter) {
            *report = report.without(parameter);
            left_out.push(observability::LeftOut {
                parameter,
                reason: reason(shift.abs(), sigma),
                advice: observability::advice(parameter),
                solved_as_nuisance: true,
            });
        } else {
            kept.push(Widened {
                index,
                parameter,
                shift,
                sigma,
                widened,
            });
        }
    }
    kept
}
