//! Coordinate reference systems for outputs: the survey's local frame, WGS
//! 84 geographic (EPSG:4326) or UTM on WGS 84 (EPSG:326NN north, 327NN
//! south), projected with `proj4rs` (its extended transverse Mercator)
//! from the latitude and longitude the survey's [`LocalFrame`] gives.

use crate::LocalFrame;
use thiserror::Error;

/// Why a CRS cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CrsError {
    /// The text names no CRS wobble writes.
    #[error(
        "unknown CRS `{0}` (expected auto, local, EPSG:4326, EPSG:326NN (UTM north) or EPSG:327NN (UTM south), NN 01–60)"
    )]
    Unknown(String),
    /// The projection library refused a point or a definition.
    #[error("projecting to {crs}: {message}")]
    Projection {
        /// The CRS.
        crs: String,
        /// What the library said.
        message: String,
    },
    /// A geodetic CRS was asked for a survey whose local frame has no
    /// geodetic anchor.
    #[error(
        "the survey's local frame has no geodetic anchor (an interchange directory without origin.json, or a \
         simulation without --origin): its positions can only be written in the local frame"
    )]
    NoOrigin,
}

/// What the user asked for (`--crs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrsRequest {
    /// UTM in the zone of the data when the survey is anchored, else the
    /// local frame.
    Auto,
    /// A definite CRS.
    Fixed(Crs),
}

/// A CRS wobble writes positions in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crs {
    /// The survey's local level frame: north and east in metres about its
    /// origin (interchange §1).
    Local,
    /// WGS 84 latitude and longitude, degrees (EPSG:4326).
    Geographic,
    /// UTM on WGS 84, zone 1–60, north or south (EPSG:326NN / 327NN).
    Utm {
        /// Zone number.
        zone: u8,
        /// Northern hemisphere (false northing 0) or southern (10 000 km).
        north: bool,
    },
}

impl std::str::FromStr for CrsRequest {
    type Err = CrsError;
    fn from_str(s: &str) -> Result<Self, CrsError> {
        let text = s.trim();
        let lower = text.to_ascii_lowercase();
        let unknown = || CrsError::Unknown(text.to_string());
        match lower.as_str() {
            "auto" => return Ok(Self::Auto),
            "local" => return Ok(Self::Fixed(Crs::Local)),
            _ => {}
        }
        let code: u32 = lower
            .strip_prefix("epsg:")
            .and_then(|c| c.parse().ok())
            .ok_or_else(unknown)?;
        let crs = match code {
            4326 => Crs::Geographic,
            32601..=32660 => Crs::Utm {
                zone: (code - 32600) as u8,
                north: true,
            },
            32701..=32760 => Crs::Utm {
                zone: (code - 32700) as u8,
                north: false,
            },
            _ => return Err(unknown()),
        };
        Ok(Self::Fixed(crs))
    }
}

impl CrsRequest {
    /// The CRS to write in: `Auto` is the UTM zone (and hemisphere) of the
    /// local frame's origin when there is one, else the local frame; a
    /// geodetic CRS without an origin is refused.
    pub fn resolve(self, origin: Option<&LocalFrame>) -> Result<Crs, CrsError> {
        match (self, origin) {
            (Self::Auto, None) => Ok(Crs::Local),
            (Self::Auto, Some(frame)) => {
                let (lat, lon) = frame.origin_deg();
                Ok(Crs::Utm {
                    zone: utm_zone(lat, lon),
                    north: lat >= 0.0,
                })
            }
            (Self::Fixed(Crs::Local), _) => Ok(Crs::Local),
            (Self::Fixed(_), None) => Err(CrsError::NoOrigin),
            (Self::Fixed(crs), Some(_)) => Ok(crs),
        }
    }
}

impl Crs {
    /// The EPSG code (`None` for the local frame).
    pub fn epsg(&self) -> Option<u32> {
        match *self {
            Crs::Local => None,
            Crs::Geographic => Some(4326),
            Crs::Utm { zone, north } => Some(if north { 32600 } else { 32700 } + u32::from(zone)),
        }
    }

    /// A name for headers: `EPSG:32631 (WGS 84 / UTM zone 31N)`.
    pub fn describe(&self) -> String {
        match *self {
            Crs::Local => {
                "the survey's local frame (north, east in metres about its origin; no geodetic anchor)".into()
            }
            Crs::Geographic => "EPSG:4326 (WGS 84 latitude, longitude in degrees)".into(),
            Crs::Utm { zone, north } => format!(
                "EPSG:{} (WGS 84 / UTM zone {zone}{})",
                self.epsg().unwrap_or_default(),
                if north { "N" } else { "S" }
            ),
        }
    }

    /// The CRS as OGC WKT 1 (the form LAS 1.4's WKT record and GIS tools
    /// read), `None` for the local frame.
    pub fn wkt(&self) -> Option<String> {
        const GEOGCS: &str = "GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,\
                              AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,\
                              AUTHORITY[\"EPSG\",\"8901\"]],UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\",\"9122\"]],\
                              AUTHORITY[\"EPSG\",\"4326\"]]";
        match *self {
            Crs::Local => None,
            Crs::Geographic => Some(GEOGCS.to_string()),
            Crs::Utm { zone, north } => Some(format!(
                "PROJCS[\"WGS 84 / UTM zone {zone}{hemisphere}\",{GEOGCS},PROJECTION[\"Transverse_Mercator\"],\
                 PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",{meridian}],\
                 PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],\
                 PARAMETER[\"false_northing\",{false_northing}],UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],\
                 AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH],AUTHORITY[\"EPSG\",\"{code}\"]]",
                hemisphere = if north { "N" } else { "S" },
                meridian = 6 * i32::from(zone) - 183,
                false_northing = if north { 0 } else { 10_000_000 },
                code = self.epsg().unwrap_or_default(),
            )),
        }
    }

    /// Column names of the two horizontal coordinates, in the order
    /// [`Projector::project`] returns them.
    pub fn columns(&self) -> [&'static str; 2] {
        match self {
            Crs::Local => ["north_m", "east_m"],
            Crs::Geographic => ["latitude_deg", "longitude_deg"],
            Crs::Utm { .. } => ["northing_m", "easting_m"],
        }
    }

    /// A projector from `frame` into this CRS.
    pub fn projector(&self, frame: &LocalFrame) -> Result<Projector, CrsError> {
        let utm = match *self {
            Crs::Utm { zone, north } => {
                let definition = format!(
                    "+proj=utm +zone={zone}{} +datum=WGS84 +units=m",
                    if north { "" } else { " +south" }
                );
                let error = |e: proj4rs::errors::Error| CrsError::Projection {
                    crs: self.describe(),
                    message: e.to_string(),
                };
                Some((
                    proj4rs::Proj::from_proj_string("+proj=longlat +datum=WGS84").map_err(error)?,
                    proj4rs::Proj::from_proj_string(&definition).map_err(error)?,
                ))
            }
            _ => None,
        };
        Ok(Projector {
            crs: *self,
            frame: *frame,
            utm,
        })
    }
}

/// The standard UTM zone of a point: 6° bands from 180° W, with the
/// exceptions of south-west Norway (32V) and Svalbard (31X, 33X, 35X, 37X).
pub fn utm_zone(lat_deg: f64, lon_deg: f64) -> u8 {
    let lon = (lon_deg + 180.0).rem_euclid(360.0) - 180.0;
    let mut zone = (((lon + 180.0) / 6.0).floor() as i64 + 1).clamp(1, 60) as u8;
    if (56.0..64.0).contains(&lat_deg) && (3.0..12.0).contains(&lon) {
        zone = 32;
    }
    if (72.0..84.0).contains(&lat_deg) {
        zone = match lon {
            l if (0.0..9.0).contains(&l) => 31,
            l if (9.0..21.0).contains(&l) => 33,
            l if (21.0..33.0).contains(&l) => 35,
            l if (33.0..42.0).contains(&l) => 37,
            _ => zone,
        };
    }
    zone
}

/// Positions of one local frame in one CRS (the projection set up once).
#[derive(Debug)]
pub struct Projector {
    crs: Crs,
    frame: LocalFrame,
    /// Geographic and UTM definitions, for [`Crs::Utm`].
    utm: Option<(proj4rs::Proj, proj4rs::Proj)>,
}

impl Projector {
    /// The CRS.
    pub fn crs(&self) -> Crs {
        self.crs
    }

    /// The position (north, east) of the local frame in the CRS: (north,
    /// east) m, (latitude, longitude) °, or (northing, easting) m.
    pub fn project(&self, north_m: f64, east_m: f64) -> Result<(f64, f64), CrsError> {
        match (&self.crs, &self.utm) {
            (Crs::Local, _) => Ok((north_m, east_m)),
            (Crs::Geographic, _) => Ok(self.frame.to_geographic(north_m, east_m)),
            (_, Some((geographic, utm))) => {
                let (lat, lon) = self.frame.to_geographic(north_m, east_m);
                let mut point = (lon.to_radians(), lat.to_radians(), 0.0);
                proj4rs::transform::transform(geographic, utm, &mut point).map_err(|e| self.error(e))?;
                Ok((point.1, point.0))
            }
            (Crs::Utm { .. }, None) => Err(self.error_text("no projection set up")),
        }
    }

    /// The inverse of [`Self::project`]: (north, east) m in the local frame.
    pub fn unproject(&self, a: f64, b: f64) -> Result<(f64, f64), CrsError> {
        match (&self.crs, &self.utm) {
            (Crs::Local, _) => Ok((a, b)),
            (Crs::Geographic, _) => Ok(self.frame.to_local(a, b)),
            (_, Some((geographic, utm))) => {
                let mut point = (b, a, 0.0);
                proj4rs::transform::transform(utm, geographic, &mut point).map_err(|e| self.error(e))?;
                Ok(self.frame.to_local(point.1.to_degrees(), point.0.to_degrees()))
            }
            (Crs::Utm { .. }, None) => Err(self.error_text("no projection set up")),
        }
    }

    fn error(&self, e: proj4rs::errors::Error) -> CrsError {
        self.error_text(&e.to_string())
    }

    fn error_text(&self, message: &str) -> CrsError {
        CrsError::Projection {
            crs: self.crs.describe(),
            message: message.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wkt_names_the_zone_its_meridian_and_the_code() {
        let wkt = Crs::Utm { zone: 32, north: true }.wkt().expect("a WKT");
        assert!(
            wkt.starts_with("PROJCS[\"WGS 84 / UTM zone 32N\",GEOGCS[\"WGS 84\""),
            "{wkt}"
        );
        assert!(wkt.contains("PARAMETER[\"central_meridian\",9]"), "{wkt}");
        assert!(wkt.ends_with("AUTHORITY[\"EPSG\",\"32632\"]]"), "{wkt}");
        let south = Crs::Utm { zone: 56, north: false }.wkt().expect("a WKT");
        assert!(
            south.contains("false_northing\",10000000") && south.contains("\"32756\""),
            "{south}"
        );
        assert!(
            Crs::Geographic
                .wkt()
                .expect("a WKT")
                .ends_with("AUTHORITY[\"EPSG\",\"4326\"]]")
        );
        assert_eq!(Crs::Local.wkt(), None);
        // Balanced brackets.
        let depth = wkt
            .chars()
            .fold(0i32, |d, c| d + i32::from(c == '[') - i32::from(c == ']'));
        assert_eq!(depth, 0);
    }

    #[test]
    fn zones_follow_the_bands_and_their_exceptions() {
        assert_eq!(utm_zone(0.0, -180.0), 1);
        assert_eq!(utm_zone(0.0, 3.0), 31);
        assert_eq!(utm_zone(0.0, 179.9), 60);
        assert_eq!(utm_zone(60.0, 5.0), 32);
        assert_eq!(utm_zone(78.0, 15.0), 33);
        assert_eq!(utm_zone(-33.86, 151.21), 56);
    }

    #[test]
    fn parses_the_codes_and_refuses_the_rest() {
        assert_eq!("auto".parse::<CrsRequest>(), Ok(CrsRequest::Auto));
        assert_eq!(
            "EPSG:4326".parse::<CrsRequest>(),
            Ok(CrsRequest::Fixed(Crs::Geographic))
        );
        assert_eq!(
            "epsg:32631".parse::<CrsRequest>(),
            Ok(CrsRequest::Fixed(Crs::Utm { zone: 31, north: true }))
        );
        assert_eq!(
            "EPSG:32756".parse::<CrsRequest>(),
            Ok(CrsRequest::Fixed(Crs::Utm { zone: 56, north: false }))
        );
        for bad in ["EPSG:32661", "EPSG:3857", "utm", "EPSG:"] {
            assert!(bad.parse::<CrsRequest>().is_err(), "{bad}");
        }
        assert_eq!(
            CrsRequest::Fixed(Crs::Geographic).resolve(None),
            Err(CrsError::NoOrigin)
        );
        assert_eq!(CrsRequest::Auto.resolve(None), Ok(Crs::Local));
        let frame = LocalFrame::new(-33.86, 151.21);
        assert_eq!(
            CrsRequest::Auto.resolve(Some(&frame)),
            Ok(Crs::Utm { zone: 56, north: false })
        );
    }

    /// Published reference points: GeographicLib's GeoConvert (`33.3 44.4`
    /// → `38n 444140.54 3684706.36`), and points on a central meridian,
    /// where the easting is exactly the false easting.
    #[test]
    fn utm_matches_published_points() {
        let utm = |frame: &LocalFrame, zone: u8, north: bool| {
            Crs::Utm { zone, north }
                .projector(frame)
                .expect("sets up")
                .project(0.0, 0.0)
                .expect("projects")
        };
        let frame = LocalFrame::new(33.3, 44.4);
        let (n, e) = utm(&frame, 38, true);
        assert!((e - 444_140.54).abs() < 0.01, "easting {e}");
        assert!((n - 3_684_706.36).abs() < 0.01, "northing {n}");
        let equator = LocalFrame::new(0.0, 3.0);
        let (n, e) = utm(&equator, 31, true);
        assert!(n.abs() < 1e-6 && (e - 500_000.0).abs() < 1e-6, "{n} {e}");
        let south = LocalFrame::new(-10.0, 9.0);
        let (n, e) = utm(&south, 32, false);
        assert!(
            (e - 500_000.0).abs() < 1e-6 && n < 10_000_000.0 && n > 8_000_000.0,
            "{n} {e}"
        );
    }

    proptest! {
        /// Local → projected → local is the identity to a millimetre over a
        /// survey's extent, anywhere between 80° S and 84° N, in each CRS.
        #[test]
        fn local_projected_local_round_trips_to_a_millimetre(
            lat in -80.0f64..84.0, lon in -179.0f64..179.0,
            north in -5000.0f64..5000.0, east in -5000.0f64..5000.0,
        ) {
            let frame = LocalFrame::new(lat, lon);
            let crs = CrsRequest::Auto.resolve(Some(&frame)).expect("anchored");
            for crs in [crs, Crs::Geographic, Crs::Local] {
                let projector = crs.projector(&frame).expect("sets up");
                let (a, b) = projector.project(north, east).expect("projects");
                let (n, e) = projector.unproject(a, b).expect("inverts");
                prop_assert!((n - north).abs() < 1e-3 && (e - east).abs() < 1e-3,
                    "{crs:?}: ({north}, {east}) → ({a}, {b}) → ({n}, {e})");
            }
        }
    }
}
