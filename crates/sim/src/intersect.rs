//! Where a straight ray meets the seabed: a bracket, then bisection to
//! 1e-12 of the bracket (whose bits the fixtures depend on), with the
//! sign of the ray's height above the seabed proven instead of evaluated
//! wherever that can be done.
//!
//! The bisection's answer depends only on whether each `f(s)` it evaluates
//! (the ray's depth minus the seabed's, rounded as the code computes it)
//! is negative. About fifty evaluations per beam, each with a sine per
//! seabed sinusoid, would be most of the simulator's time; but nearly all
//! of them are far from the root, where the sign is certain. [`KnownSigns`]
//! proves it there, so that the bisection takes exactly the steps of the
//! plain bisection and ends on the same bits, and evaluates `f` only close to
//! the root (about ten evaluations instead of fifty).
//!
//! The proof. Let `F` be `f` in exact arithmetic (the seabed's prepared
//! constants taken as exact numbers, exact sines). On `[0, S]`:
//!
//! 1. `F` is non-decreasing when the ray descends faster than the seabed
//!    can rise under it: `F'(s) = dir.z − ∇depth · dir_h ≥ dir.z − |dir_h|·G`
//!    with `G` [`SeabedDepth::slope_bound`]; that lower bound `m` must be
//!    clearly positive, or nothing is proven.
//! 2. `|f(s) − F(s)| ≤ E` for every `s` in `[0, S]`, with `E` a generous
//!    first-order bound on the rounding ([`SeabedDepth::rounding_bound_m`]
//!    and the ray's own arithmetic) times [`SAFETY`].
//!
//! Then if `f(a) < −2E` for some `a` in `[0, S]`, every `s` in `[0, a]`
//! has `f(s) ≤ F(s) + E ≤ F(a) + E ≤ f(a) + 2E < 0`; and if `f(b) ≥ 2E`,
//! every `s` in `[b, S]` has `f(s) ≥ F(s) − E ≥ F(b) − E ≥ f(b) − 2E ≥ 0`.
//! Newton's method (whose bits matter to nothing) finds the root, two
//! evaluations just either side of it give such an `a` and `b`, and every
//! evaluation made later tightens them. Where either condition fails (a
//! quadric seabed, a grazing ray over steep ground, Newton not settling),
//! every sign is evaluated, as before.

use crate::seabed::{SeabedDepth, UNIT_ROUNDOFF};
use glam::DVec3;

/// The factor on the first-order rounding bound: the bound already counts
/// every ulp twice; 64 more leaves room for second-order terms and for a
/// libm far worse than glibc's one ulp. A larger factor only costs a few
/// evaluations near the root (each factor 2 about one).
const SAFETY: f64 = 64.0;

/// Where the bracket may end: beyond this the ray misses the seabed.
const MAX_RAY_M: f64 = 1e6;

/// Intersects the straight ray `origin + s·dir` with `depth = seabed + offset`.
pub(crate) fn intersect_straight(seabed: &SeabedDepth<'_>, offset_m: f64, origin: DVec3, dir: DVec3) -> Option<DVec3> {
    let f = |s: f64| {
        let p = origin + s * dir;
        p.z - seabed.depth_at(p.x, p.y) - offset_m
    };
    let known = KnownSigns::prove(seabed, offset_m, origin, dir, f);
    let s = bracket_and_bisect(f, known)?;
    Some(origin + s * dir)
}

/// The simulator's root of `f` along a ray: a bracket `[0, 2^j]`, then
/// bisection until the bracket is 1e-12 of its end, its midpoint (`None`
/// when `f(0) ≥ 0` or no bracket ends within `MAX_RAY_M`). It reads
/// nothing of `f` but its sign: `known.sign(s)` has the sign of `f(s)` and
/// `known.negative(s)` is `f(s) < 0`, each proven or evaluated.
fn bracket_and_bisect(f: impl Fn(f64) -> f64 + Copy, mut known: KnownSigns) -> Option<f64> {
    let (mut lo, mut hi) = (0.0, 1.0);
    if known.sign(lo, f) >= 0.0 {
        return None;
    }
    while known.negative(hi, f) {
        hi *= 2.0;
        if hi > MAX_RAY_M {
            return None;
        }
    }
    // At most 200 steps, each: the midpoint, its sign, the half it keeps,
    // and a stop once the bracket is 1e-12 of its end. Runs of steps whose
    // signs are proven are taken at once (`KnownSigns::skip`).
    let root = hi;
    let mut steps = 0;
    while steps < 200 {
        let (skipped_lo, skipped_hi, skipped) = known.skip(lo, hi, root, 200 - steps);
        (lo, hi) = (skipped_lo, skipped_hi);
        steps += skipped;
        if steps == 200 || hi - lo < 1e-12 * hi {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if known.negative(mid, f) {
            lo = mid;
        } else {
            hi = mid;
        }
        steps += 1;
        if hi - lo < 1e-12 * hi {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// What is proven about the sign of `f` along one ray (see the module's
/// documentation): negative on `[0, negative_to]`, not negative on
/// `[non_negative_from, domain_end]`.
#[derive(Debug, Clone, Copy)]
struct KnownSigns {
    negative_to: f64,
    non_negative_from: f64,
    domain_end: f64,
    /// `2E`: a value of `f` beyond it, either way, proves its side.
    margin: f64,
}

impl KnownSigns {
    /// Nothing proven: every sign is evaluated.
    const NONE: Self = Self {
        negative_to: f64::NEG_INFINITY,
        non_negative_from: f64::INFINITY,
        domain_end: f64::NEG_INFINITY,
        margin: f64::INFINITY,
    };

    /// Finds the root by Newton's method and proves the signs on either
    /// side of it, or proves nothing (see the module's documentation).
    fn prove(seabed: &SeabedDepth<'_>, offset_m: f64, origin: DVec3, dir: DVec3, f: impl Fn(f64) -> f64) -> Self {
        let Some(slope) = seabed.slope_bound() else {
            return Self::NONE;
        };
        let horizontal = dir.x.hypot(dir.y);
        let descent = dir.z - horizontal * slope;
        // Well clear of zero, so that rounding in this test cannot hide a
        // seabed that rises as fast as the ray descends.
        if !(descent > 1e-9 * (dir.z.abs() + horizontal)) {
            return Self::NONE;
        }
        // Newton from the ray's start; every value of `f` it computes is
        // kept to be learned from once the domain is known.
        let mut evaluated = [(0.0, 0.0); 16];
        let mut count = 0;
        let (mut s, mut value) = (0.0, f(0.0));
        evaluated[count] = (s, value);
        count += 1;
        if !(value < 0.0) {
            // Starts at or below the seabed: the bracket stops at once.
            return Self::NONE;
        }
        let mut last_step = f64::INFINITY;
        while count < evaluated.len() {
            let p = origin + s * dir;
            let (north, east) = seabed.gradient_at(p.x, p.y);
            let rate = dir.z - (north * dir.x + east * dir.y);
            if !(rate > 0.0) {
                return Self::NONE;
            }
            last_step = -value / rate;
            s += last_step;
            if !(s.is_finite() && s > 0.0 && s <= MAX_RAY_M) {
                return Self::NONE;
            }
            value = f(s);
            evaluated[count] = (s, value);
            count += 1;
            if last_step.abs() <= 1e-9 * s.max(1.0) {
                break;
            }
        }
        if !(last_step.abs() <= 1e-9 * s.max(1.0)) {
            return Self::NONE;
        }
        // The bracket ends at the first power of two past the root, about
        // twice the root at most (or 1), so the bisection stays within
        // [0, 4·root], the domain of the proofs (outside it every sign is
        // evaluated).
        let domain_end = 4.0 * s.max(1.0);
        let max_abs = |v: DVec3| v.x.abs().max(v.y.abs()).max(v.z.abs());
        // Every coordinate of a point of the ray in the domain, and of its
        // rounded value (to first order), is at most `r_m` in magnitude.
        let r_m = max_abs(origin) + domain_end * max_abs(dir);
        // The ray's point: each coordinate within 3u·r of the exact one;
        // the seabed's depth moves by at most `slope` times the horizontal
        // shift (√2 · 3u·r); the two subtractions of `f` round by u of
        // their operands each.
        let ray_m =
            UNIT_ROUNDOFF * (3.0 * r_m + 4.5 * slope * r_m + 2.0 * (r_m + seabed.depth_bound_m(r_m) + offset_m.abs()));
        let margin = 2.0 * SAFETY * (ray_m + seabed.rounding_bound_m(r_m));
        if !margin.is_finite() {
            return Self::NONE;
        }
        let mut known = Self {
            margin,
            domain_end,
            ..Self::NONE
        };
        for &(s, value) in &evaluated[..count] {
            known.learn(s, value);
        }
        // Either side of the root by more than the root's uncertainty plus
        // what takes `F` past 2E at the slowest descent.
        let delta = 2.0 * margin / descent + 2.0 * last_step.abs();
        for t in [s - delta, s + delta] {
            known.sign(t, &f);
        }
        known
    }

    /// Remembers what `f(s) = value`, evaluated, proves.
    fn learn(&mut self, s: f64, value: f64) {
        if !(s >= 0.0 && s <= self.domain_end) {
            return;
        }
        if value < -self.margin {
            self.negative_to = self.negative_to.max(s);
        } else if value >= self.margin {
            self.non_negative_from = self.non_negative_from.min(s);
        }
    }

    /// A number with the sign of `f(s)`: −1 or 1 where the sign is proven,
    /// else `f(s)` itself (and what it proves is learned).
    fn sign(&mut self, s: f64, f: impl Fn(f64) -> f64) -> f64 {
        match self.proven_negative(s) {
            Some(true) => -1.0,
            Some(false) => 1.0,
            None => {
                let value = f(s);
                self.learn(s, value);
                value
            }
        }
    }

    /// Whether `f(s) < 0`, where that is proven.
    fn proven_negative(&self, s: f64) -> Option<bool> {
        if s >= 0.0 && s <= self.negative_to {
            Some(true)
        } else if s >= self.non_negative_from && s <= self.domain_end {
            Some(false)
        } else {
            None
        }
    }

    /// The bisection's bracket after every step it would take next whose
    /// sign is proven, and how many steps those are: at most `steps_left`,
    /// and never the step that would stop it (that one is taken as any
    /// other). A step at a time, each of these steps costs more than its
    /// arithmetic (it goes left or right at random, a mispredicted branch
    /// every other step) and they are forty of the forty-five.
    ///
    /// Exact, because the bisection is. It starts from `[0, root]`, `root`
    /// a power of two, and every bracket it visits is a dyadic interval of
    /// that: `[i·w, (i+1)·w]` with `w = root / 2^k` after `k` steps. For
    /// `k` up to 52 (it stops once `w < 1e-12·hi`, after about 41 steps,
    /// unless the root is within a hair of 0) every end is an integer
    /// multiple of `root / 2^52` below 2^52 of them, and every midpoint
    /// half of one: f64s exactly, so `0.5·(lo + hi)` is the true midpoint.
    /// In units of `root / 2^52` the ends are integers; deeper, nothing is
    /// skipped.
    ///
    /// In those units let `α` be the largest point proven negative and `β`
    /// the smallest proven not negative. From `[L, H]` a step goes right
    /// when its midpoint is ≤ α and left when it is ≥ β: it keeps the half
    /// that holds α (taking an interval's left end as inside it and its
    /// right end as outside) as long as that half also holds β − 1 (the
    /// same with its right end inside); the first midpoint between them is
    /// unproven. So the proven steps descend exactly through the dyadic
    /// intervals that hold both, as many as the leading bits that α − L
    /// and β − 1 − L share: the bits that their exclusive or does not have.
    fn skip(&self, lo: f64, hi: f64, root: f64, steps_left: usize) -> (f64, f64, usize) {
        const GRID_BITS: i32 = 52;
        let nothing = (lo, hi, 0);
        let unit = root * 2f64.powi(-GRID_BITS);
        let width = hi - lo;
        if !(width >= unit && hi <= root && lo >= 0.0) {
            // Deeper than the grid: only when the seabed is within a hair
            // of the ray's start, where the bracket's upper end shrinks
            // towards it and the relative stop never comes.
            return nothing;
        }
        let to_grid = |x: f64| (x / unit) as u64;
        let (low, high) = (to_grid(lo), to_grid(hi));
        let span = high - low;
        if !span.is_power_of_two() {
            return nothing;
        }
        let depth = span.trailing_zeros();
        // α, at least L (no midpoint is ≤ L), below H (every midpoint is).
        let alpha = if self.negative_to >= lo {
            (self.negative_to.min(hi) / unit).floor() as u64
        } else {
            low
        };
        let alpha = alpha.clamp(low, high - 1);
        // β − 1, in [L, H − 1]. What is proven not negative holds only up
        // to the domain's end: beyond it, nothing is taken as proven.
        let beta = if hi <= self.domain_end {
            (self.non_negative_from.max(lo).min(hi) / unit).ceil() as u64
        } else {
            high
        };
        let beta_less_one = beta.clamp(low + 1, high) - 1;
        let differing = u64::BITS - ((alpha - low) ^ (beta_less_one - low)).leading_zeros();
        let mut taken = (depth - differing).min(u32::try_from(steps_left).unwrap_or(u32::MAX));
        // None of the steps taken may be the one that stops the bisection:
        // fewer while the last one's width is under 1e-12 of this `hi`
        // (every later `hi` is smaller, so then none stops).
        while taken > 0 && ((span >> taken) as f64 * unit) < 1e-12 * hi {
            taken -= 1;
        }
        if taken == 0 {
            return nothing;
        }
        let shift = depth - taken;
        let start = low + (((alpha - low) >> shift) << shift);
        (
            (start as f64) * unit,
            ((start + (1 << shift)) as f64) * unit,
            taken as usize,
        )
    }

    /// `f(s) < 0`, proven where it can be, else evaluated (and learned
    /// from).
    fn negative(&mut self, s: f64, f: impl Fn(f64) -> f64) -> bool {
        if let Some(negative) = self.proven_negative(s) {
            return negative;
        }
        let value = f(s);
        self.learn(s, value);
        value < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seabed::{Bank, Seabed, Undulation};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The plain bisection, every sign evaluated: what the proven signs
    /// must reproduce bit for bit.
    fn evaluated_everywhere(seabed: &SeabedDepth<'_>, offset_m: f64, origin: DVec3, dir: DVec3) -> Option<DVec3> {
        let f = |s: f64| {
            let p = origin + s * dir;
            p.z - seabed.depth_at(p.x, p.y) - offset_m
        };
        let (mut lo, mut hi) = (0.0, 1.0);
        if f(lo) >= 0.0 {
            return None;
        }
        while f(hi) < 0.0 {
            hi *= 2.0;
            if hi > 1e6 {
                return None;
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-12 * hi {
                break;
            }
        }
        Some(origin + 0.5 * (lo + hi) * dir)
    }

    fn seabeds(rng: &mut ChaCha8Rng) -> Vec<Seabed> {
        let waves = |n: usize, amplitude_m: f64, rng: &mut ChaCha8Rng| -> Vec<Undulation> {
            (0..n)
                .map(|_| Undulation {
                    amplitude_m: amplitude_m * rng.random_range(0.2..1.0),
                    wavelength_m: rng.random_range(3.0..60.0),
                    direction_rad: rng.random_range(-7.0..7.0),
                    phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
                })
                .collect()
        };
        let depth_m = [3.0, 20.0, 180.0, 2500.0][rng.random_range(0..4)];
        let bank = |height_m: f64, width_m: f64, rng: &mut ChaCha8Rng| Bank {
            height_m,
            width_m,
            crest_direction_rad: rng.random_range(-4.0..4.0),
            crest_north_m: rng.random_range(-100.0..100.0),
            crest_east_m: rng.random_range(-100.0..100.0),
        };
        vec![
            Seabed::flat(depth_m),
            Seabed::Plane {
                depth_m,
                slope_north: rng.random_range(-0.5..0.5),
                slope_east: rng.random_range(-0.5..0.5),
            },
            Seabed::BiQuadratic {
                coefficients: [depth_m, 0.01, -0.02, 1e-4, -2e-4, 3e-4],
            },
            Seabed::Undulating {
                depth_m,
                slope_north: 0.02,
                slope_east: -0.05,
                components: waves(13, 0.3, rng),
            },
            Seabed::Undulating {
                depth_m,
                slope_north: 0.0,
                slope_east: 0.0,
                // Steep enough that wide beams are not proven.
                components: waves(2, 2.0, rng),
            },
            Seabed::Relief {
                depth_m,
                slope_north: -0.03,
                slope_east: 0.01,
                components: waves(3, 0.3, rng),
                banks: vec![bank(0.4 * depth_m.min(20.0), 60.0, rng), bank(-1.0, 15.0, rng)],
            },
        ]
    }

    #[test]
    fn proven_signs_give_the_bits_of_evaluating_every_sign() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut hits, mut proven) = (0, 0);
        for _ in 0..100 {
            for seabed in seabeds(&mut rng) {
                let prepared = SeabedDepth::new(&seabed);
                for _ in 0..150 {
                    let far = [0.0, 400.0, 5e6][rng.random_range(0..3)];
                    let (north, east) = (
                        far + rng.random_range(-500.0..500.0),
                        -far + rng.random_range(-500.0..500.0),
                    );
                    let z = match rng.random_range(0..8) {
                        // Within a hair of the seabed, above or below.
                        0 => prepared.depth_at(north, east) - 10f64.powi(-rng.random_range(0..14)),
                        1 => prepared.depth_at(north, east) + 10f64.powi(-rng.random_range(0..14)),
                        _ => rng.random_range(-1.0..6.0),
                    };
                    let origin = DVec3::new(north, east, z);
                    // Mostly down, some grazing, some up.
                    let across = rng.random_range(-1.6..1.6f64);
                    let along = rng.random_range(-0.3..0.3f64);
                    let heading = rng.random_range(0.0..std::f64::consts::TAU);
                    let local = DVec3::new(along.sin(), along.cos() * across.sin(), along.cos() * across.cos());
                    let (sh, ch) = heading.sin_cos();
                    let dir = DVec3::new(ch * local.x - sh * local.y, sh * local.x + ch * local.y, local.z);
                    let offset_m = rng.random_range(-0.5..0.5);
                    let expected = evaluated_everywhere(&prepared, offset_m, origin, dir);
                    let got = intersect_straight(&prepared, offset_m, origin, dir);
                    assert_eq!(
                        got.map(|p| p.to_array().map(f64::to_bits)),
                        expected.map(|p| p.to_array().map(f64::to_bits)),
                        "{seabed:?} from {origin:?} along {dir:?} offset {offset_m}"
                    );
                    if expected.is_some() {
                        hits += 1;
                        let f = |s: f64| {
                            let p = origin + s * dir;
                            p.z - prepared.depth_at(p.x, p.y) - offset_m
                        };
                        let known = KnownSigns::prove(&prepared, offset_m, origin, dir, f);
                        if known.negative_to >= 0.0 && known.non_negative_from.is_finite() {
                            proven += 1;
                        }
                    }
                }
            }
        }
        // Most hits are proven, so the comparison above tests the proofs.
        assert!(proven * 10 > hits * 6, "{proven} of {hits} proven");
    }

    #[test]
    fn skipping_takes_the_steps_one_at_a_time_would() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut skipped_total = 0;
        for case in 0..20_000 {
            let root = 2f64.powi(rng.random_range(0..12));
            // Somewhere in the bisection of [0, root].
            let (mut lo, mut hi) = (0.0, root);
            for _ in 0..rng.random_range(0..46) {
                let mid = 0.5 * (lo + hi);
                if rng.random_range(0.0..1.0) < 0.5 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let point = |rng: &mut ChaCha8Rng| match rng.random_range(0..4) {
                0 => f64::NEG_INFINITY,
                1 => f64::INFINITY,
                2 => lo + (hi - lo) * rng.random_range(-0.5..1.5),
                _ => root * rng.random_range(0.0..1.0),
            };
            let (a, b) = (point(&mut rng), point(&mut rng));
            let known = KnownSigns {
                negative_to: a.min(b),
                non_negative_from: if a == b { f64::INFINITY } else { a.max(b) },
                domain_end: if case % 5 == 0 {
                    hi * rng.random_range(0.5..1.0)
                } else {
                    4.0 * root
                },
                margin: 1.0,
            };
            let steps_left = rng.random_range(1..60);
            // One step at a time, while proven.
            let mut states = Vec::new();
            let (mut l, mut h) = (lo, hi);
            while states.len() < steps_left {
                let mid = 0.5 * (l + h);
                let Some(below) = known.proven_negative(mid) else {
                    break;
                };
                if below {
                    l = mid;
                } else {
                    h = mid;
                }
                states.push((l, h));
            }
            let (skip_lo, skip_hi, taken) = known.skip(lo, hi, root, steps_left);
            skipped_total += taken;
            assert!(taken <= states.len(), "case {case}: {taken} of {}", states.len());
            let expected = if taken == 0 { (lo, hi) } else { states[taken - 1] };
            assert_eq!(
                (skip_lo.to_bits(), skip_hi.to_bits()),
                (expected.0.to_bits(), expected.1.to_bits())
            );
            // None of the steps taken stops the bisection; a step left out
            // could have, or is beyond what `skip` takes on (deeper than its
            // grid, or a bracket reaching past the domain).
            assert!(states[..taken].iter().all(|&(l, h)| !(h - l < 1e-12 * h)));
            if taken < states.len() {
                let (l, h) = states[taken];
                assert!(
                    h - l < 1e-12 * hi || h - l < root * 2f64.powi(-52) || hi > known.domain_end,
                    "case {case}: {known:?} {lo} {hi} root {root} taken {taken} of {}",
                    states.len()
                );
            }
        }
        assert!(skipped_total > 50_000, "{skipped_total}");
    }

    #[test]
    fn a_typical_beam_evaluates_the_seabed_a_few_times() {
        let seabed = Seabed::Undulating {
            depth_m: 20.0,
            slope_north: 0.0,
            slope_east: 0.0,
            components: vec![Undulation {
                amplitude_m: 0.3,
                wavelength_m: 25.0,
                direction_rad: 0.8,
                phase_rad: 1.0,
            }],
        };
        let prepared = SeabedDepth::new(&seabed);
        let count = std::cell::Cell::new(0);
        let origin = DVec3::new(120.0, 70.0, 2.4);
        let dir = DVec3::new(0.3, 0.8, 0.6f64.sqrt()).normalize();
        let f = |s: f64| {
            count.set(count.get() + 1);
            let p = origin + s * dir;
            p.z - prepared.depth_at(p.x, p.y)
        };
        let known = KnownSigns::prove(&prepared, 0.0, origin, dir, f);
        let s = bracket_and_bisect(f, known).expect("a hit");
        // Some fifty without the proofs.
        assert!(count.get() <= 12, "{} evaluations", count.get());
        assert_eq!(
            Some(origin + s * dir),
            evaluated_everywhere(&prepared, 0.0, origin, dir)
        );
    }
}
