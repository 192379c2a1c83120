//! Least-squares surfaces depth = f(north, east): plane and bi-quadratic.

use glam::DVec3;

/// Which surface to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceKind {
    /// `z = a + b·n + c·e` (the paper's plane).
    #[default]
    Plane,
    /// `z = a + b·n + c·e + d·n² + f·n·e + g·e²` (paper §5.3).
    Quadric,
}

impl SurfaceKind {
    /// Number of coefficients.
    pub fn terms(self) -> usize {
        match self {
            Self::Plane => 3,
            Self::Quadric => 6,
        }
    }
    /// Fills the design row for centred, scaled coordinates (x, y).
    #[inline(always)]
    pub fn design_row(self, x: f64, y: f64, row: &mut [f64; 6]) {
        row[0] = 1.0;
        row[1] = x;
        row[2] = y;
        if let Self::Quadric = self {
            row[3] = x * x;
            row[4] = x * y;
            row[5] = y * y;
        }
    }
}

/// The result of a surface fit.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFit {
    /// Coefficients for the centred, scaled coordinates `((n − n0)/L, (e − e0)/L)`.
    pub coefficients: Vec<f64>,
    /// Centre (n0, e0) and scale L used.
    pub centre_scale: (f64, f64, f64),
    /// Residual `z − surface` per point, m.
    pub residuals: Vec<f64>,
    /// RMS of the residuals, m (Eq 14's denominator).
    pub rms_m: f64,
}

/// Solves the symmetric positive (semi-)definite system `a·x = b` of size
/// `n ≤ 6` by Cholesky; returns `None` if singular.
pub(crate) fn solve_spd(a: &[[f64; 6]; 6], b: &[f64; 6], n: usize) -> Option<[f64; 6]> {
    let mut l = [[0.0; 6]; 6];
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(sum > 1e-300) {
                    return None;
                }
                l[i][i] = sum.sqrt();
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    let mut y = [0.0; 6];
    for i in 0..n {
        let mut sum = b[i];
        for k in 0..i {
            sum -= l[i][k] * y[k];
        }
        y[i] = sum / l[i][i];
    }
    let mut x = [0.0; 6];
    for i in (0..n).rev() {
        let mut sum = y[i];
        for k in i + 1..n {
            sum -= l[k][i] * x[k];
        }
        x[i] = sum / l[i][i];
    }
    Some(x)
}

/// The coefficients, centre and scale of [`fit_surface`], without the
/// residuals.
pub fn fit_surface_coefficients(points: &[DVec3], surface: SurfaceKind) -> (Vec<f64>, (f64, f64, f64)) {
    let n_points = points.len().max(1) as f64;
    let centre = points.iter().fold(DVec3::ZERO, |acc, p| acc + *p) / n_points;
    let scale = points
        .iter()
        .map(|p| (p.x - centre.x).abs().max((p.y - centre.y).abs()))
        .fold(0.0f64, f64::max)
        .max(1.0);
    let terms = surface.terms();
    let mut ata = [[0.0; 6]; 6];
    let mut atb = [0.0; 6];
    let mut row = [0.0; 6];
    for p in points {
        surface.design_row((p.x - centre.x) / scale, (p.y - centre.y) / scale, &mut row);
        let z = p.z - centre.z;
        for i in 0..terms {
            for j in 0..terms {
                ata[i][j] += row[i] * row[j];
            }
            atb[i] += row[i] * z;
        }
    }
    let solved = solve_spd(&ata, &atb, terms).unwrap_or([0.0; 6]);
    let mut coefficients = solved[..terms].to_vec();
    coefficients[0] += centre.z;
    (coefficients, (centre.x, centre.y, scale))
}

/// Fits `surface` to the points (north, east, depth) by least squares, in
/// two passes (centre, then normal equations), and returns the residuals.
/// With fewer points than terms or a degenerate layout the residuals are
/// about the mean depth.
pub fn fit_surface(points: &[DVec3], surface: SurfaceKind) -> SurfaceFit {
    let (coefficients, (cn, ce, scale)) = fit_surface_coefficients(points, surface);
    let terms = surface.terms();
    let mut row = [0.0; 6];
    let residuals: Vec<f64> = points
        .iter()
        .map(|p| {
            surface.design_row((p.x - cn) / scale, (p.y - ce) / scale, &mut row);
            let model: f64 = (0..terms).map(|i| row[i] * coefficients[i]).sum();
            p.z - model
        })
        .collect();
    let rms_m = (residuals.iter().map(|r| r * r).sum::<f64>() / points.len().max(1) as f64).sqrt();
    SurfaceFit {
        coefficients,
        centre_scale: (cn, ce, scale),
        residuals,
        rms_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_fits_a_plane_exactly() {
        let pts: Vec<DVec3> = (0..50)
            .map(|i| {
                let (n, e) = (i as f64 * 3.0 + 1e5, (i % 7) as f64 * 5.0 - 2e5);
                DVec3::new(n, e, 20.0 + 0.01 * (n - 1e5) - 0.02 * (e + 2e5))
            })
            .collect();
        let fit = fit_surface(&pts, SurfaceKind::Plane);
        assert!(fit.rms_m < 1e-9, "{}", fit.rms_m);
    }

    #[test]
    fn quadric_fits_a_quadric_and_plane_does_not() {
        let pts: Vec<DVec3> = (0..400)
            .map(|i| {
                let (n, e) = ((i / 20) as f64 * 2.0, (i % 20) as f64 * 2.0);
                DVec3::new(n, e, 20.0 + 0.001 * n * n - 0.002 * n * e + 0.003 * e * e)
            })
            .collect();
        assert!(fit_surface(&pts, SurfaceKind::Quadric).rms_m < 1e-9);
        assert!(fit_surface(&pts, SurfaceKind::Plane).rms_m > 0.01);
    }

    #[test]
    fn degenerate_input_does_not_panic() {
        let fit = fit_surface(&[], SurfaceKind::Plane);
        assert_eq!(fit.rms_m, 0.0);
        let one = fit_surface(&[DVec3::new(1.0, 2.0, 3.0)], SurfaceKind::Quadric);
        assert!(one.rms_m.is_finite());
    }
}
