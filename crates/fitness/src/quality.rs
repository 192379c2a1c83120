//! Quality statistics: the paper's Table 1 indices against a reference, and
//! gridded depth standard deviation (paper §4.2).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Table 1 indices of depth differences against a reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DepthDifferenceStats {
    /// max |Δz|, m.
    pub max_abs_m: f64,
    /// σ of Δz, m.
    pub std_m: f64,
    /// μ of Δz, m.
    pub mean_m: f64,
    /// γ: percentage of soundings with |Δz| beyond 0.2 % of depth.
    pub beyond_0_2_percent: f64,
    /// Number of soundings compared.
    pub count: usize,
}

/// Table 1 indices of `depth − reference_depth` (both m, positive down).
pub fn depth_difference_stats(depth_m: &[f64], reference_depth_m: &[f64]) -> DepthDifferenceStats {
    let n = depth_m.len().min(reference_depth_m.len());
    let diffs: Vec<f64> = (0..n).map(|i| depth_m[i] - reference_depth_m[i]).collect();
    let count = diffs.len();
    let nf = count.max(1) as f64;
    let mean_m = diffs.iter().sum::<f64>() / nf;
    let std_m = (diffs.iter().map(|d| (d - mean_m).powi(2)).sum::<f64>() / nf).sqrt();
    let max_abs_m = diffs.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let beyond = (0..n)
        .filter(|&i| diffs[i].abs() > 0.002 * reference_depth_m[i].abs())
        .count();
    DepthDifferenceStats {
        max_abs_m,
        std_m,
        mean_m,
        beyond_0_2_percent: 100.0 * beyond as f64 / nf,
        count,
    }
}

/// Gridded depth standard deviation over cells aligned with the track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellStdStats {
    /// Std of depth in each cell with at least `min_count` soundings, m.
    pub cell_std_m: Vec<f64>,
    /// Largest cell std, m.
    pub max_m: f64,
    /// Mean cell std, m.
    pub mean_m: f64,
}

/// Per-cell depth standard deviation with cells `along_m × across_m` in the
/// track frame of `heading_rad` (the paper used 28 m × 7 m), over points
/// (north, east, depth).
pub fn gridded_depth_std(
    points: &[[f64; 3]],
    heading_rad: f64,
    along_m: f64,
    across_m: f64,
    min_count: usize,
) -> CellStdStats {
    let (s, c) = heading_rad.sin_cos();
    let mut cells: BTreeMap<(i64, i64), (usize, f64, f64)> = BTreeMap::new();
    for p in points {
        let along = p[0] * c + p[1] * s;
        let across = -p[0] * s + p[1] * c;
        let key = ((along / along_m).floor() as i64, (across / across_m).floor() as i64);
        let e = cells.entry(key).or_insert((0, 0.0, 0.0));
        // Welford's update.
        e.0 += 1;
        let delta = p[2] - e.1;
        e.1 += delta / e.0 as f64;
        e.2 += delta * (p[2] - e.1);
    }
    let cell_std_m: Vec<f64> = cells
        .values()
        .filter(|(n, _, _)| *n >= min_count.max(2))
        .map(|(n, _, m2)| (m2 / *n as f64).sqrt())
        .collect();
    let max_m = cell_std_m.iter().fold(0.0f64, |m, v| m.max(*v));
    let mean_m = cell_std_m.iter().sum::<f64>() / cell_std_m.len().max(1) as f64;
    CellStdStats {
        cell_std_m,
        max_m,
        mean_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_indices() {
        let reference = vec![20.0; 4];
        let depth = vec![20.0, 20.01, 20.05, 19.99];
        let s = depth_difference_stats(&depth, &reference);
        assert!((s.max_abs_m - 0.05).abs() < 1e-12);
        assert!((s.mean_m - 0.0125).abs() < 1e-12);
        assert!((s.beyond_0_2_percent - 25.0).abs() < 1e-12);
    }

    #[test]
    fn cell_std_of_constant_cells_is_zero() {
        let pts: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, 0.5, 20.0]).collect();
        let s = gridded_depth_std(&pts, 0.0, 28.0, 7.0, 3);
        assert!(s.max_m < 1e-12);
        assert_eq!(s.cell_std_m.len(), 4);
    }
}
