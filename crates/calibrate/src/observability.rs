//! What a set of lines can determine, from the information matrix `JᵀMJ`
//! of the site adjustment (the seabed surface and the line offsets
//! eliminated): each parameter's σ, the pairs that trade off, the weakest
//! direction in parameter space, and which parameters cannot be reported.
//!
//! Parameters are compared in units of their *reportable σ*
//! ([`reportable_sigma`]), the largest 1σ at which an estimate is still
//! worth writing down. In those units the information matrix is
//! `Ĩ = L·I·L` (L the diagonal of reportable σs); its smallest eigenvalue
//! λ and eigenvector v are the weakest direction, known to `σ̂/√λ`
//! reportable σs. A parameter is left out when the matrix is singular and
//! it leads the null direction, when the others explain nearly all of its
//! information (it is seen only in a combination with them), or when its σ
//! exceeds its reportable σ.

use crate::params::{Parameter, ParameterSet};
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};

/// The largest 1σ (SI units) at which an estimate of `p` is still worth
/// reporting: beyond it the number would mislead more than it helps
/// (latency 5 ms, roll scale 0.005, yaw misalignment 0.5°, lever arms
/// 0.25 m, boresight roll 0.05°, pitch 0.15°, heading 0.3°, surface sound
/// speed 1.5 m/s; a patch test aims at a few hundredths of a degree).
pub fn reportable_sigma(p: Parameter) -> f64 {
    match p {
        Parameter::Latency => 5e-3,
        Parameter::RollScale => 5e-3,
        Parameter::YawMisalignment => 0.5f64.to_radians(),
        Parameter::LeverArmX | Parameter::LeverArmY => 0.25,
        Parameter::BoresightRoll => 0.05f64.to_radians(),
        Parameter::BoresightPitch => 0.15f64.to_radians(),
        Parameter::BoresightHeading => 0.3f64.to_radians(),
        Parameter::SurfaceSoundSpeed => 1.5,
    }
}

/// What line would let a site determine `p`.
pub fn advice(p: Parameter) -> &'static str {
    match p {
        Parameter::BoresightRoll => "run each line's reciprocal (the same track in the opposite direction)",
        Parameter::BoresightPitch => {
            "run a reciprocal pair up and down a slope of a few degrees, or over a feature along the track"
        }
        Parameter::BoresightHeading => {
            "add a line crossing the others over a slope or relief, or a parallel line offset by about half a \
             swath over a feature"
        }
        Parameter::SurfaceSoundSpeed => {
            "add lines over a slope across the track, or measure the sound speed at the transducer and fix it"
        }
        Parameter::Latency => "run lines with more roll and pitch motion, or over a slope at two speeds",
        Parameter::RollScale | Parameter::LeverArmY => "run lines with more roll motion",
        Parameter::YawMisalignment | Parameter::LeverArmX => "run lines with more pitch motion",
    }
}

/// Why a parameter was not reported.
#[derive(Debug, Clone, PartialEq)]
pub enum LeftOutReason {
    /// The lines carry no information on it that the others and the seabed
    /// do not absorb: it leads the information matrix's null direction.
    NotObservable {
        /// The other parameters of that direction and their components
        /// (the direction has unit length in reportable-σ units).
        direction: Vec<(Parameter, f64)>,
    },
    /// Its σ exceeds its reportable σ.
    TooUncertain {
        /// 1σ, SI.
        sigma: f64,
        /// The reportable σ, SI.
        reportable: f64,
    },
    /// Its estimate follows the seabed surface's smoothness, not the data:
    /// it moved by `shift` (several `sigma`) when the surface was made
    /// twice as flexible, by more than its reportable σ.
    SetBySmoothing {
        /// How far the estimate moved, SI.
        shift: f64,
        /// Its 1σ from the data alone, SI.
        sigma: f64,
    },
    /// Its estimate is biased by the soundings' own noise by more than its
    /// reportable σ: it moved by `shift` (several `sigma`) when the noise
    /// variance was doubled.
    SetByNoise {
        /// How far the estimate moved, SI (about its bias).
        shift: f64,
        /// Its 1σ before the check, SI.
        sigma: f64,
    },
}

/// A parameter the site could not determine.
#[derive(Debug, Clone, PartialEq)]
pub struct LeftOut {
    /// The parameter.
    pub parameter: Parameter,
    /// Why.
    pub reason: LeftOutReason,
    /// The line that would fix it.
    pub advice: &'static str,
    /// Whether it stayed in the adjustment, unreported, so that the
    /// reported parameters' σ carry its trade-off with them (else it was
    /// held at its start value: no data constrain it).
    pub solved_as_nuisance: bool,
}

impl std::fmt::Display for LeftOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.parameter;
        match &self.reason {
            LeftOutReason::NotObservable { direction } => {
                write!(f, "{} is not observable with these lines", p.cli_name())?;
                let others: Vec<String> = direction
                    .iter()
                    .filter(|(q, c)| *q != p && c.abs() >= 0.2)
                    .map(|(q, _)| q.cli_name().to_string())
                    .collect();
                if !others.is_empty() {
                    write!(f, " (it trades off against {})", others.join(", "))?;
                }
            }
            LeftOutReason::TooUncertain { sigma, reportable } => write!(
                f,
                "{} is not determined well enough to report (1σ {:.4} {} > {:.4} {})",
                p.cli_name(),
                p.to_display(*sigma),
                p.display_unit(),
                p.to_display(*reportable),
                p.display_unit()
            )?,
            LeftOutReason::SetBySmoothing { shift, sigma } => write!(
                f,
                "{} is set by the seabed surface's smoothness, not by the data (it moves by {:.4} {}, {:.0}σ, when the surface is made twice as flexible)",
                p.cli_name(),
                p.to_display(*shift),
                p.display_unit(),
                shift / sigma.max(f64::MIN_POSITIVE)
            )?,
            LeftOutReason::SetByNoise { shift, sigma } => write!(
                f,
                "{} is biased by the soundings' noise by about its own σ or more (it moves by {:.4} {}, {:.0}σ, when the noise variance is doubled)",
                p.cli_name(),
                p.to_display(*shift),
                p.display_unit(),
                shift / sigma.max(f64::MIN_POSITIVE)
            )?,
        }
        if self.solved_as_nuisance {
            write!(f, ": solved with the others but not reported")?;
        } else {
            write!(f, ": held at its start value and not reported")?;
        }
        write!(f, "; to determine it, {}", self.advice)
    }
}

/// The weakest direction in parameter space.
#[derive(Debug, Clone, PartialEq)]
pub struct WeakDirection {
    /// Components in reportable-σ units (unit length), largest first.
    pub components: Vec<(Parameter, f64)>,
    /// 1σ along it, in reportable σs (1 = just reportable).
    pub sigma_reportable: f64,
}

impl std::fmt::Display for WeakDirection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let terms: Vec<String> = self
            .components
            .iter()
            .filter(|(_, c)| c.abs() >= 0.2)
            .map(|(p, c)| format!("{:+.2}·{}", c, p.cli_name()))
            .collect();
        write!(
            f,
            "the least determined combination is {} (1σ along it: {:.2} of the reportable σs)",
            terms.join(" "),
            self.sigma_reportable
        )
    }
}

/// A strongly correlated pair of solved parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correlated {
    /// First.
    pub a: Parameter,
    /// Second.
    pub b: Parameter,
    /// Their correlation.
    pub correlation: f64,
}

/// What the site determined.
#[derive(Debug, Clone, PartialEq)]
pub struct Observability {
    /// What was asked for.
    pub requested: Vec<Parameter>,
    /// What was reported.
    pub solved: Vec<Parameter>,
    /// What was left out, and why.
    pub left_out: Vec<LeftOut>,
    /// The weakest direction among the solved parameters.
    pub weakest: Option<WeakDirection>,
    /// Solved pairs correlated above 0.9.
    pub correlated: Vec<Correlated>,
}

impl Observability {
    /// The `observability` object of calibration.json: parameters by their
    /// file keys, values in file units.
    pub fn to_json(&self) -> serde_json::Value {
        let keys = |ps: &[Parameter]| ps.iter().map(|p| p.file_key()).collect::<Vec<_>>();
        let left_out: Vec<serde_json::Value> = self
            .left_out
            .iter()
            .map(|l| {
                let mut v = serde_json::json!({
                    "parameter": l.parameter.file_key(),
                    "message": l.to_string(),
                    "advice": l.advice,
                });
                match &l.reason {
                    LeftOutReason::NotObservable { direction } => {
                        v["kind"] = "not_observable".into();
                        v["direction"] = direction
                            .iter()
                            .map(|(p, c)| (p.file_key().to_string(), serde_json::Value::from(*c)))
                            .collect::<serde_json::Map<_, _>>()
                            .into();
                    }
                    LeftOutReason::TooUncertain { sigma, reportable } => {
                        v["kind"] = "too_uncertain".into();
                        v["sigma"] = l.parameter.to_file(*sigma).into();
                        v["reportable_sigma"] = l.parameter.to_file(*reportable).into();
                    }
                    LeftOutReason::SetBySmoothing { shift, sigma } => {
                        v["kind"] = "set_by_smoothing".into();
                        v["shift"] = l.parameter.to_file(*shift).into();
                        v["sigma"] = l.parameter.to_file(*sigma).into();
                    }
                    LeftOutReason::SetByNoise { shift, sigma } => {
                        v["kind"] = "set_by_noise".into();
                        v["shift"] = l.parameter.to_file(*shift).into();
                        v["sigma"] = l.parameter.to_file(*sigma).into();
                    }
                }
                v
            })
            .collect();
        serde_json::json!({
            "requested": keys(&self.requested),
            "solved": keys(&self.solved),
            "left_out": left_out,
            "weakest": self.weakest.as_ref().map(|w| serde_json::json!({
                "components": w.components.iter()
                    .map(|(p, c)| (p.file_key().to_string(), serde_json::Value::from(*c)))
                    .collect::<serde_json::Map<_, _>>(),
                "sigma_in_reportable_sigmas": w.sigma_reportable,
                "message": w.to_string(),
            })),
            "correlated": self.correlated.iter().map(|c| serde_json::json!({
                "a": c.a.file_key(), "b": c.b.file_key(), "correlation": c.correlation,
            })).collect::<Vec<_>>(),
        })
    }
}

/// The parameters' information matrix with the nuisance unknowns
/// eliminated: `A_pp − A_po·A_oo⁻¹·A_op` of the u×u row-major `a` whose
/// first `k` unknowns are parameters. `None` if the nuisance block is
/// singular.
pub fn parameter_information(a: &[f64], u: usize, k: usize) -> Option<Mat<f64>> {
    let pp = Mat::<f64>::from_fn(k, k, |i, j| a[i * u + j]);
    let o = u - k;
    if o == 0 {
        return Some(pp);
    }
    let oo = Mat::<f64>::from_fn(o, o, |i, j| a[(k + i) * u + k + j]);
    let op = Mat::<f64>::from_fn(o, k, |i, j| a[(k + i) * u + j]);
    let inv = oo.llt(Side::Lower).ok()?.inverse();
    let schur = &pp - op.transpose() * (&inv * &op);
    Some(schur)
}

/// A matrix in reportable-σ units: `L·I·L`.
fn scaled(information: &Mat<f64>, members: &[Parameter]) -> Mat<f64> {
    let k = members.len();
    Mat::<f64>::from_fn(k, k, |i, j| {
        information[(i, j)] * reportable_sigma(members[i]) * reportable_sigma(members[j])
    })
}

/// The smallest eigenvalue and its eigenvector of a symmetric matrix.
fn weakest_eigen(m: &Mat<f64>) -> Option<(f64, Vec<f64>, f64)> {
    let k = m.nrows();
    if k == 0 {
        return None;
    }
    let e = m.self_adjoint_eigen(Side::Lower).ok()?;
    let s = e.S().column_vector();
    let u = e.U();
    let largest = (0..k).map(|i| s[i].abs()).fold(0.0, f64::max);
    Some((s[0], (0..k).map(|i| u[(i, 0)]).collect(), largest))
}

/// Above this variance inflation (the others explain more than 99 % of a
/// site error's information) the lines see only a combination of it with
/// the others, which a model error anywhere would bias: it is not
/// separately observable.
const MAX_INFLATION: f64 = 100.0;

/// Below this ratio of the smallest to the largest eigenvalue (in
/// reportable-σ units) the matrix is singular: no data separate the
/// direction.
const SINGULAR: f64 = 1e-10;

/// What a site solves and what it reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    /// Solved: the requested parameters less those no data constrain.
    pub solve: ParameterSet,
    /// Reported: the solved ones less the site errors the lines cannot
    /// separate or determine well enough (those stay in the adjustment as
    /// nuisances, so that the reported parameters' σ carry the trade-off).
    pub report: ParameterSet,
    /// What is not reported, and why.
    pub left_out: Vec<LeftOut>,
}

/// Chooses what to solve and report from `requested`, given the
/// information matrix `information` of all requested parameters (SI,
/// nuisances eliminated) and the noise variance:
///
/// 1. while the matrix is singular, the parameter leading its null
///    direction (a site error first when one takes part) is fixed at its
///    start value: no data constrain it;
/// 2. on what remains, a §3b site error that the others explain to more
///    than 99 % (variance inflation above 100; of several, the one known
///    least well in reportable σs first, the rest judged without it), or
///    whose σ exceeds its reportable σ, is solved but not reported.
///
/// The five wobble errors are always reported unless no data constrain
/// them at all.
pub fn choose(requested: &ParameterSet, information: &Mat<f64>, noise_variance_m2: f64) -> Choice {
    let all = requested.members();
    let mut keep: Vec<usize> = (0..all.len()).collect();
    let mut left_out = Vec::new();
    let sub = |keep: &[usize]| Mat::<f64>::from_fn(keep.len(), keep.len(), |i, j| information[(keep[i], keep[j])]);
    let mut inverse = None;
    while !keep.is_empty() {
        let members: Vec<Parameter> = keep.iter().map(|&i| all[i]).collect();
        let m = scaled(&sub(&keep), &members);
        let Some((lambda, v, largest)) = weakest_eigen(&m) else {
            break;
        };
        let singular = !(lambda > SINGULAR * largest) || !(largest > 0.0);
        if !singular {
            inverse = m.llt(Side::Lower).ok().map(|llt| (m.clone(), llt.inverse()));
            break;
        }
        // The null direction's leading parameter, a site error first when
        // one takes a real part in it.
        let lead = |site_only: bool| {
            (0..members.len())
                .filter(|&i| !site_only || members[i].is_site())
                .max_by(|&i, &j| v[i].abs().total_cmp(&v[j].abs()))
        };
        let Some(i) = lead(true).filter(|&i| v[i].abs() >= 0.2).or_else(|| lead(false)) else {
            break;
        };
        let mut direction: Vec<(Parameter, f64)> = members.iter().copied().zip(v.iter().copied()).collect();
        direction.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        left_out.push(LeftOut {
            parameter: members[i],
            reason: LeftOutReason::NotObservable { direction },
            advice: advice(members[i]),
            solved_as_nuisance: false,
        });
        keep.remove(i);
    }
    let solve = ParameterSet::from_members(&keep.iter().map(|&i| all[i]).collect::<Vec<_>>());
    let mut report = solve;
    if let Some((m, inv)) = inverse {
        let members = solve.members();
        // Site errors the others explain to more than 99 %, one at a time:
        // of those above the limit, the one known least well (σ in
        // reportable σs) first, then the rest judged without it.
        let mut candidates: Vec<usize> = (0..members.len()).collect();
        loop {
            let sub = Mat::<f64>::from_fn(candidates.len(), candidates.len(), |i, j| {
                m[(candidates[i], candidates[j])]
            });
            let Ok(llt) = sub.llt(Side::Lower) else {
                break;
            };
            let sub_inv = llt.inverse();
            let worst = (0..candidates.len())
                .filter(|&i| members[candidates[i]].is_site())
                // Variance inflation `(I⁻¹)_ii · I_ii` = 1 / (1 − R²), R²
                // the share of its information the others explain.
                .filter(|&i| sub_inv[(i, i)] * sub[(i, i)] > MAX_INFLATION)
                .max_by(|&i, &j| sub_inv[(i, i)].total_cmp(&sub_inv[(j, j)]));
            let Some(i) = worst else {
                break;
            };
            // The direction it trades along: its row of the covariance.
            let norm = (0..candidates.len())
                .map(|j| sub_inv[(i, j)].powi(2))
                .sum::<f64>()
                .sqrt();
            let mut direction: Vec<(Parameter, f64)> = (0..candidates.len())
                .map(|j| (members[candidates[j]], sub_inv[(i, j)] / norm))
                .collect();
            direction.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
            let p = members[candidates[i]];
            left_out.push(LeftOut {
                parameter: p,
                reason: LeftOutReason::NotObservable { direction },
                advice: advice(p),
                solved_as_nuisance: true,
            });
            report = report.without(p);
            candidates.remove(i);
        }
        // The reported site errors' σ, with every nuisance in.
        for (i, &p) in members.iter().enumerate() {
            let sigma_ratio = (noise_variance_m2 * inv[(i, i)]).max(0.0).sqrt();
            if p.is_site() && report.contains(p) && sigma_ratio > 1.0 {
                let reportable = reportable_sigma(p);
                left_out.push(LeftOut {
                    parameter: p,
                    reason: LeftOutReason::TooUncertain {
                        sigma: sigma_ratio * reportable,
                        reportable,
                    },
                    advice: advice(p),
                    solved_as_nuisance: true,
                });
                report = report.without(p);
            }
        }
    }
    Choice {
        solve,
        report,
        left_out,
    }
}

/// The weakest direction and the strongly correlated pairs of the solved
/// parameters, from their covariance (SI, set order).
pub fn describe(members: &[Parameter], covariance: &Mat<f64>) -> (Option<WeakDirection>, Vec<Correlated>) {
    let k = members.len();
    let mut correlated = Vec::new();
    for i in 0..k {
        for j in 0..i {
            let r = covariance[(i, j)] / (covariance[(i, i)] * covariance[(j, j)]).sqrt().max(f64::MIN_POSITIVE);
            if r.abs() > 0.9 {
                correlated.push(Correlated {
                    a: members[j],
                    b: members[i],
                    correlation: r,
                });
            }
        }
    }
    // Information in reportable-σ units: the inverse of the scaled
    // covariance (which holds the noise variance, so σ along a direction is
    // 1/√λ).
    let scaled_cov = Mat::<f64>::from_fn(k, k, |i, j| {
        covariance[(i, j)] / (reportable_sigma(members[i]) * reportable_sigma(members[j]))
    });
    let weakest = scaled_cov.llt(Side::Lower).ok().and_then(|llt| {
        let information = llt.inverse();
        let (lambda, v, _) = weakest_eigen(&information)?;
        let mut components: Vec<(Parameter, f64)> = members.iter().copied().zip(v).collect();
        components.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        // A sign convention: the leading component positive.
        if components.first().is_some_and(|c| c.1 < 0.0) {
            for c in components.iter_mut() {
                c.1 = -c.1;
            }
        }
        Some(WeakDirection {
            components,
            sigma_reportable: (1.0 / lambda.max(f64::MIN_POSITIVE)).sqrt(),
        })
    });
    (weakest, correlated)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(members: &[Parameter], sigmas: &[f64], correlation: &[(usize, usize, f64)]) -> Mat<f64> {
        // Covariance with the given σs (SI) and correlations, inverted.
        let k = members.len();
        let mut c = Mat::<f64>::from_fn(k, k, |i, j| if i == j { sigmas[i] * sigmas[i] } else { 0.0 });
        for &(i, j, r) in correlation {
            c[(i, j)] = r * sigmas[i] * sigmas[j];
            c[(j, i)] = c[(i, j)];
        }
        c.llt(Side::Lower).expect("positive definite").inverse()
    }

    #[test]
    fn a_null_direction_leaves_out_its_site_parameter() {
        let set = ParameterSet::from_members(&[Parameter::Latency, Parameter::BoresightHeading]);
        // Heading carries no information at all.
        let mut m = Mat::<f64>::zeros(2, 2);
        m[(0, 0)] = 1.0 / (1e-4f64).powi(2);
        let c = choose(&set, &m, 1.0);
        let left = c.left_out;
        assert_eq!(c.solve.members(), vec![Parameter::Latency]);
        assert_eq!(c.report, c.solve);
        assert_eq!(left.len(), 1);
        assert!(!left[0].solved_as_nuisance);
        assert_eq!(left[0].parameter, Parameter::BoresightHeading);
        assert!(matches!(left[0].reason, LeftOutReason::NotObservable { .. }));
        assert!(
            left[0].to_string().contains("boresight_heading is not observable"),
            "{}",
            left[0]
        );
    }

    #[test]
    fn a_site_parameter_beyond_its_reportable_sigma_is_left_out_and_a_wobble_one_is_not() {
        let members = [
            Parameter::RollScale,
            Parameter::BoresightRoll,
            Parameter::BoresightPitch,
        ];
        let set = ParameterSet::from_members(&members);
        // Roll scale badly determined (kept: a wobble error), boresight roll
        // well, pitch at twice its reportable σ.
        let sigmas = [0.02, 0.01f64.to_radians(), 0.3f64.to_radians()];
        let m = info(&members, &sigmas, &[(0, 1, 0.5)]);
        let c = choose(&set, &m, 1.0);
        let left = c.left_out;
        assert_eq!(c.solve, set);
        assert_eq!(c.report.members(), vec![Parameter::RollScale, Parameter::BoresightRoll]);
        assert_eq!(left.len(), 1);
        assert!(left[0].solved_as_nuisance);
        match left[0].reason {
            LeftOutReason::TooUncertain { sigma, .. } => {
                assert!((sigma.to_degrees() - 0.3).abs() < 1e-9, "{}", sigma.to_degrees())
            }
            _ => panic!("{:?}", left[0]),
        }
    }

    #[test]
    fn a_site_error_seen_only_with_another_is_left_out() {
        let members = [Parameter::YawMisalignment, Parameter::BoresightHeading];
        let set = ParameterSet::from_members(&members);
        // Both well inside their reportable σ, but correlated 0.998.
        let sigmas = [0.05f64.to_radians(), 0.05f64.to_radians()];
        let m = info(&members, &sigmas, &[(0, 1, 0.998)]);
        let c = choose(&set, &m, 1.0);
        let left = c.left_out;
        assert_eq!(c.report.members(), vec![Parameter::YawMisalignment]);
        assert_eq!(left[0].parameter, Parameter::BoresightHeading);
        assert!(
            left[0].to_string().contains("trades off against yaw_misalignment"),
            "{}",
            left[0]
        );
        // At 0.9 it is kept.
        let m = info(&members, &sigmas, &[(0, 1, 0.9)]);
        assert_eq!(choose(&set, &m, 1.0).report, set);
    }

    #[test]
    fn the_weakest_direction_is_the_correlated_pair() {
        let members = [Parameter::RollScale, Parameter::BoresightRoll, Parameter::Latency];
        let sigmas = [1e-3, 0.02f64.to_radians(), 1e-4];
        let c = info(&members, &sigmas, &[(0, 1, 0.97)])
            .llt(Side::Lower)
            .expect("pd")
            .inverse();
        let (weakest, correlated) = describe(&members, &c);
        assert_eq!(correlated.len(), 1);
        assert!((correlated[0].correlation - 0.97).abs() < 1e-9);
        let w = weakest.expect("a direction");
        let names: Vec<Parameter> = w.components.iter().take(2).map(|c| c.0).collect();
        assert!(
            names.contains(&Parameter::RollScale) && names.contains(&Parameter::BoresightRoll),
            "{w}"
        );
        assert!(w.components[2].1.abs() < 0.05, "{w:?}");
    }

    #[test]
    fn schur_complement_eliminates_the_offsets() {
        // Two parameters and one offset; the offset correlates with the
        // first parameter.
        let a = [4.0, 1.0, 2.0, 1.0, 3.0, 0.0, 2.0, 0.0, 2.0];
        let p = parameter_information(&a, 3, 2).expect("regular");
        assert!((p[(0, 0)] - 2.0).abs() < 1e-12);
        assert!((p[(0, 1)] - 1.0).abs() < 1e-12);
        assert!((p[(1, 1)] - 3.0).abs() < 1e-12);
    }
}
