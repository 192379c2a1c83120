//! The report's depth grids as files that GIS tools open in place: GeoTIFF
//! by default (float32, the CRS in its GeoKeys), or ESRI ASCII grids; in
//! the UTM zone of the survey's geodetic anchor when it has one (as
//! `wobble grid --crs auto`), else in the survey's local frame, which the
//! page then says.

use crate::{Grid, GridFrame, GridGeometry, ReportError};
use serde::{Deserialize, Serialize};
use std::str::FromStr;
use thiserror::Error;
use wobble_survey::{Crs, CrsError, CrsRequest, LocalFrame, Projector};

/// How a report writes its depth grids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GridFormat {
    /// GeoTIFF (`.tif`): float32 depth, tie point, pixel scale, the EPSG
    /// code in the GeoKeys (none in the local frame), nodata −9999.
    #[default]
    GeoTiff,
    /// ESRI ASCII grid (`.asc`): text, no CRS of its own.
    EsriAscii,
}

/// A grid format name that is neither `tif` nor `asc`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown grid format `{0}` (expected tif (GeoTIFF) or asc (ESRI ASCII grid))")]
pub struct UnknownGridFormat(pub String);

impl FromStr for GridFormat {
    type Err = UnknownGridFormat;
    fn from_str(s: &str) -> Result<Self, UnknownGridFormat> {
        match s.trim().to_ascii_lowercase().as_str() {
            "tif" | "tiff" | "geotiff" => Ok(Self::GeoTiff),
            "asc" | "esri" => Ok(Self::EsriAscii),
            _ => Err(UnknownGridFormat(s.to_string())),
        }
    }
}

impl GridFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::GeoTiff => "tif",
            Self::EsriAscii => "asc",
        }
    }

    /// `stem.tif` or `stem.asc`.
    pub fn file_name(self, stem: &str) -> String {
        format!("{stem}.{}", self.extension())
    }

    /// The bytes of `grid` (east/north in `crs`) in this format.
    pub(crate) fn encode(self, grid: &Grid, crs: Crs) -> Result<Vec<u8>, ReportError> {
        match self {
            Self::GeoTiff => grid.to_geotiff(crs.epsg()),
            Self::EsriAscii => Ok(grid.to_esri_ascii()?.into_bytes()),
        }
    }
}

fn crs_error(e: CrsError) -> ReportError {
    ReportError::Input(format!("the grids' coordinates: {e}"))
}

/// The CRS of a report's grids: the UTM zone (and hemisphere) of the
/// anchor `origin` of the survey's local frame, or the local frame itself
/// without one.
pub(crate) fn grid_crs(origin: Option<&LocalFrame>) -> Result<Crs, ReportError> {
    CrsRequest::Auto.resolve(origin).map_err(crs_error)
}

fn projector(origin: Option<&LocalFrame>, crs: Crs) -> Result<Projector, ReportError> {
    if crs == Crs::Geographic {
        return Err(ReportError::Input(
            "a grid needs square cells in metres, not latitude and longitude".into(),
        ));
    }
    if crs != Crs::Local && origin.is_none() {
        return Err(crs_error(CrsError::NoOrigin));
    }
    // The local frame needs no anchor: its projection is the identity.
    let frame = origin.copied().unwrap_or_else(|| LocalFrame::new(0.0, 0.0));
    crs.projector(&frame).map_err(crs_error)
}

/// Each of `sets` (north, east, depth in the local frame anchored at
/// `origin`) gridded in `crs` at `cell_m`, all on one geometry: the mean
/// depth of the soundings in each cell, as `wobble grid` does.
pub(crate) fn grids_in(
    sets: &[&[[f64; 3]]],
    origin: Option<&LocalFrame>,
    crs: Crs,
    cell_m: f64,
) -> Result<Vec<Grid>, ReportError> {
    let projector = projector(origin, crs)?;
    let projected: Vec<Vec<[f64; 3]>> = sets
        .iter()
        .map(|set| {
            set.iter()
                .filter(|p| p.iter().all(|v| v.is_finite()))
                .map(|p| projector.project(p[0], p[1]).map(|(n, e)| [n, e, p[2]]))
                .collect::<Result<Vec<_>, _>>()
        })
        .collect::<Result<_, _>>()
        .map_err(crs_error)?;
    let refs: Vec<&[[f64; 3]]> = projected.iter().map(Vec::as_slice).collect();
    let geometry = GridGeometry::covering(&refs, GridFrame::EastNorth, cell_m);
    Ok(projected.iter().map(|p| Grid::from_points(p, geometry)).collect())
}

/// `grid` (east/north in the local frame anchored at `origin`) on cells of
/// the same size in `crs`: each cell takes the value of the local cell its
/// centre falls in. The UTM grid is turned against the local one by the
/// meridian convergence, so its cells cannot be the local cells relabelled.
pub(crate) fn resampled_in(grid: &Grid, origin: Option<&LocalFrame>, crs: Crs) -> Result<Grid, ReportError> {
    if crs == Crs::Local {
        return Ok(grid.clone());
    }
    if grid.geometry.frame != GridFrame::EastNorth {
        return Err(ReportError::Input("only east/north grids can be reprojected".into()));
    }
    let projector = projector(origin, crs)?;
    let g = grid.geometry;
    let mut centres = Vec::new();
    for j in 0..g.ny {
        for i in 0..g.nx {
            let v = grid.get(i, j);
            if v.is_finite() {
                let (east, north) = (
                    g.x0_m + (i as f64 + 0.5) * g.cell_m,
                    g.y0_m + (j as f64 + 0.5) * g.cell_m,
                );
                let (n, e) = projector.project(north, east).map_err(crs_error)?;
                centres.push([n, e, v]);
            }
        }
    }
    let out = GridGeometry::covering(&[&centres], GridFrame::EastNorth, g.cell_m);
    let mut values = vec![f64::NAN; out.nx * out.ny];
    let mut counts = vec![0u32; out.nx * out.ny];
    for j in 0..out.ny {
        for i in 0..out.nx {
            let (x, y) = (
                out.x0_m + (i as f64 + 0.5) * out.cell_m,
                out.y0_m + (j as f64 + 0.5) * out.cell_m,
            );
            let (north, east) = projector.unproject(y, x).map_err(crs_error)?;
            if let Some((si, sj)) = g.cell_of(east, north) {
                let k = j * out.nx + i;
                values[k] = grid.get(si, sj);
                counts[k] = grid.counts[sj * g.nx + si];
            }
        }
    }
    Ok(Grid {
        geometry: out,
        values,
        counts,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_parse_and_name_files() {
        assert_eq!("tif".parse::<GridFormat>(), Ok(GridFormat::GeoTiff));
        assert_eq!("GeoTIFF".parse::<GridFormat>(), Ok(GridFormat::GeoTiff));
        assert_eq!("asc".parse::<GridFormat>(), Ok(GridFormat::EsriAscii));
        let e = "png".parse::<GridFormat>().expect_err("refused");
        assert!(e.to_string().contains("`png`"), "{e}");
        assert_eq!(GridFormat::default().file_name("grid_after"), "grid_after.tif");
        assert_eq!(GridFormat::EsriAscii.file_name("grid_after"), "grid_after.asc");
    }

    /// Equal grids, NaN (empty) cells alike.
    fn same(a: &Grid, b: &Grid) -> bool {
        a.geometry == b.geometry
            && a.counts == b.counts
            && a.values
                .iter()
                .map(|v| v.to_bits())
                .eq(b.values.iter().map(|v| v.to_bits()))
    }

    fn patch() -> Vec<[f64; 3]> {
        (0..400)
            .map(|k| {
                [
                    (k / 20) as f64 * 0.5,
                    (k % 20) as f64 * 0.5,
                    20.0 + 0.01 * (k % 20) as f64,
                ]
            })
            .collect()
    }

    /// Anchored: UTM of the anchor's zone, the grid where the anchor
    /// projects (54.18° N 7.89° E: zone 32N, easting about 427 km); the
    /// same depths as the local grid. Not anchored: the local grid.
    #[test]
    fn grids_land_in_the_anchor_s_utm_zone() {
        let points = patch();
        let origin = LocalFrame::new(54.18, 7.89);
        let crs = grid_crs(Some(&origin)).expect("crs");
        assert_eq!(crs.epsg(), Some(32632));
        let grids = grids_in(&[&points], Some(&origin), crs, 1.0).expect("grids");
        let g = &grids[0];
        assert!((g.geometry.x0_m - 427_000.0).abs() < 2_000.0, "{}", g.geometry.x0_m);
        assert!((g.geometry.y0_m - 6_004_000.0).abs() < 5_000.0, "{}", g.geometry.y0_m);
        assert_eq!(g.counts.iter().map(|&c| c as usize).sum::<usize>(), points.len());
        let local_crs = grid_crs(None).expect("local");
        assert_eq!(local_crs, Crs::Local);
        let local = grids_in(&[&points], None, local_crs, 1.0).expect("local grid");
        assert!(same(&local[0], &Grid::covering(&points, GridFrame::EastNorth, 1.0)));
        assert!(grids_in(&[&points], None, crs, 1.0).is_err(), "UTM needs an anchor");
        assert!(grids_in(&[&points], Some(&origin), Crs::Geographic, 1.0).is_err());
    }

    /// Resampled into UTM, every filled local cell's value is still there
    /// and no value is made up.
    #[test]
    fn resampling_keeps_the_values() {
        let points = patch();
        let local = Grid::covering(&points, GridFrame::EastNorth, 1.0);
        let origin = LocalFrame::new(-33.9, 18.4);
        let crs = grid_crs(Some(&origin)).expect("crs");
        assert_eq!(crs.epsg(), Some(32734));
        let utm = resampled_in(&local, Some(&origin), crs).expect("resampled");
        assert_eq!(utm.geometry.cell_m, local.geometry.cell_m);
        let values = |g: &Grid| -> Vec<u64> {
            let mut v: Vec<u64> = g.values.iter().filter(|v| v.is_finite()).map(|v| v.to_bits()).collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        assert_eq!(values(&utm), values(&local));
        assert!(utm.filled_cells().abs_diff(local.filled_cells()) <= local.filled_cells() / 10);
        assert!(same(&resampled_in(&local, None, Crs::Local).expect("same"), &local));
    }
}
