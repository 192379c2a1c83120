//! Panic-free random sampling helpers. All randomness of the crate goes
//! through these, on the calling thread.

use rand::{Rng, RngExt};

/// Uniform in `[0, 1)`.
pub(crate) fn unit<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    rng.random::<f64>()
}

/// Uniform index in `0..n` (`0` if `n == 0`, which callers exclude).
pub(crate) fn index<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    if n <= 1 { 0 } else { rng.random_range(0..n) }
}

/// Uniform in `[lo, hi]` (`lo <= hi`, both finite).
pub(crate) fn uniform<R: Rng + ?Sized>(rng: &mut R, lo: f64, hi: f64) -> f64 {
    clip(lo + unit(rng) * (hi - lo), lo, hi)
}

/// A uniformly random point of the box `bounds`.
pub(crate) fn random_point<R: Rng + ?Sized>(rng: &mut R, bounds: &[(f64, f64)]) -> Vec<f64> {
    bounds.iter().map(|&(lo, hi)| uniform(rng, lo, hi)).collect()
}

/// `x` limited to `[lo, hi]`; unlike `f64::clamp` it never panics (NaN maps
/// to `lo`).
pub(crate) fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= hi {
        hi
    } else if x >= lo {
        x
    } else {
        lo
    }
}

/// Up to `K` distinct indices in `0..n`, all different from `exclude`
/// (`n > K` is required for them to be distinct; callers validate it).
pub(crate) fn distinct_indices<const K: usize, R: Rng + ?Sized>(rng: &mut R, n: usize, exclude: usize) -> [usize; K] {
    let mut out = [0usize; K];
    for k in 0..K {
        // Draw from the indices not yet taken, without rejection loops:
        // pick a rank among the n - 1 - k free slots, then skip taken ones.
        let free = n.saturating_sub(1 + k);
        let mut r = index(rng, free);
        let mut taken: Vec<usize> = out[..k].to_vec();
        taken.push(exclude);
        taken.sort_unstable();
        for &t in &taken {
            if r >= t {
                r += 1;
            }
        }
        out[k] = r;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn clip_handles_nan_and_edges() {
        assert_eq!(clip(f64::NAN, -1.0, 1.0), -1.0);
        assert_eq!(clip(2.0, -1.0, 1.0), 1.0);
        assert_eq!(clip(-2.0, -1.0, 1.0), -1.0);
        assert_eq!(clip(0.5, -1.0, 1.0), 0.5);
    }

    #[test]
    fn uniform_stays_in_range_and_degenerate_ok() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..1000 {
            let x = uniform(&mut rng, -2.0, 3.0);
            assert!((-2.0..=3.0).contains(&x));
        }
        assert_eq!(uniform(&mut rng, 4.0, 4.0), 4.0);
        assert_eq!(index(&mut rng, 0), 0);
        assert_eq!(index(&mut rng, 1), 0);
    }

    #[test]
    fn distinct_indices_are_distinct_and_cover() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut seen = [0usize; 5];
        for i in 0..2000 {
            let ex = i % 5;
            let [a, b, c] = distinct_indices::<3, _>(&mut rng, 5, ex);
            let mut v = vec![a, b, c, ex];
            v.sort_unstable();
            v.dedup();
            assert_eq!(v.len(), 4, "{a} {b} {c} {ex}");
            assert!(a < 5 && b < 5 && c < 5);
            seen[a] += 1;
        }
        // Roughly uniform: each index is chosen as `a` about 2000/5 times.
        assert!(seen.iter().all(|&s| s > 300 && s < 500), "{seen:?}");
    }
}
