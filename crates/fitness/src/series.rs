//! The polynomial series of the vectorised kernels and the ranges in
//! which each is exact to rounding: `asin` and small-angle sin/cos
//! (straight rays, attitude), `atanh(s)/s` and `(e^x − 1)/x` (rays through a
//! profile). Branch-free and written out, so that the lane loops that call
//! them vectorise; every caller checks its argument against the range and,
//! outside it, flags the lane for the scalar path or calls the library.

/// Largest |sin r₁| for which [`asin_poly`] is used.
pub(crate) const ASIN_POLY_MAX: f64 = 0.5;
const ASIN_TERMS: usize = 26;
/// Maclaurin coefficients of asin(s)/s in s²: c₀ = 1,
/// cₙ = cₙ₋₁ · (2n − 1)² / (2n (2n + 1)).
const ASIN_COEFFICIENTS: [f64; ASIN_TERMS] = {
    let mut c = [0.0; ASIN_TERMS];
    c[0] = 1.0;
    let mut n = 1;
    while n < ASIN_TERMS {
        let k = n as f64;
        c[n] = c[n - 1] * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (2.0 * k * (2.0 * k + 1.0));
        n += 1;
    }
    c
};

/// asin by its Maclaurin series (Horner in s², no branch, so that it
/// vectorises); for |s| ≤ [`ASIN_POLY_MAX`] the truncation error is below
/// 1e-18 (the next term is c₂₆·0.25²⁶ ≈ 5e-19).
#[inline(always)]
pub(crate) fn asin_poly(s: f64) -> f64 {
    // Estrin's scheme in t = s² (written out, no loop, so that callers'
    // lane loops stay innermost): a dependency chain of five levels instead
    // of Horner's twenty-five.
    const C: [f64; ASIN_TERMS] = ASIN_COEFFICIENTS;
    let t = s * s;
    let t2 = t * t;
    let t4 = t2 * t2;
    let t8 = t4 * t4;
    let t16 = t8 * t8;
    let pair = |i: usize| C[i] + C[i + 1] * t;
    let quad = |i: usize| pair(i) + pair(i + 2) * t2;
    let oct = |i: usize| quad(i) + quad(i + 4) * t4;
    // Terms 0..16, then 16..24 and 24..26.
    let low = oct(0) + oct(8) * t8;
    let high = oct(16) + pair(24) * t8;
    let acc = low + high * t16;
    s * acc
}

/// Taylor sin and cos of a small angle, with no branch (callers check
/// |d| ≤ [`SMALL_ANGLE_RAD`] themselves).
#[inline(always)]
pub(crate) fn sin_cos_taylor(d: f64) -> (f64, f64) {
    // Horner in d² with the factorials' reciprocals (multiplications only:
    // a division per term would dominate the vectorised kernel).
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const S9: f64 = 1.0 / 362_880.0;
    const C2: f64 = -1.0 / 2.0;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40_320.0;
    const C10: f64 = -1.0 / 3_628_800.0;
    let d2 = d * d;
    let s = d + d * d2 * (S3 + d2 * (S5 + d2 * (S7 + d2 * S9)));
    let c = 1.0 + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * (C8 + d2 * C10))));
    (s, c)
}

/// The largest angle step [`sin_cos_taylor`] is exact for.
pub(crate) const SMALL_ANGLE_RAD: f64 = 0.05;

/// Largest `|q|` for [`ln_1p_over_x_series`] (`|s| ≤ 1/9` there).
#[cfg(test)]
const LN_1P_SERIES_MAX: f64 = 0.2;

/// Largest `|x|` for [`exp_m1_over_x_series`] (its truncation error there is
/// below 2^-55).
pub(crate) const EXP_M1_SERIES_MAX: f64 = 0.1;

/// Largest `|s|` for [`atanh_over_x_series`] (the first term it leaves out,
/// `s¹⁸/19`, is below 2^-60 there).
pub(crate) const ATANH_SERIES_MAX: f64 = 1.0 / 9.0;

/// `atanh(s)/s = 1 + s²/3 + s⁴/5 + … + s¹⁶/17` for `|s| ≤`
/// [`ATANH_SERIES_MAX`], from `s²`: polynomial arithmetic, so that a lane
/// loop vectorises.
#[inline(always)]
pub(crate) fn atanh_over_x_series(s2: f64) -> f64 {
    // Horner in s², smallest terms first.
    let mut poly = 1.0 / 17.0;
    poly = poly * s2 + 1.0 / 15.0;
    poly = poly * s2 + 1.0 / 13.0;
    poly = poly * s2 + 1.0 / 11.0;
    poly = poly * s2 + 1.0 / 9.0;
    poly = poly * s2 + 1.0 / 7.0;
    poly = poly * s2 + 1.0 / 5.0;
    poly = poly * s2 + 1.0 / 3.0;
    1.0 + poly * s2
}

/// `ln(1 + q)/q` for `|q| ≤` [`LN_1P_SERIES_MAX`] (so that
/// `|s| ≤` [`ATANH_SERIES_MAX`]), by `ln(1 + q) = 2 atanh(s)`,
/// `s = q/(2 + q)`: `ln(1 + q)/q = (2/(2 + q))·atanh(s)/s`. (The trace
/// forms `s` directly, which saves a division; this is the form tested
/// against libm.)
#[cfg(test)]
fn ln_1p_over_x_series(q: f64) -> f64 {
    let inv = 1.0 / (2.0 + q);
    let s = q * inv;
    2.0 * inv * atanh_over_x_series(s * s)
}

/// `(e^x − 1)/x` for `|x| ≤` [`EXP_M1_SERIES_MAX`], by its Taylor series
/// `Σ xⁿ/(n + 1)!` to `n = 12` (the first term left out is below 2^-70).
#[inline(always)]
pub(crate) fn exp_m1_over_x_series(x: f64) -> f64 {
    // 1/(n + 1)! for n = 0..=12.
    const C: [f64; 13] = [
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    let mut poly = C[12];
    poly = poly * x + C[11];
    poly = poly * x + C[10];
    poly = poly * x + C[9];
    poly = poly * x + C[8];
    poly = poly * x + C[7];
    poly = poly * x + C[6];
    poly = poly * x + C[5];
    poly = poly * x + C[4];
    poly = poly * x + C[3];
    poly = poly * x + C[2];
    poly = poly * x + C[1];
    // The last step without adding 1 first, so that small x keeps its bits.
    1.0 + poly * x
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Units in the last place between `a` and `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        ((a - b) / (f64::EPSILON * b.abs())).abs()
    }

    proptest! {
        #[test]
        fn asin_series_is_exact(s in -ASIN_POLY_MAX..ASIN_POLY_MAX) {
            let exact = s.asin();
            prop_assert!((asin_poly(s) - exact).abs() <= 4.0 * f64::EPSILON * exact.abs().max(1e-300), "{} vs {}", asin_poly(s), exact);
        }

        #[test]
        fn ln_1p_series_is_within_a_few_ulp_of_libm(q in -LN_1P_SERIES_MAX..LN_1P_SERIES_MAX) {
            prop_assume!(q != 0.0);
            let libm = q.ln_1p() / q;
            prop_assert!(ulps(ln_1p_over_x_series(q), libm) <= 4.0, "{q}: {} vs {libm}", ln_1p_over_x_series(q));
        }

        #[test]
        fn ln_1p_series_is_within_a_few_ulp_near_zero(e in -300.0f64..0.0, negative in proptest::bool::ANY) {
            let q = LN_1P_SERIES_MAX * 10f64.powf(e) * if negative { -1.0 } else { 1.0 };
            let libm = q.ln_1p() / q;
            prop_assert!(ulps(ln_1p_over_x_series(q), libm) <= 4.0, "{q}");
        }

        #[test]
        fn atanh_series_is_within_a_few_ulp_of_libm(s in -ATANH_SERIES_MAX..ATANH_SERIES_MAX) {
            prop_assume!(s != 0.0);
            let libm = s.atanh() / s;
            prop_assert!(ulps(atanh_over_x_series(s * s), libm) <= 4.0, "{s}");
        }

        #[test]
        fn exp_m1_series_is_within_a_few_ulp_of_libm(x in -EXP_M1_SERIES_MAX..EXP_M1_SERIES_MAX) {
            prop_assume!(x != 0.0);
            let libm = x.exp_m1() / x;
            prop_assert!(ulps(exp_m1_over_x_series(x), libm) <= 4.0, "{x}");
            // And e^x = 1 + x·series.
            prop_assert!(ulps(1.0 + x * exp_m1_over_x_series(x), x.exp()) <= 2.0, "{x}");
        }
    }
}
