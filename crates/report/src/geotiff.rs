//! A [`Grid`] as a GeoTIFF that GIS tools open in place: float32 depth, the
//! GeoTIFF tags (model tie point at the upper-left corner, pixel scale,
//! GeoKeys naming the projected CRS by its EPSG code, pixel-is-area) and
//! GDAL's nodata tag, written with the `tiff` crate.

use crate::{Grid, GridFrame, ReportError};
use std::io::Cursor;
use std::path::Path;
use tiff::encoder::{TiffEncoder, colortype::Gray32Float};
use tiff::tags::Tag;

/// The value of a cell without soundings.
pub const GEOTIFF_NODATA: f32 = -9999.0;

/// GeoKey codes (GeoTIFF 1.1, OGC 19-008r4 §7).
const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const PROJECTED_CRS: u16 = 3072;
/// GTModelTypeGeoKey: projected.
const MODEL_PROJECTED: u16 = 1;
/// GTRasterTypeGeoKey: a pixel is an area (the tie point is its corner).
const RASTER_PIXEL_IS_AREA: u16 = 1;

impl Grid {
    /// The grid as GeoTIFF bytes: x east, y north (an east/north grid in a
    /// projected CRS), rows from north to south. `epsg` names the CRS of
    /// the grid's coordinates (`None`: the survey's local frame, written
    /// without GeoKeys, so that no tool mistakes it for a real CRS).
    pub fn to_geotiff(&self, epsg: Option<u32>) -> Result<Vec<u8>, ReportError> {
        if self.geometry.frame != GridFrame::EastNorth {
            return Err(ReportError::Input(
                "only east/north grids can be written as GeoTIFF".into(),
            ));
        }
        let g = &self.geometry;
        let (width, height) = (
            u32::try_from(g.nx).map_err(|_| ReportError::Input("grid too wide for GeoTIFF".into()))?,
            u32::try_from(g.ny).map_err(|_| ReportError::Input("grid too tall for GeoTIFF".into()))?,
        );
        // Row 0 of the image is the northern edge.
        let mut data = Vec::with_capacity(g.nx * g.ny);
        for j in (0..g.ny).rev() {
            for i in 0..g.nx {
                let v = self.values[j * g.nx + i];
                data.push(if v.is_finite() { v as f32 } else { GEOTIFF_NODATA });
            }
        }
        let image_error = |e: tiff::TiffError| ReportError::Image(format!("GeoTIFF: {e}"));
        let mut bytes = Cursor::new(Vec::new());
        {
            let mut encoder = TiffEncoder::new(&mut bytes).map_err(image_error)?;
            let mut image = encoder.new_image::<Gray32Float>(width, height).map_err(image_error)?;
            let top_m = g.y0_m + g.cell_m * g.ny as f64;
            let tags = image.encoder();
            tags.write_tag(Tag::ModelPixelScaleTag, &[g.cell_m, g.cell_m, 0.0][..])
                .map_err(image_error)?;
            tags.write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, g.x0_m, top_m, 0.0][..])
                .map_err(image_error)?;
            if let Some(code) = epsg {
                let code = u16::try_from(code)
                    .map_err(|_| ReportError::Input(format!("EPSG:{code} does not fit a GeoKey")))?;
                // Header (version 1.1.0, three keys), then (key, location 0 =
                // the value itself, count 1, value).
                let keys: [u16; 16] = [
                    1,
                    1,
                    0,
                    3,
                    GT_MODEL_TYPE,
                    0,
                    1,
                    MODEL_PROJECTED,
                    GT_RASTER_TYPE,
                    0,
                    1,
                    RASTER_PIXEL_IS_AREA,
                    PROJECTED_CRS,
                    0,
                    1,
                    code,
                ];
                tags.write_tag(Tag::GeoKeyDirectoryTag, &keys[..])
                    .map_err(image_error)?;
            }
            tags.write_tag(Tag::GdalNodata, "-9999").map_err(image_error)?;
            image.write_data(&data).map_err(image_error)?;
        }
        Ok(bytes.into_inner())
    }

    /// Writes [`Self::to_geotiff`] to `path` (temporary file, then rename).
    pub fn write_geotiff(&self, path: &Path, epsg: Option<u32>) -> Result<(), ReportError> {
        let bytes = self.to_geotiff(epsg)?;
        crate::write::write_file_atomically(path, &bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::GridGeometry;
    use tiff::decoder::{Decoder, DecodingResult};

    /// The tags read back with the `tiff` decoder: size, pixel scale, the
    /// upper-left tie point, the GeoKeys with the EPSG code, nodata, and the
    /// values from north to south.
    #[test]
    fn the_tags_and_values_read_back() {
        let geometry = GridGeometry {
            frame: GridFrame::EastNorth,
            x0_m: 500_100.0,
            y0_m: 6_000_200.0,
            cell_m: 2.0,
            nx: 3,
            ny: 2,
        };
        let grid = Grid {
            geometry,
            values: vec![10.0, 11.0, f64::NAN, 20.0, 21.0, 22.0],
            counts: vec![1, 1, 0, 1, 1, 1],
        };
        let bytes = grid.to_geotiff(Some(32632)).expect("encodes");
        let mut decoder = Decoder::new(Cursor::new(bytes)).expect("a TIFF");
        assert_eq!(decoder.dimensions().expect("size"), (3, 2));
        let scale = decoder.get_tag_f64_vec(Tag::ModelPixelScaleTag).expect("scale");
        assert_eq!(scale, vec![2.0, 2.0, 0.0]);
        let tie = decoder.get_tag_f64_vec(Tag::ModelTiepointTag).expect("tie point");
        assert_eq!(tie, vec![0.0, 0.0, 0.0, 500_100.0, 6_000_204.0, 0.0]);
        let keys = decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).expect("GeoKeys");
        assert_eq!(&keys[12..16], &[3072, 0, 1, 32632]);
        assert_eq!(decoder.get_tag_ascii_string(Tag::GdalNodata).expect("nodata"), "-9999");
        let DecodingResult::F32(values) = decoder.read_image().expect("pixels") else {
            panic!("not float32");
        };
        // North row (row 1 of the grid) first.
        assert_eq!(values, vec![20.0, 21.0, 22.0, 10.0, 11.0, GEOTIFF_NODATA]);
        let local = grid.to_geotiff(None).expect("encodes");
        let mut decoder = Decoder::new(Cursor::new(local)).expect("a TIFF");
        assert!(decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).is_err());
    }
}
