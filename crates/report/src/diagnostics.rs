//! Numeric diagnostics: residuals about a fitted plane, residuals binned by
//! beam angle, the roll-rate diagnostic of Hughes Clarke (2003), and
//! histograms on shared bins.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use wobble_fitness::{SurfaceKind, fit_surface};

/// Statistics of residuals in one bin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BinStat {
    /// Bin centre (unit of the binned quantity).
    pub centre: f64,
    /// Mean residual, m.
    pub mean_m: f64,
    /// RMS residual, m.
    pub rms_m: f64,
    /// Residuals in the bin.
    pub count: usize,
}

/// Residuals (m) of points (north, east, depth) about the least-squares
/// plane (`wobble_fitness::fit_surface` with `SurfaceKind::Plane`); NaN for
/// non-finite points, which do not enter the fit.
pub fn plane_residuals(points: &[[f64; 3]]) -> Vec<f64> {
    let finite: Vec<usize> = (0..points.len())
        .filter(|&k| points[k].iter().all(|v| v.is_finite()))
        .collect();
    let pts: Vec<DVec3> = finite.iter().map(|&k| DVec3::from_array(points[k])).collect();
    let fit = fit_surface(&pts, SurfaceKind::Plane);
    let mut out = vec![f64::NAN; points.len()];
    for (k, r) in finite.iter().zip(fit.residuals) {
        out[*k] = r;
    }
    out
}

/// Bins `residual` by `x` in bins `[k·width, (k+1)·width)`; bins with fewer
/// than `min_count` finite pairs are left out. Sorted by centre.
pub fn bin_residuals(x: &[f64], residual: &[f64], width: f64, min_count: usize) -> Vec<BinStat> {
    let mut bins: std::collections::BTreeMap<i64, (usize, f64, f64)> = Default::default();
    if !(width > 0.0) {
        return Vec::new();
    }
    for (xv, r) in x.iter().zip(residual) {
        if !(xv.is_finite() && r.is_finite()) {
            continue;
        }
        let e = bins.entry((xv / width).floor() as i64).or_default();
        e.0 += 1;
        e.1 += r;
        e.2 += r * r;
    }
    bins.into_iter()
        .filter(|(_, (n, _, _))| *n >= min_count.max(1))
        .map(|(k, (n, s, s2))| BinStat {
            centre: (k as f64 + 0.5) * width,
            mean_m: s / n as f64,
            rms_m: (s2 / n as f64).sqrt(),
            count: n,
        })
        .collect()
}

/// The roll-rate diagnostic (Hughes Clarke 2003): outer-beam residuals
/// against the roll rate at transmit, port and starboard apart. A latency
/// shows as opposite slopes on the two sides; no slope after a good
/// correction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RollRateDiagnostic {
    /// Mean residual per roll-rate bin (centre in °/s), port outer beams.
    pub port: Vec<BinStat>,
    /// The same, starboard outer beams.
    pub starboard: Vec<BinStat>,
    /// Least-squares slope of port outer-beam residual on roll rate,
    /// m per °/s.
    pub port_slope_m_per_deg_s: f64,
    /// The same, starboard.
    pub starboard_slope_m_per_deg_s: f64,
}

/// Computes the [`RollRateDiagnostic`] for beams with |angle| ≥
/// `outer_beam_deg` (port: negative rx steering), roll-rate bins of
/// `bin_deg_s`, bins with fewer than `min_count` residuals left out.
pub fn roll_rate_diagnostic(
    beam_angle_deg: &[f64],
    roll_rate_deg_s: &[f64],
    residual: &[f64],
    outer_beam_deg: f64,
    bin_deg_s: f64,
    min_count: usize,
) -> RollRateDiagnostic {
    let side = |port: bool| -> (Vec<f64>, Vec<f64>) {
        let mut rates = Vec::new();
        let mut res = Vec::new();
        for k in 0..beam_angle_deg.len().min(roll_rate_deg_s.len()).min(residual.len()) {
            let a = beam_angle_deg[k];
            let outer = if port {
                a <= -outer_beam_deg
            } else {
                a >= outer_beam_deg
            };
            if outer && roll_rate_deg_s[k].is_finite() && residual[k].is_finite() {
                rates.push(roll_rate_deg_s[k]);
                res.push(residual[k]);
            }
        }
        (rates, res)
    };
    let (pr, pres) = side(true);
    let (sr, sres) = side(false);
    RollRateDiagnostic {
        port: bin_residuals(&pr, &pres, bin_deg_s, min_count),
        starboard: bin_residuals(&sr, &sres, bin_deg_s, min_count),
        port_slope_m_per_deg_s: slope(&pr, &pres),
        starboard_slope_m_per_deg_s: slope(&sr, &sres),
    }
}

/// Least-squares slope of y on x (NaN with fewer than 2 points or no
/// spread).
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    if n < 2 {
        return f64::NAN;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let sxy: f64 = (0..n).map(|k| (x[k] - mx) * (y[k] - my)).sum();
    let sxx: f64 = (0..n).map(|k| (x[k] - mx).powi(2)).sum();
    if sxx > 0.0 { sxy / sxx } else { f64::NAN }
}

/// The `q`-quantile (0–1) of the finite values, NaN if none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize]
}

/// `bins` equal bins shared by all `sets`: from −m to m when `symmetric`
/// (m the 99.5th percentile of |value| over all sets), else from 0 (or the
/// 0.5th percentile if negative) to the 99.5th percentile. Returns the
/// `bins + 1` edges.
pub fn shared_edges(sets: &[&[f64]], bins: usize, symmetric: bool) -> Vec<f64> {
    let all: Vec<f64> = sets.iter().flat_map(|s| s.iter().copied()).collect();
    let bins = bins.max(1);
    let (lo, hi) = if symmetric {
        let abs: Vec<f64> = all.iter().map(|v| v.abs()).collect();
        let m = quantile(&abs, 0.995);
        let m = if m > 0.0 { m } else { 1e-3 };
        (-m, m)
    } else {
        let hi = quantile(&all, 0.995);
        let lo = quantile(&all, 0.005).min(0.0);
        let hi = if hi > lo { hi } else { lo + 1e-3 };
        (lo, hi)
    };
    (0..=bins).map(|k| lo + (hi - lo) * k as f64 / bins as f64).collect()
}

/// Counts of the finite `values` in the bins of `edges`; values beyond the
/// ends go into the end bins.
pub fn histogram(values: &[f64], edges: &[f64]) -> Vec<f64> {
    let bins = edges.len().saturating_sub(1);
    let mut counts = vec![0.0; bins];
    if bins == 0 {
        return counts;
    }
    let (lo, hi) = (edges[0], edges[bins]);
    for v in values.iter().filter(|v| v.is_finite()) {
        let t = ((v - lo) / (hi - lo) * bins as f64).floor();
        let k = if t < 0.0 { 0 } else { (t as usize).min(bins - 1) };
        counts[k] += 1.0;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_residuals_vanish_on_a_plane() {
        let pts: Vec<[f64; 3]> = (0..60)
            .map(|k| {
                let (n, e) = ((k / 6) as f64, (k % 6) as f64);
                [n, e, 20.0 + 0.1 * n - 0.05 * e]
            })
            .chain(std::iter::once([f64::NAN, 0.0, 0.0]))
            .collect();
        let r = plane_residuals(&pts);
        assert!(r[..60].iter().all(|v| v.abs() < 1e-9));
        assert!(r[60].is_nan());
    }

    #[test]
    fn bins_and_histograms() {
        let b = bin_residuals(&[0.5, 1.5, 1.9, -0.1], &[1.0, 2.0, 4.0, 7.0], 1.0, 1);
        assert_eq!(b.len(), 3);
        assert_eq!(b[0].centre, -0.5);
        assert_eq!(b[2].mean_m, 3.0);
        let edges = shared_edges(&[&[-1.0, 0.5], &[0.2]], 4, true);
        assert_eq!(edges.len(), 5);
        assert_eq!(edges[0], -edges[4]);
        assert_eq!(histogram(&[-5.0, 0.1, 5.0, f64::NAN], &edges), vec![1.0, 0.0, 1.0, 1.0]);
    }

    #[test]
    fn roll_rate_slopes_have_opposite_signs_for_a_latency() {
        let mut angle = Vec::new();
        let mut rate = Vec::new();
        let mut res = Vec::new();
        for k in 0..400 {
            let r = (k as f64 * 0.1).sin() * 3.0;
            for a in [-60.0f64, -10.0, 10.0, 60.0] {
                angle.push(a);
                rate.push(r);
                res.push(0.01 * r * a.to_radians().sin());
            }
        }
        let d = roll_rate_diagnostic(&angle, &rate, &res, 45.0, 0.5, 5);
        assert!(d.port_slope_m_per_deg_s < 0.0 && d.starboard_slope_m_per_deg_s > 0.0);
        assert!(!d.port.is_empty() && !d.starboard.is_empty());
    }
}
