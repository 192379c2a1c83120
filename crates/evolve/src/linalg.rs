//! Minimal dense linear algebra for CMA-ES: the symmetric eigenproblem by
//! cyclic Jacobi rotations (exact enough and dependency-free for the small
//! dimensions evolutionary search is used for).

/// Eigen-decomposition of the symmetric `n × n` row-major matrix `a`.
///
/// Returns `(values, vectors)` with `vectors` row-major and eigenvector `k`
/// in column `k`, so `a = V diag(values) Vᵀ`. Only the upper triangle of
/// `a` is trusted (it is mirrored first).
pub(crate) fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a: Vec<f64> = (0..n * n)
        .map(|idx| {
            let (i, j) = (idx / n, idx % n);
            if i <= j { a[idx] } else { a[j * n + i] }
        })
        .collect();
    let mut v: Vec<f64> = (0..n * n)
        .map(|idx| if idx / n == idx % n { 1.0 } else { 0.0 })
        .collect();
    for _sweep in 0..64 {
        let off: f64 = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        let diag: f64 = (0..n).map(|i| a[i * n + i] * a[i * n + i]).sum();
        if off <= 1e-32 * diag || off == 0.0 || !off.is_finite() {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let values = (0..n).map(|i| a[i * n + i]).collect();
    (values, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reconstruct(values: &[f64], v: &[f64], n: usize) -> Vec<f64> {
        (0..n * n)
            .map(|idx| {
                let (i, j) = (idx / n, idx % n);
                (0..n).map(|k| v[i * n + k] * values[k] * v[j * n + k]).sum()
            })
            .collect()
    }

    #[test]
    fn diagonal_and_empty() {
        let (values, v) = symmetric_eigen(&[2.0, 0.0, 0.0, 3.0], 2);
        assert_eq!(values, vec![2.0, 3.0]);
        assert_eq!(v, vec![1.0, 0.0, 0.0, 1.0]);
        let (values, v) = symmetric_eigen(&[], 0);
        assert!(values.is_empty() && v.is_empty());
    }

    #[test]
    fn reconstructs_a_dense_matrix() {
        let n = 5;
        let a: Vec<f64> = (0..n * n)
            .map(|idx| {
                let (i, j) = (idx / n, idx % n);
                let (lo, hi) = (i.min(j) as f64, i.max(j) as f64);
                if i == j { 10.0 + lo } else { 1.0 / (1.0 + lo + hi) - 0.3 }
            })
            .collect();
        let (values, v) = symmetric_eigen(&a, n);
        let back = reconstruct(&values, &v, n);
        for (x, y) in a.iter().zip(&back) {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
        // Orthonormal eigenvectors.
        for p in 0..n {
            for q in 0..n {
                let dot: f64 = (0..n).map(|k| v[k * n + p] * v[k * n + q]).sum();
                let expected = if p == q { 1.0 } else { 0.0 };
                assert!((dot - expected).abs() < 1e-12);
            }
        }
    }
}
