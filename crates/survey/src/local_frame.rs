//! The local level frame of a survey (interchange §1: north, east about an
//! origin) tied to WGS 84: where its origin is, and how it maps to
//! latitude and longitude — the vendor readers' map, so that positions
//! written back in geographic or projected coordinates land where the file
//! had them.

/// WGS 84 semi-major axis, m.
const WGS84_A: f64 = 6_378_137.0;
/// WGS 84 first eccentricity squared.
const WGS84_E2: f64 = 6.694_379_990_14e-3;

/// A local level frame (north, east) about an origin: equirectangular with
/// the WGS 84 radii of curvature at the origin (meridional `M` for north,
/// prime vertical `N·cos φ₀` for east).
///
/// Over the few kilometres of a survey line the scale error is
/// `≈ Δφ·(3e²/2)·sin 2φ₀` in north and `≈ Δφ·tan φ₀` in east (a line 1 km
/// north-south at 60° N: 0.3 mm and 0.3 m per km east of the origin meridian
/// respectively, i.e. ~3·10⁻⁴ relative) — negligible for calibration, which
/// depends on relative positions within a few hundred metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    lat0_rad: f64,
    lon0_rad: f64,
    m_per_rad_north: f64,
    m_per_rad_east: f64,
}

impl LocalFrame {
    /// A frame with its origin at (`lat_deg`, `lon_deg`).
    pub fn new(lat_deg: f64, lon_deg: f64) -> Self {
        let lat0_rad = lat_deg.to_radians();
        let s2 = lat0_rad.sin().powi(2);
        let w = 1.0 - WGS84_E2 * s2;
        let m = WGS84_A * (1.0 - WGS84_E2) / (w * w.sqrt());
        let n = WGS84_A / w.sqrt();
        Self {
            lat0_rad,
            lon0_rad: lon_deg.to_radians(),
            m_per_rad_north: m,
            m_per_rad_east: n * lat0_rad.cos(),
        }
    }

    /// The origin (latitude, longitude), degrees.
    pub fn origin_deg(&self) -> (f64, f64) {
        (self.lat0_rad.to_degrees(), self.lon0_rad.to_degrees())
    }

    /// (north, east) in metres of (`lat_deg`, `lon_deg`).
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let dlat = lat_deg.to_radians() - self.lat0_rad;
        let mut dlon = lon_deg.to_radians() - self.lon0_rad;
        // Across the antimeridian.
        dlon = (dlon + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        (dlat * self.m_per_rad_north, dlon * self.m_per_rad_east)
    }

    /// (latitude, longitude) in degrees of (`north_m`, `east_m`).
    pub fn to_geographic(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        (
            (self.lat0_rad + north_m / self.m_per_rad_north).to_degrees(),
            (self.lon0_rad + east_m / self.m_per_rad_east).to_degrees(),
        )
    }
}
