//! Classic test functions as [`Problem`]s, for tests, benches and examples
//! of the engine. All have their global minimum `0` at
//! [`minimizer`](Sphere::minimizer).

use crate::Problem;

/// `f(x) = Σ xᵢ²`, default bounds `[-5.12, 5.12]ⁿ`; minimum at the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    bounds: Vec<(f64, f64)>,
}

/// `f(x) = Σ 100 (xᵢ₊₁ − xᵢ²)² + (1 − xᵢ)²`, default bounds `[-5, 10]ⁿ`;
/// minimum at `(1, …, 1)`. A curved narrow valley (needs `n >= 2` to be
/// interesting; for `n == 1` it is constant `0`).
#[derive(Debug, Clone, PartialEq)]
pub struct Rosenbrock {
    bounds: Vec<(f64, f64)>,
}

/// `f(x) = 10 n + Σ (xᵢ² − 10 cos 2πxᵢ)`, default bounds `[-5.12, 5.12]ⁿ`;
/// minimum at the origin, surrounded by about `11ⁿ` local minima.
#[derive(Debug, Clone, PartialEq)]
pub struct Rastrigin {
    bounds: Vec<(f64, f64)>,
}

macro_rules! common {
    ($t:ident, $lo:expr, $hi:expr, $opt:expr) => {
        impl $t {
            /// The function in `dimension` variables with its default bounds.
            pub fn new(dimension: usize) -> Self {
                Self::with_bounds(dimension, $lo, $hi)
            }

            /// The function in `dimension` variables on `[lower, upper]ⁿ`.
            pub fn with_bounds(dimension: usize, lower: f64, upper: f64) -> Self {
                Self {
                    bounds: vec![(lower, upper); dimension],
                }
            }

            /// The global minimiser (cost `0`), whether or not it lies inside
            /// the bounds.
            pub fn minimizer(&self) -> Vec<f64> {
                vec![$opt; self.bounds.len()]
            }
        }
    };
}

common!(Sphere, -5.12, 5.12, 0.0);
common!(Rosenbrock, -5.0, 10.0, 1.0);
common!(Rastrigin, -5.12, 5.12, 0.0);

impl Problem for Sphere {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }
}

impl Problem for Rosenbrock {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        x.windows(2)
            .map(|w| {
                let a = w[1] - w[0] * w[0];
                let b = 1.0 - w[0];
                100.0 * a * a + b * b
            })
            .sum()
    }
}

impl Problem for Rastrigin {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }

    fn cost(&self, x: &[f64]) -> f64 {
        x.iter()
            .map(|&v| v * v - 10.0 * (std::f64::consts::TAU * v).cos() + 10.0)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minima_are_zero() {
        for n in 1..6 {
            let s = Sphere::new(n);
            assert_eq!(s.dimension(), n);
            assert_eq!(s.cost(&s.minimizer()), 0.0);
            let r = Rosenbrock::new(n);
            assert_eq!(r.cost(&r.minimizer()), 0.0);
            let q = Rastrigin::new(n);
            assert!(q.cost(&q.minimizer()).abs() < 1e-12);
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(Sphere::new(2).cost(&[1.0, 2.0]), 5.0);
        assert_eq!(Rosenbrock::new(2).cost(&[0.0, 0.0]), 1.0);
        assert!((Rastrigin::new(1).cost(&[1.0]) - 1.0).abs() < 1e-12);
        assert_eq!(Sphere::with_bounds(3, -1.0, 2.0).bounds(), &[(-1.0, 2.0); 3]);
    }
}
