//! Linearisation: the Gauss–Newton sums `JᵀJ`, `Jᵀr` and `rᵀr` about a
//! candidate in one pass without storing a Jacobian, from the kernels'
//! exact derivatives where one parameter moves alone and forward
//! differences otherwise.

use super::blocks::BlockPositions;
use super::context::Context;
use super::dispatch::dispatch;
use super::{CHUNK, FitnessEvaluator};
use crate::straight_lanes::{BlockOutputs, Derivatives, EXACT_PARAMETERS, LANES};
use crate::surface::solve_spd;
use rayon::prelude::*;
use wobble_motion::ErrorParameters;

/// Most parameters [`FitnessEvaluator::linearize`] handles at once.
pub const MAX_LINEARIZED: usize = 9;

/// Gauss–Newton sums of [`FitnessEvaluator::linearize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// `JᵀJ`, k×k row-major.
    pub jtj: Vec<f64>,
    /// `Jᵀr`.
    pub jtr: Vec<f64>,
    /// `rᵀr`, m².
    pub sum_sq_m2: f64,
    /// Soundings.
    pub count: usize,
}

/// The sums behind a [`Linearization`] before the surface is projected
/// out: `AᵀA`, `Aᵀz`, `DᵀD`, `DᵀA`, `Dᵀz`, `zᵀz` (A the surface design, D
/// the depths' derivatives, z the reduced depths).
#[derive(Debug, Clone, Copy, Default)]
struct LinearSums {
    ata: [[f64; 6]; 6],
    atz: [f64; 6],
    dtd: [[f64; MAX_LINEARIZED]; MAX_LINEARIZED],
    dta: [[f64; 6]; MAX_LINEARIZED],
    dtz: [f64; MAX_LINEARIZED],
    zz: f64,
    count: usize,
}

impl LinearSums {
    /// Adds `o`'s sums.
    fn add(&mut self, o: &Self) {
        for a in 0..6 {
            for b in 0..6 {
                self.ata[a][b] += o.ata[a][b];
            }
            self.atz[a] += o.atz[a];
        }
        for j in 0..MAX_LINEARIZED {
            for l in 0..MAX_LINEARIZED {
                self.dtd[j][l] += o.dtd[j][l];
            }
            for a in 0..6 {
                self.dta[j][a] += o.dta[j][a];
            }
            self.dtz[j] += o.dtz[j];
        }
        self.zz += o.zz;
        self.count += o.count;
    }
}

/// Which parameter with an exact derivative (0: lever-arm error x, 1:
/// lever-arm error y, 2: yaw misalignment, 3: roll scale, 4: latency, and
/// when `site_exact` (straight rays) 5–8: boresight roll, pitch, heading and
/// the surface sound speed error; the order of `straight_lanes::Derivatives`)
/// `perturbed` moves by `step` (up to the rounding of the sum) with
/// everything else as in `base`, if that is all it does.
pub(super) fn single_perturbation(
    base: &ErrorParameters,
    perturbed: &ErrorParameters,
    step: f64,
    site_exact: bool,
) -> Option<usize> {
    if !(step != 0.0) {
        return None;
    }
    let order = |p: &ErrorParameters| {
        [
            p.lever_arm_error_x_m,
            p.lever_arm_error_y_m,
            p.yaw_misalignment_rad,
            p.roll_scale,
            p.latency_s,
            p.boresight_roll_rad,
            p.boresight_pitch_rad,
            p.boresight_heading_rad,
            p.surface_sound_speed_error_m_per_s,
        ]
    };
    let mut found = None;
    for (index, (from, to)) in order(base).into_iter().zip(order(perturbed)).enumerate() {
        if to == from {
            continue;
        }
        // `x + step − x` is `step` up to the rounding of the sum.
        if found.is_some() || (to - from - step).abs() > 4.0 * f64::EPSILON * (from.abs() + step.abs()) {
            return None;
        }
        found = Some(index);
    }
    found.filter(|&i| i < EXACT_PARAMETERS || site_exact)
}

impl FitnessEvaluator {
    /// Gauss–Newton sums about `base` without storing a residual or a
    /// Jacobian per sounding: with `D` the forward differences of the
    /// (reference-reduced) depths for each `perturbed[j]` over `steps[j]`, `A`
    /// the surface design and `z` the reduced depths, the residuals are
    /// `r = (I − P)z`, the Jacobian `J = (I − P)D` (P the projection onto A),
    /// so `JᵀJ = DᵀD − DᵀA(AᵀA)⁻¹AᵀD`, `Jᵀr = Dᵀz − DᵀA(AᵀA)⁻¹Aᵀz` and
    /// `rᵀr = zᵀz − zᵀA(AᵀA)⁻¹Aᵀz` are sums over soundings, accumulated in
    /// one parallel pass in fixed chunk order. (Subtracting the reference
    /// surface first carries the horizontal motion of the soundings across a
    /// sloping seabed into D.) `None` if any sounding has no solution.
    pub fn linearize(
        &self,
        base: &ErrorParameters,
        perturbed: &[ErrorParameters],
        steps: &[f64],
    ) -> Option<Linearization> {
        let k = perturbed.len().min(steps.len());
        if k > MAX_LINEARIZED {
            return None;
        }
        let terms = self.surface.terms();
        let sets: Vec<Context> = std::iter::once(base)
            .chain(perturbed.iter().take(k))
            .enumerate()
            .map(|(j, p)| self.context_with(p, j == 0))
            .collect();
        // Perturbations of one parameter alone (a lever-arm error, the yaw
        // misalignment, the roll scale or the latency) are differentiated
        // exactly (straight rays: see
        // `straight_lanes::straight_block`; profile rays: `Self::profile_block`), so
        // they cost no georeferencing of their own.
        let exact: Vec<Option<usize>> = perturbed
            .iter()
            .zip(steps)
            .take(k)
            .map(|(p, &h)| single_perturbation(base, p, h, self.site_derivatives_exact()))
            .collect();
        let chunks = self.len().div_ceil(CHUNK);
        let partial: Vec<Option<LinearSums>> = (0..chunks)
            .into_par_iter()
            .map(|chunk| {
                dispatch(
                    sets[0].arch,
                    #[inline(always)]
                    || self.linear_sums(&sets, &exact, steps, chunk),
                )
            })
            .collect();
        let mut t = LinearSums::default();
        for p in partial {
            t.add(&p?);
        }
        for a in 0..terms {
            for b in a + 1..terms {
                t.ata[a][b] = t.ata[b][a];
            }
        }
        // (AᵀA)⁻¹ applied to Aᵀz and to each AᵀD column.
        let w = solve_spd(&t.ata, &t.atz, terms)?;
        let mut v = [[0.0; 6]; MAX_LINEARIZED];
        for j in 0..k {
            let mut col = [0.0; 6];
            col[..terms].copy_from_slice(&t.dta[j][..terms]);
            v[j] = solve_spd(&t.ata, &col, terms)?;
        }
        let dot = |a: &[f64; 6], b: &[f64; 6]| (0..terms).map(|i| a[i] * b[i]).sum::<f64>();
        let mut jtj = vec![0.0; k * k];
        let mut jtr = vec![0.0; k];
        for j in 0..k {
            for l in 0..=j {
                let value = t.dtd[j][l] - dot(&t.dta[j], &v[l]);
                jtj[j * k + l] = value;
                jtj[l * k + j] = value;
            }
            jtr[j] = t.dtz[j] - dot(&t.dta[j], &w);
        }
        let mut atz = [0.0; 6];
        atz[..terms].copy_from_slice(&t.atz[..terms]);
        Some(Linearization {
            jtj,
            jtr,
            sum_sq_m2: (t.zz - dot(&atz, &w)).max(0.0),
            count: t.count,
        })
    }

    /// The Gauss–Newton sums of one chunk (see [`Self::linearize`]): the
    /// positions under every candidate of `sets` (`sets[0]` the base), the
    /// reduced depths' differences, and one partial sum per lane, added
    /// lane by lane at the end. `None` if any sounding has no solution.
    #[inline(always)]
    fn linear_sums(
        &self,
        sets: &[Context],
        exact: &[Option<usize>],
        steps: &[f64],
        chunk: usize,
    ) -> Option<LinearSums> {
        let k = exact.len();
        let terms = self.surface.terms();
        let coef = self.reference_coefficients;
        let analytic = exact.iter().any(Option::is_some);
        let unsolved = BlockPositions {
            out: BlockOutputs::default(),
            solved: [false; LANES],
        };
        let mut blocks = [unsolved; MAX_LINEARIZED + 1];
        let mut derivatives = Derivatives::new(exact.iter().flatten().any(|&i| i >= EXACT_PARAMETERS));
        // Lane-wise partial sums.
        let mut ata = [[[0.0; LANES]; 6]; 6];
        let mut atz = [[0.0; LANES]; 6];
        let mut dtd = [[[0.0; LANES]; MAX_LINEARIZED]; MAX_LINEARIZED];
        let mut dta = [[[0.0; LANES]; 6]; MAX_LINEARIZED];
        let mut dtz = [[0.0; LANES]; MAX_LINEARIZED];
        let mut zz = [0.0; LANES];
        let mut count = 0;
        let end = ((chunk + 1) * CHUNK).min(self.len());
        for start in (chunk * CHUNK..end).step_by(LANES) {
            let n = LANES.min(end - start);
            blocks[0] = if analytic {
                self.block_positions_inline_with(&sets[0], start, n, Some(&mut derivatives))
            } else {
                self.block_positions_inline(&sets[0], start, n)
            };
            for j in 0..k {
                if exact[j].is_none() {
                    blocks[j + 1] = self.block_positions_inline(&sets[j + 1], start, n);
                }
            }
            for lane in 0..n {
                if !blocks[0].solved[lane] {
                    return None;
                }
            }
            // Reduced coordinates and depths, design rows, differences.
            let mut used = [false; LANES];
            used[..n].fill(true);
            let (rows, z) = self.reduce_lanes(&blocks[0].out, &used);
            let mut d = [[0.0; LANES]; MAX_LINEARIZED];
            for lane in 0..LANES {
                let (x, y) = (rows[1][lane], rows[2][lane]);
                // d(z − reference(x, y)) for an exact derivative.
                let slope_x = coef[1] + 2.0 * coef[3] * x + coef[4] * y;
                let slope_y = coef[2] + coef[4] * x + 2.0 * coef[5] * y;
                for j in 0..k {
                    if let Some(axis) = exact[j] {
                        let dp = derivatives.position(axis, lane);
                        let value = dp.z - (slope_x * dp.x + slope_y * dp.y) * self.inv_scale;
                        d[j][lane] = if used[lane] { value } else { 0.0 };
                    }
                }
            }
            for j in 0..k {
                match exact[j] {
                    Some(_) => {
                        // A lane the scalar path computed has no exact
                        // derivative: forward difference.
                        for lane in 0..n {
                            if blocks[0].out.flagged[lane] {
                                let pj = self.sounding(&sets[j + 1], start + lane)?;
                                d[j][lane] = (self.reduced(pj).2 - z[lane]) / steps[j];
                            }
                        }
                    }
                    None => {
                        let block = &blocks[j + 1];
                        for lane in 0..n {
                            if !block.solved[lane] {
                                return None;
                            }
                        }
                        // Forward differences of the reduced depths, all
                        // lanes at once.
                        let (_, zj) = self.reduce_lanes(&block.out, &used);
                        for lane in 0..LANES {
                            let value = (zj[lane] - z[lane]) / steps[j];
                            d[j][lane] = if used[lane] { value } else { 0.0 };
                        }
                    }
                }
            }
            for a in 0..terms {
                for b in 0..=a {
                    for l in 0..LANES {
                        ata[a][b][l] += rows[a][l] * rows[b][l];
                    }
                }
                for l in 0..LANES {
                    atz[a][l] += rows[a][l] * z[l];
                }
            }
            for j in 0..k {
                for i in 0..=j {
                    for l in 0..LANES {
                        dtd[j][i][l] += d[j][l] * d[i][l];
                    }
                }
                for a in 0..terms {
                    for l in 0..LANES {
                        dta[j][a][l] += d[j][l] * rows[a][l];
                    }
                }
                for l in 0..LANES {
                    dtz[j][l] += d[j][l] * z[l];
                }
            }
            for l in 0..LANES {
                zz[l] += z[l] * z[l];
            }
            count += n;
        }
        let sum = |v: &[f64; LANES]| v.iter().sum::<f64>();
        let mut acc = LinearSums::default();
        for a in 0..terms {
            for b in 0..=a {
                acc.ata[a][b] = sum(&ata[a][b]);
            }
            acc.atz[a] = sum(&atz[a]);
        }
        for j in 0..k {
            for i in 0..=j {
                acc.dtd[j][i] = sum(&dtd[j][i]);
            }
            for a in 0..terms {
                acc.dta[j][a] = sum(&dta[j][a]);
            }
            acc.dtz[j] = sum(&dtz[j]);
        }
        acc.zz = sum(&zz);
        acc.count = count;
        Some(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::selection::{SelectionConfig, select_soundings};
    use crate::surface::SurfaceKind;
    use wobble_sim::{SimConfig, simulate};

    /// The exact derivatives (lever-arm errors, yaw misalignment, roll
    /// scale, latency, and with straight rays the boresight angles and the
    /// surface sound speed error) give the same Gauss–Newton sums as forward
    /// differences (disguised by a step off by 1e-9 so that they are not
    /// recognised), to the forward differences' own O(step) error, about a
    /// point with every error non-zero: straight rays, and rays through a
    /// profile from either origin (where no lane may fall back to
    /// differences, so that the exact path is the one tested).
    #[test]
    fn exact_derivatives_match_forward_differences() {
        use wobble_beam::RayOrigin;
        for (seed, slope_deg, surface, svp, origin) in [
            (4, 0.0, SurfaceKind::Plane, false, RayOrigin::Midpoint),
            (5, 3.0, SurfaceKind::Quadric, false, RayOrigin::Midpoint),
            (6, 0.0, SurfaceKind::Plane, true, RayOrigin::Midpoint),
            (7, 3.0, SurfaceKind::Quadric, true, RayOrigin::Midpoint),
            (8, 2.0, SurfaceKind::Plane, true, RayOrigin::BistaticOffset),
        ] {
            let sim = simulate(&SimConfig {
                seed,
                pings: 60,
                slope_deg,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let survey = sim.survey.with_ray_origin(origin);
            let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
            let eval = FitnessEvaluator::from_soundings(&survey, &soundings, surface, 0.06).expect("ok");
            let base = ErrorParameters {
                latency_s: 0.004,
                roll_scale: 1.01,
                yaw_misalignment_rad: 0.02,
                lever_arm_error_x_m: 0.3,
                lever_arm_error_y_m: -0.2,
                boresight_roll_rad: 0.004,
                boresight_pitch_rad: -0.008,
                boresight_heading_rad: 0.02,
                surface_sound_speed_error_m_per_s: 2.0,
            };
            // Latency's step is 2⁻¹⁶ s, a multiple of the spacing of f64 at
            // epoch times (2⁻²² s near 1.7·10⁹ s), so that the attitude is
            // read exactly that much later; a step of 1e-7 s would move it
            // by 2.4e-7 s. (The refinement needs no step: latency's
            // derivative is exact.)
            let steps = [1e-4, 1e-4, 1e-5, 1e-6, 2f64.powi(-16), 1e-6, 1e-6, 1e-6, 1e-3];
            let k = steps.len();
            let perturb = |index: usize, h: f64| {
                let mut p = base;
                match index {
                    0 => p.lever_arm_error_x_m += h,
                    1 => p.lever_arm_error_y_m += h,
                    2 => p.yaw_misalignment_rad += h,
                    3 => p.roll_scale += h,
                    4 => p.latency_s += h,
                    5 => p.boresight_roll_rad += h,
                    6 => p.boresight_pitch_rad += h,
                    7 => p.boresight_heading_rad += h,
                    _ => p.surface_sound_speed_error_m_per_s += h,
                }
                p
            };
            let exact_set: Vec<ErrorParameters> = (0..k).map(|i| perturb(i, steps[i])).collect();
            for (i, p) in exact_set.iter().enumerate() {
                let expected = (i < EXACT_PARAMETERS || !svp).then_some(i);
                assert_eq!(single_perturbation(&base, p, steps[i], !svp), expected);
            }
            let disguised: Vec<ErrorParameters> = (0..k).map(|i| perturb(i, steps[i] * (1.0 + 1e-9))).collect();
            for (i, p) in disguised.iter().enumerate() {
                assert_eq!(single_perturbation(&base, p, steps[i], !svp), None);
            }
            if svp {
                let ctx = eval.context_with(&base, true);
                let mut flagged = 0;
                for start in (0..eval.len()).step_by(LANES) {
                    let n = LANES.min(eval.len() - start);
                    let mut d = Derivatives::default();
                    let out = eval.profile_block(&ctx, start, n, Some(&mut d));
                    flagged += out.flagged[..n].iter().filter(|f| **f).count();
                }
                assert_eq!(flagged, 0, "seed {seed}: lanes without exact derivatives");
            }
            let exact = eval.linearize(&base, &exact_set, &steps).expect("solves");
            let differences = eval.linearize(&base, &disguised, &steps).expect("solves");
            assert_eq!(exact.sum_sq_m2, differences.sum_sq_m2);
            assert_ne!(exact.jtj, differences.jtj, "both went the same way");
            for i in 0..k {
                for j in 0..k {
                    let (a, b) = (exact.jtj[i * k + j], differences.jtj[i * k + j]);
                    let scale = (exact.jtj[i * k + i] * exact.jtj[j * k + j]).sqrt();
                    assert!((a - b).abs() <= 1e-4 * scale, "seed {seed}: JᵀJ[{i}][{j}] {a} vs {b}");
                }
                let scale = exact.jtj[i * k + i].sqrt() * exact.sum_sq_m2.sqrt();
                let (a, b) = (exact.jtr[i], differences.jtr[i]);
                assert!((a - b).abs() <= 1e-4 * scale, "Jᵀr[{i}] {a} vs {b}");
            }
        }
    }

    /// A linearisation (exact derivatives and differences, straight and
    /// profile rays) does not depend on the thread count, bit for bit.
    #[test]
    fn linearize_is_the_same_for_any_thread_count() {
        for svp in [false, true] {
            let sim = simulate(&SimConfig {
                seed: 12,
                pings: 40,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
            // Small chunks' worth of soundings: several chunks per thread.
            let eval =
                FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Quadric, 0.06).expect("ok");
            assert!(eval.len() > 2 * CHUNK, "{}", eval.len());
            let base = ErrorParameters {
                latency_s: 0.003,
                roll_scale: 1.004,
                yaw_misalignment_rad: 0.01,
                lever_arm_error_x_m: 0.1,
                lever_arm_error_y_m: -0.1,
                ..Default::default()
            };
            let steps = [1e-4, 1e-4, 1e-4, 1e-5, 1e-6];
            let perturbed: Vec<ErrorParameters> = (0..5)
                .map(|i| {
                    let mut p = base;
                    match i {
                        0 => p.latency_s += steps[0],
                        1 => p.lever_arm_error_x_m += steps[1],
                        2 => p.lever_arm_error_y_m += steps[2],
                        3 => p.yaw_misalignment_rad += steps[3],
                        _ => p.roll_scale += steps[4],
                    }
                    p
                })
                .collect();
            let runs: Vec<Linearization> = [1, 2, 3]
                .iter()
                .map(|&threads| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .expect("pool");
                    pool.install(|| eval.linearize(&base, &perturbed, &steps).expect("solves"))
                })
                .collect();
            assert_eq!(runs[0], runs[1], "svp {svp}");
            assert_eq!(runs[0], runs[2], "svp {svp}");
        }
    }
}
