//! Synthetic seabeds: depth (m, positive down) as a function of north and east.

use crate::SimError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One sinusoidal component of a rough seabed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Undulation {
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Wavelength, m.
    pub wavelength_m: f64,
    /// Direction of the wave vector, rad from north.
    pub direction_rad: f64,
    /// Phase, rad.
    pub phase_rad: f64,
}

impl Undulation {
    /// Refuses a component with a non-finite value or a wavelength that is
    /// not positive.
    pub fn validate(&self) -> Result<(), SimError> {
        let values = [self.amplitude_m, self.wavelength_m, self.direction_rad, self.phase_rad];
        if !values.iter().all(|v| v.is_finite()) {
            return Err(SimError::Config(
                "a seabed sinusoid's amplitude, wavelength, direction and phase must be finite".into(),
            ));
        }
        if !(self.wavelength_m > 0.0) {
            return Err(SimError::Config(
                "a seabed sinusoid's wavelength must be positive".into(),
            ));
        }
        Ok(())
    }
    fn depth(&self, north_m: f64, east_m: f64) -> f64 {
        PreparedUndulation::new(self).depth(north_m, east_m)
    }
}

/// An [`Undulation`] with the parts of its depth that do not depend on the
/// point worked out once: the wavenumber and the wave vector's cosine and
/// sine. The simulator evaluates the seabed some fifty times per beam, and
/// these would be half of each evaluation's cost. [`Undulation`]'s own depth is
/// this same code, so the two give the same bits.
#[derive(Debug, Clone, Copy)]
struct PreparedUndulation {
    amplitude_m: f64,
    wavenumber_per_m: f64,
    cos_direction: f64,
    sin_direction: f64,
    phase_rad: f64,
}

impl PreparedUndulation {
    #[inline]
    fn new(u: &Undulation) -> Self {
        Self {
            amplitude_m: u.amplitude_m,
            wavenumber_per_m: std::f64::consts::TAU / u.wavelength_m,
            cos_direction: u.direction_rad.cos(),
            sin_direction: u.direction_rad.sin(),
            phase_rad: u.phase_rad,
        }
    }
    #[inline]
    fn depth(&self, north_m: f64, east_m: f64) -> f64 {
        let along = north_m * self.cos_direction + east_m * self.sin_direction;
        self.amplitude_m * (self.wavenumber_per_m * along + self.phase_rad).sin()
    }
}

/// A straight bank (a ridge; a trough with a negative height) with a
/// raised-cosine cross-section: the seabed rises by
/// `height_m · cos²(π d / width_m)` where `d` is the horizontal distance from
/// the crest line, for `|d| < width_m / 2`, and is untouched beyond.
///
/// `width_m` is the full width at the base, where the bank meets the
/// surrounding seabed (its width at half height is `width_m / 2`). A
/// raised cosine is chosen over a Gaussian so that "60 m wide" has one
/// meaning, the bank ends where it says, and slope is continuous
/// everywhere (the largest slope, `π·height/width`, is at the quarter
/// points). The crest is infinitely long.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bank {
    /// Height of the crest above the surrounding seabed, m (positive: the
    /// depth is smaller over the bank).
    pub height_m: f64,
    /// Full width at the base, m.
    pub width_m: f64,
    /// Direction of the crest line, rad clockwise from north.
    pub crest_direction_rad: f64,
    /// North of a point on the crest line, m.
    pub crest_north_m: f64,
    /// East of a point on the crest line, m.
    pub crest_east_m: f64,
}

impl Bank {
    /// How much shallower the seabed is at (north, east), m.
    pub fn rise_m(&self, north_m: f64, east_m: f64) -> f64 {
        PreparedBank::new(self).rise_m(north_m, east_m)
    }
    /// Refuses a bank with a non-finite value or a width that is not
    /// positive.
    pub fn validate(&self) -> Result<(), SimError> {
        let values = [
            self.height_m,
            self.width_m,
            self.crest_direction_rad,
            self.crest_north_m,
            self.crest_east_m,
        ];
        if !values.iter().all(|v| v.is_finite()) {
            return Err(SimError::Config(
                "the bank's height, width, crest direction and crest point must be finite".into(),
            ));
        }
        if !(self.width_m > 0.0) {
            return Err(SimError::Config("the bank's width must be positive".into()));
        }
        Ok(())
    }
}

/// A [`Bank`] with its crest direction's sine and cosine worked out once
/// (see [`PreparedUndulation`]); [`Bank::rise_m`] is this same code.
#[derive(Debug, Clone, Copy)]
struct PreparedBank {
    height_m: f64,
    width_m: f64,
    sin_crest: f64,
    cos_crest: f64,
    crest_north_m: f64,
    crest_east_m: f64,
}

impl PreparedBank {
    #[inline]
    fn new(b: &Bank) -> Self {
        let (sin_crest, cos_crest) = b.crest_direction_rad.sin_cos();
        Self {
            height_m: b.height_m,
            width_m: b.width_m,
            sin_crest,
            cos_crest,
            crest_north_m: b.crest_north_m,
            crest_east_m: b.crest_east_m,
        }
    }
    #[inline]
    fn rise_m(&self, north_m: f64, east_m: f64) -> f64 {
        let (s, c) = (self.sin_crest, self.cos_crest);
        // Distance across the crest: along the crest's normal (-sin, cos).
        let d = -(north_m - self.crest_north_m) * s + (east_m - self.crest_east_m) * c;
        if d.abs() >= 0.5 * self.width_m {
            return 0.0;
        }
        let profile = (PI * d / self.width_m).cos();
        self.height_m * profile * profile
    }
}

/// A seabed prepared for many depth evaluations (the simulator's root
/// finding): its sinusoids and banks as [`PreparedUndulation`] and
/// [`PreparedBank`]. [`SeabedDepth::depth_at`] gives the same bits as
/// [`Seabed::depth_at`]: the same terms, summed in the same order (a test
/// checks every kind).
#[derive(Debug, Clone)]
pub(crate) struct SeabedDepth<'a> {
    seabed: &'a Seabed,
    components: Vec<PreparedUndulation>,
    banks: Vec<PreparedBank>,
}

impl<'a> SeabedDepth<'a> {
    pub(crate) fn new(seabed: &'a Seabed) -> Self {
        let (components, banks): (&[Undulation], &[Bank]) = match seabed {
            Seabed::Plane { .. } | Seabed::BiQuadratic { .. } => (&[], &[]),
            Seabed::Undulating { components, .. } => (components, &[]),
            Seabed::Relief { components, banks, .. } => (components, banks),
        };
        Self {
            seabed,
            components: components.iter().map(PreparedUndulation::new).collect(),
            banks: banks.iter().map(PreparedBank::new).collect(),
        }
    }
    /// Depth at (north, east), m: [`Seabed::depth_at`], bit for bit.
    #[inline]
    pub(crate) fn depth_at(&self, north_m: f64, east_m: f64) -> f64 {
        // Each arm is the expression of `Seabed::depth_at` with the
        // prepared terms in place of the raw ones.
        match self.seabed {
            Seabed::Undulating {
                depth_m,
                slope_north,
                slope_east,
                ..
            } => {
                depth_m
                    + slope_north * north_m
                    + slope_east * east_m
                    + self.components.iter().map(|u| u.depth(north_m, east_m)).sum::<f64>()
            }
            Seabed::Relief {
                depth_m,
                slope_north,
                slope_east,
                ..
            } => {
                depth_m
                    + slope_north * north_m
                    + slope_east * east_m
                    + self.components.iter().map(|u| u.depth(north_m, east_m)).sum::<f64>()
                    - self.banks.iter().map(|b| b.rise_m(north_m, east_m)).sum::<f64>()
            }
            plain => plain.depth_at(north_m, east_m),
        }
    }

    /// The plane's depth and slopes, `None` for a quadric.
    fn plane(&self) -> Option<(f64, f64, f64)> {
        match *self.seabed {
            Seabed::Plane {
                depth_m,
                slope_north,
                slope_east,
            }
            | Seabed::Undulating {
                depth_m,
                slope_north,
                slope_east,
                ..
            }
            | Seabed::Relief {
                depth_m,
                slope_north,
                slope_east,
                ..
            } => Some((depth_m, slope_north, slope_east)),
            Seabed::BiQuadratic { .. } => None,
        }
    }

    /// A bound on the seabed's slope, |∇depth|, everywhere: the plane's, a
    /// sinusoid's `|amplitude|·k` and a bank's `π·|height|/width` (the
    /// steepest point of cos²). The depth these hold for is that of the
    /// prepared terms taken as exact numbers. `None` for a quadric, whose
    /// slope grows without bound.
    pub(crate) fn slope_bound(&self) -> Option<f64> {
        let (_, slope_north, slope_east) = self.plane()?;
        let waves: f64 = self
            .components
            .iter()
            .map(|u| u.amplitude_m.abs() * u.wavenumber_per_m.abs())
            .sum();
        let banks: f64 = self.banks.iter().map(|b| PI * b.height_m.abs() / b.width_m.abs()).sum();
        // The stored cosines and sines are each within an ulp of a unit
        // vector's, so the vector's length is within 4u of 1.
        Some(slope_north.hypot(slope_east) + (waves + banks) * (1.0 + 4.0 * UNIT_ROUNDOFF))
    }

    /// The largest |depth| anywhere with |north|, |east| ≤ `r_m`.
    pub(crate) fn depth_bound_m(&self, r_m: f64) -> f64 {
        let Some((depth_m, slope_north, slope_east)) = self.plane() else {
            return f64::INFINITY;
        };
        depth_m.abs()
            + (slope_north.abs() + slope_east.abs()) * r_m
            + self.components.iter().map(|u| u.amplitude_m.abs()).sum::<f64>()
            + self.banks.iter().map(|b| b.height_m.abs()).sum::<f64>()
    }

    /// A bound, to first order in the unit roundoff u, on how far
    /// [`Self::depth_at`] (rounded, with the libm's sine and cosine) is
    /// from the same formula in exact arithmetic, anywhere with |north|,
    /// |east| ≤ `r_m`; infinite for a quadric. Every term is generous
    /// (an error of at most one ulp is taken as two); callers multiply it
    /// by a safety factor besides.
    ///
    /// - The sums: at most `n` additions, each off by u of the sum of the
    ///   terms' magnitudes, and a rounded product per slope.
    /// - A sinusoid: the argument `k·(n cos + e sin) + φ` is off by at most
    ///   u·(8·k·r + |φ|); the sine by one ulp (≤ u for |sin| ≤ 1) more, the
    ///   product with the amplitude by u: |A|·u·(3 + 8·k·r + |φ|).
    /// - A bank: the distance to the crest is off by at most
    ///   6u·(2r + |crest north| + |crest east|), the cosine's argument by
    ///   π/w times that plus 3u (π itself is rounded), the cos² profile by
    ///   twice the cosine's error, times |h| plus a rounding: |h|·u·(12π·
    ///   (2r + |crest|)/w + 17). Where the computed and the exact distance
    ///   fall on either side of the bank's edge, both rises are smaller
    ///   than that (cos² is flat there).
    pub(crate) fn rounding_bound_m(&self, r_m: f64) -> f64 {
        if self.plane().is_none() {
            return f64::INFINITY;
        }
        let terms = (self.components.len() + self.banks.len() + 5) as f64;
        let waves: f64 = self
            .components
            .iter()
            .map(|u| u.amplitude_m.abs() * (3.0 + 8.0 * u.wavenumber_per_m.abs() * r_m + u.phase_rad.abs()))
            .sum();
        let banks: f64 = self
            .banks
            .iter()
            .map(|b| {
                let crest_m = 2.0 * r_m + b.crest_north_m.abs() + b.crest_east_m.abs();
                b.height_m.abs() * (12.0 * PI * crest_m / b.width_m.abs() + 17.0)
            })
            .sum();
        UNIT_ROUNDOFF * (terms * self.depth_bound_m(r_m) + waves + banks)
    }

    /// The seabed's gradient (d depth / d north, d depth / d east) at
    /// (north, east). Only a root finder's guide: nothing recorded depends
    /// on its bits.
    pub(crate) fn gradient_at(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        let Some((_, slope_north, slope_east)) = self.plane() else {
            let Seabed::BiQuadratic { coefficients: c } = self.seabed else {
                return (0.0, 0.0);
            };
            return (
                c[1] + 2.0 * c[3] * north_m + c[4] * east_m,
                c[2] + c[4] * north_m + 2.0 * c[5] * east_m,
            );
        };
        let (mut north, mut east) = (slope_north, slope_east);
        for u in &self.components {
            let along = north_m * u.cos_direction + east_m * u.sin_direction;
            let rate = u.amplitude_m * u.wavenumber_per_m * (u.wavenumber_per_m * along + u.phase_rad).cos();
            north += rate * u.cos_direction;
            east += rate * u.sin_direction;
        }
        for b in &self.banks {
            let d = -(north_m - b.crest_north_m) * b.sin_crest + (east_m - b.crest_east_m) * b.cos_crest;
            if d.abs() < 0.5 * b.width_m {
                // rise = h·cos²(πd/w): d rise / d d = -h·(π/w)·sin(2πd/w),
                // and the depth falls by the rise.
                let rate = -b.height_m * (PI / b.width_m) * (2.0 * PI * d / b.width_m).sin();
                north -= rate * -b.sin_crest;
                east -= rate * b.cos_crest;
            }
        }
        (north, east)
    }
}

/// Half an ulp of 1: the largest relative error of one rounded operation.
pub(crate) const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// A seabed model; its JSON form goes into `truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Seabed {
    /// A plane: `depth = depth_m + slope_north·n + slope_east·e` (a flat
    /// seabed has zero slopes).
    Plane {
        /// Depth at the origin, m.
        depth_m: f64,
        /// dz/dn (positive: deeper to the north).
        slope_north: f64,
        /// dz/de.
        slope_east: f64,
    },
    /// `depth = c0 + c1 n + c2 e + c3 n² + c4 n e + c5 e²`.
    BiQuadratic {
        /// The six coefficients (SI: m, m/m, m/m²).
        coefficients: [f64; 6],
    },
    /// A plane plus a sum of sinusoids (random roughness or sand waves).
    Undulating {
        /// Depth at the origin, m.
        depth_m: f64,
        /// dz/dn.
        slope_north: f64,
        /// dz/de.
        slope_east: f64,
        /// The components.
        components: Vec<Undulation>,
    },
    /// A plane plus sinusoids plus banks. A seabed without banks is
    /// [`Seabed::Undulating`] (or [`Seabed::Plane`]), so that its
    /// `truth.json` has no `banks` and reads as one of those kinds.
    Relief {
        /// Depth at the origin away from the banks, m.
        depth_m: f64,
        /// dz/dn.
        slope_north: f64,
        /// dz/de.
        slope_east: f64,
        /// The sinusoids (possibly none).
        components: Vec<Undulation>,
        /// The banks.
        banks: Vec<Bank>,
    },
}

impl Seabed {
    /// A flat seabed at `depth_m`.
    pub fn flat(depth_m: f64) -> Self {
        Self::Plane {
            depth_m,
            slope_north: 0.0,
            slope_east: 0.0,
        }
    }
    /// Depth at (north, east), m.
    pub fn depth_at(&self, north_m: f64, east_m: f64) -> f64 {
        match self {
            Self::Plane {
                depth_m,
                slope_north,
                slope_east,
            } => depth_m + slope_north * north_m + slope_east * east_m,
            Self::BiQuadratic { coefficients: c } => {
                c[0] + c[1] * north_m
                    + c[2] * east_m
                    + c[3] * north_m * north_m
                    + c[4] * north_m * east_m
                    + c[5] * east_m * east_m
            }
            Self::Undulating {
                depth_m,
                slope_north,
                slope_east,
                components,
            } => {
                depth_m
                    + slope_north * north_m
                    + slope_east * east_m
                    + components.iter().map(|u| u.depth(north_m, east_m)).sum::<f64>()
            }
            Self::Relief {
                depth_m,
                slope_north,
                slope_east,
                components,
                banks,
            } => {
                depth_m
                    + slope_north * north_m
                    + slope_east * east_m
                    + components.iter().map(|u| u.depth(north_m, east_m)).sum::<f64>()
                    - banks.iter().map(|b| b.rise_m(north_m, east_m)).sum::<f64>()
            }
        }
    }
    /// Refuses a seabed with a non-finite number, or a sinusoid or bank
    /// that [`Undulation::validate`] or [`Bank::validate`] refuses, so that
    /// `depth_at` is finite everywhere.
    pub fn validate(&self) -> Result<(), SimError> {
        let (plane, components, banks): (&[f64], &[Undulation], &[Bank]) = match self {
            Self::Plane {
                depth_m,
                slope_north,
                slope_east,
            } => (&[*depth_m, *slope_north, *slope_east], &[], &[]),
            Self::BiQuadratic { coefficients } => (coefficients, &[], &[]),
            Self::Undulating {
                depth_m,
                slope_north,
                slope_east,
                components,
            } => (&[*depth_m, *slope_north, *slope_east], components, &[]),
            Self::Relief {
                depth_m,
                slope_north,
                slope_east,
                components,
                banks,
            } => (&[*depth_m, *slope_north, *slope_east], components, banks),
        };
        if !plane.iter().all(|v| v.is_finite()) {
            return Err(SimError::Config("the seabed's depth and slopes must be finite".into()));
        }
        components.iter().try_for_each(Undulation::validate)?;
        banks.iter().try_for_each(Bank::validate)
    }
    /// The nominal depth at the origin, m (a bank or a sinusoid through
    /// the origin counts).
    pub fn nominal_depth_m(&self) -> f64 {
        self.depth_at(0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepared_depths_are_the_seabeds_bit_for_bit() {
        let waves = vec![
            Undulation {
                amplitude_m: 0.3,
                wavelength_m: 25.0,
                direction_rad: 0.83,
                phase_rad: 2.1,
            },
            Undulation {
                amplitude_m: 0.017,
                wavelength_m: 4.3,
                direction_rad: -2.9,
                phase_rad: 5.5,
            },
        ];
        let bank = Bank {
            height_m: 1.5,
            width_m: 60.0,
            crest_direction_rad: 1.9,
            crest_north_m: 40.0,
            crest_east_m: -12.0,
        };
        let seabeds = [
            Seabed::Plane {
                depth_m: 20.0,
                slope_north: 0.031,
                slope_east: -0.017,
            },
            Seabed::BiQuadratic {
                coefficients: [20.0, 0.01, -0.02, 1e-4, -2e-4, 3e-4],
            },
            Seabed::Undulating {
                depth_m: 20.0,
                slope_north: 0.02,
                slope_east: 0.0,
                components: waves.clone(),
            },
            Seabed::Relief {
                depth_m: 20.0,
                slope_north: 0.0,
                slope_east: 0.01,
                components: waves,
                banks: vec![bank, Bank { height_m: -0.7, ..bank }],
            },
        ];
        for seabed in &seabeds {
            let prepared = SeabedDepth::new(seabed);
            for i in 0..2000 {
                let t = i as f64;
                let (north_m, east_m) = (t * 0.731 - 600.0 + (t * 0.37).sin(), 5e3 * (t * 0.013).cos());
                for scale in [1.0, 1e-3, 1e4] {
                    let (n, e) = (north_m * scale, east_m * scale);
                    assert_eq!(
                        prepared.depth_at(n, e).to_bits(),
                        seabed.depth_at(n, e).to_bits(),
                        "{seabed:?} at {n}, {e}"
                    );
                }
            }
        }
    }

    #[test]
    fn plane_and_quadric_depths() {
        assert_eq!(Seabed::flat(20.0).depth_at(5.0, -3.0), 20.0);
        let q = Seabed::BiQuadratic {
            coefficients: [20.0, 0.1, 0.0, 0.001, 0.0, 0.002],
        };
        assert!((q.depth_at(10.0, 10.0) - (20.0 + 1.0 + 0.1 + 0.2)).abs() < 1e-12);
        let json = serde_json::to_value(&q).expect("serialises");
        assert_eq!(json["kind"], "bi_quadratic");
    }

    #[test]
    fn a_bank_rises_over_its_width_and_serialises() {
        let bank = Bank {
            height_m: 1.0,
            width_m: 60.0,
            crest_direction_rad: 90f64.to_radians(),
            crest_north_m: 10.0,
            crest_east_m: 0.0,
        };
        let seabed = Seabed::Relief {
            depth_m: 20.0,
            slope_north: 0.0,
            slope_east: 0.0,
            components: Vec::new(),
            banks: vec![bank],
        };
        // Crest running east through north 10: shallowest along it, half
        // height 15 m to either side, untouched 30 m away and beyond.
        assert!((seabed.depth_at(10.0, 123.0) - 19.0).abs() < 1e-12);
        assert!((seabed.depth_at(25.0, -7.0) - 19.5).abs() < 1e-12);
        assert!((seabed.depth_at(-5.0, 0.0) - 19.5).abs() < 1e-12);
        assert_eq!(seabed.depth_at(40.0, 0.0), 20.0);
        assert_eq!(seabed.depth_at(-100.0, 0.0), 20.0);
        let json = serde_json::to_value(&seabed).expect("serialises");
        assert_eq!(json["kind"], "relief");
        assert_eq!(json["banks"][0]["width_m"], 60.0);
        let back: Seabed = serde_json::from_value(json).expect("reads back");
        assert_eq!(back, seabed);
        assert!(back.validate().is_ok());
        assert!(
            Bank {
                height_m: f64::NAN,
                ..bank
            }
            .validate()
            .is_err()
        );
        assert!(Bank { width_m: -1.0, ..bank }.validate().is_err());
        assert!(
            Bank {
                crest_east_m: f64::INFINITY,
                ..bank
            }
            .validate()
            .is_err()
        );
        let wave = Undulation {
            amplitude_m: 0.3,
            wavelength_m: -25.0,
            direction_rad: 0.0,
            phase_rad: 0.0,
        };
        assert!(matches!(
            Seabed::Undulating {
                depth_m: 20.0,
                slope_north: 0.0,
                slope_east: 0.0,
                components: vec![wave],
            }
            .validate(),
            Err(SimError::Config(_))
        ));
    }
}
