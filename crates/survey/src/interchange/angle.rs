//! Degrees in files, radians in the model, bit-identical round trips.
//!
//! The reader converts every angle with [`f64::to_radians`]. The writer
//! picks, among `x.to_degrees()` and its nearest neighbouring doubles, the
//! degree value `d` with `d.to_radians() == x` bit for bit; Rust's `{}`
//! prints the shortest decimal string that parses back to `d`, so reading
//! gives `x` again.
//!
//! Not every double is `d.to_radians()` of some double `d`: the map
//! multiplies by π/180 ≈ 2^-5.8, and where a binade of degrees maps onto
//! the upper part of a binade of radians there are fewer degree doubles
//! than radian doubles (about 9 % of arbitrary radian values have no exact
//! preimage, whatever the conversion). For those the writer falls back to
//! the degree value whose conversion is nearest (one ulp away). Every value
//! that came from degrees (`d.to_radians()`, e.g. `Mount::from_degrees`,
//! sensors recording degrees) and every value passed through
//! [`representable_radians`] round-trips exactly.

/// How many neighbouring doubles on each side of `x.to_degrees()` are tried.
/// The exact preimage, when there is one, is within two ulps; eight is ample.
const SEARCH_STEPS: usize = 8;

/// The degree value the interchange writer puts in a file for the angle
/// `rad` (radians): `d` with `d.to_radians() == rad` bit for bit when such a
/// double exists, else the `d` whose `d.to_radians()` is nearest `rad`.
pub fn degrees_for_file(rad: f64) -> f64 {
    let d0 = rad.to_degrees();
    if !d0.is_finite() {
        // NaN or infinite stays as is; a finite angle beyond ~3e306 rad
        // overflows in degrees: the largest finite degree value is nearest.
        return if rad.is_finite() { f64::MAX.copysign(d0) } else { d0 };
    }
    if d0.to_radians().to_bits() == rad.to_bits() {
        return d0;
    }
    let mut best = d0;
    let mut best_error = (d0.to_radians() - rad).abs();
    let (mut up, mut down) = (d0, d0);
    for _ in 0..SEARCH_STEPS {
        up = up.next_up();
        down = down.next_down();
        for d in [up, down] {
            let back = d.to_radians();
            if back.to_bits() == rad.to_bits() {
                return d;
            }
            let error = (back - rad).abs();
            if error < best_error {
                best = d;
                best_error = error;
            }
        }
    }
    // No exact preimage: the nearest one (see the module documentation).
    best
}

/// The angle (radians) that reading back a file written for `rad` gives:
/// `degrees_for_file(rad).to_radians()`. Equal to `rad` whenever an exact
/// round trip exists, else the nearest value that has one (one ulp away).
/// A simulator that wants its surveys to survive the interchange format bit
/// for bit can pass its angles through this function.
pub fn representable_radians(rad: f64) -> f64 {
    degrees_for_file(rad).to_radians()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift64*), uniform in [0, 1).
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state >> 12;
        *state ^= *state << 25;
        *state ^= *state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn exact_whenever_a_preimage_exists_and_nearest_otherwise() {
        let mut state = 0x9e37_79b9_7f4a_7c15;
        let (mut exact, mut fallback) = (0usize, 0usize);
        for i in 0..20_000 {
            let scale = [1e-4, 0.02, 0.5, 1.5, 7.0, 40.0][i % 6];
            let x = (uniform(&mut state) - 0.5) * 2.0 * scale;
            let d = degrees_for_file(x);
            // A much wider search for an exact preimage.
            let mut any_exact = false;
            let (mut up, mut down) = (x.to_degrees(), x.to_degrees());
            for _ in 0..64 {
                any_exact |= up.to_radians().to_bits() == x.to_bits() || down.to_radians().to_bits() == x.to_bits();
                up = up.next_up();
                down = down.next_down();
            }
            let back = d.to_radians();
            if any_exact {
                assert_eq!(back.to_bits(), x.to_bits(), "x = {x:e}");
                exact += 1;
            } else {
                assert!(
                    back == x.next_up() || back == x.next_down(),
                    "x = {x:e}, back = {back:e}"
                );
                fallback += 1;
            }
            // The snapped value always round-trips exactly.
            let snapped = representable_radians(x);
            assert_eq!(representable_radians(snapped).to_bits(), snapped.to_bits());
        }
        assert!(exact > 15_000 && fallback > 0, "exact {exact}, fallback {fallback}");
    }

    #[test]
    fn zero_signed_zero_and_degrees() {
        assert_eq!(degrees_for_file(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(degrees_for_file(-0.0).to_bits(), (-0.0f64).to_bits());
        for deg in [0.1, -0.15, 0.3, 45.0, 90.0, 180.0, 359.999, 720.5, -1e-9] {
            let x = f64::to_radians(deg);
            assert_eq!(degrees_for_file(x).to_radians().to_bits(), x.to_bits(), "{deg}");
        }
        assert_eq!(degrees_for_file(f64::MAX), f64::MAX);
        assert!(degrees_for_file(f64::NAN).is_nan());
    }
}
