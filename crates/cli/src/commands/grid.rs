//! `wobble grid`: the corrected soundings as a depth grid that GIS tools
//! open in place — GeoTIFF (float32, the CRS in its GeoKeys), or an ESRI
//! ASCII grid when the output ends in `.asc`.

use crate::input::read_survey_head;
use anyhow::{Context, Result, bail};
use clap::Args;
use std::path::PathBuf;
use wobble_calibrate::apply_calibration;
use wobble_motion::ErrorParameters;
use wobble_report::{Grid, GridFrame, default_resolution_m};
use wobble_survey::{CalibrationDocument, Crs, CrsRequest, LocalFrame};

/// Arguments of `wobble grid`.
#[derive(Args, Debug)]
pub struct GridArgs {
    /// Input: an interchange directory, a .wbs survey, or a vendor file.
    pub input: PathBuf,
    /// calibration.json to apply before gridding.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Output: F.tif (GeoTIFF, float32 depth in metres, positive down, nodata −9999) or F.asc
    /// (ESRI ASCII grid).
    #[arg(long)]
    pub out: PathBuf,
    /// Cell size, metres [default: from the sounding spacing].
    #[arg(long)]
    pub resolution: Option<f64>,
    /// Coordinates of the grid: auto (UTM in the zone of the data when the survey is anchored,
    /// else the local frame), local, EPSG:326NN or EPSG:327NN (a grid needs a projected CRS:
    /// EPSG:4326 is refused).
    #[arg(long, default_value = "auto")]
    pub crs: CrsRequest,
    /// Receive head of a vendor file with several (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..))]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

/// `wobble grid`.
pub fn grid(args: GridArgs) -> Result<()> {
    let survey = read_survey_head(&args.input, args.head, &args.installation.patch()?)?;
    let doc = CalibrationDocument::read(&args.calibration)?;
    let params = ErrorParameters::from(doc.parameters);
    let crs = args
        .crs
        .resolve(survey.origin())
        .with_context(|| format!("{}: --crs", args.input.display()))?;
    if crs == Crs::Geographic {
        bail!("a grid needs square cells in metres: choose a projected CRS (auto, EPSG:326NN, EPSG:327NN) or local");
    }
    if let Some(r) = args.resolution {
        if !(r.is_finite() && r > 0.0) {
            bail!("--resolution must be a positive number of metres");
        }
    }
    let frame = survey.origin().copied().unwrap_or_else(|| LocalFrame::new(0.0, 0.0));
    let projector = crs.projector(&frame)?;
    let (soundings, _) = apply_calibration(&survey, &params);
    if soundings.is_empty() {
        bail!("no sounding could be corrected");
    }
    let local: Vec<[f64; 3]> = soundings.iter().map(|s| [s.north_m, s.east_m, s.depth_m]).collect();
    let pings: Vec<u64> = soundings.iter().map(|s| s.ping).collect();
    let cell_m = args.resolution.unwrap_or_else(|| default_resolution_m(&local, &pings));
    let projected = soundings
        .iter()
        .map(|s| projector.project(s.north_m, s.east_m).map(|(n, e)| [n, e, s.depth_m]))
        .collect::<Result<Vec<_>, _>>()?;
    let grid = Grid::covering(&projected, GridFrame::EastNorth, cell_m);
    let ascii = args.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("asc"));
    if ascii {
        grid.write_esri_ascii(&args.out)?;
    } else {
        grid.write_geotiff(&args.out, crs.epsg())?;
    }
    println!(
        "wrote {} ({} × {} cells of {} m, {} with soundings) in {}",
        args.out.display(),
        grid.nx(),
        grid.ny(),
        grid.geometry.cell_m,
        grid.filled_cells(),
        crs.describe()
    );
    Ok(())
}
