//! Synthetic seabeds: depth (m, positive down) as a function of north and east.

use serde::{Deserialize, Serialize};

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
    fn depth(&self, north_m: f64, east_m: f64) -> f64 {
        let k = std::f64::consts::TAU / self.wavelength_m;
        let along = north_m * self.direction_rad.cos() + east_m * self.direction_rad.sin();
        self.amplitude_m * (k * along + self.phase_rad).sin()
    }
}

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
        }
    }
    /// The nominal depth at the origin, m.
    pub fn nominal_depth_m(&self) -> f64 {
        self.depth_at(0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
