//! `wobble apply`: corrected soundings from a calibration.

use crate::input::read_survey_head;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use wobble_app::corrected_soundings;
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, Crs, CrsRequest, LocalFrame};

/// Output formats of `wobble apply`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SoundingFormat {
    /// CSV: a `# CRS:` comment, then ping,beam and the two horizontal coordinates of the CRS
    /// (north_m,east_m; latitude_deg,longitude_deg; northing_m,easting_m), then depth_m.
    Csv,
    /// ASCII XYZ after a `# CRS:` comment: x y depth, space separated (GIS order: east or
    /// longitude first).
    Xyz,
    /// LAS 1.4 point cloud (point format 0): x east or longitude, y north or latitude, z the
    /// height above the static waterline (minus the depth: LAS viewers draw z up); the CRS as a
    /// WKT record (none in the local frame).
    Las,
    /// The same point cloud compressed (LAZ, LASzip's point format 0 through the `laz` crate):
    /// QGIS, CloudCompare, PDAL and LAStools read it.
    Laz,
}

/// Arguments of `wobble apply`.
#[derive(Args, Debug)]
pub struct ApplyArgs {
    /// Input: an interchange directory, a .wbs survey, or a Kongsberg .all/.kmall or GSF file.
    pub input: PathBuf,
    /// calibration.json to apply.
    #[arg(long)]
    pub calibration: PathBuf,
    /// Output file of corrected soundings.
    #[arg(long)]
    pub out: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SoundingFormat::Csv)]
    pub format: SoundingFormat,
    /// Coordinates: auto (UTM in the zone of the data when the survey is anchored to the earth —
    /// vendor files, interchange directories with origin.json — else the local frame), local,
    /// EPSG:4326 (WGS 84 latitude, longitude), EPSG:326NN / EPSG:327NN (UTM zone NN north / south).
    #[arg(long, default_value = "auto")]
    pub crs: CrsRequest,
    /// Receive head of a vendor file with several (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..))]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
}

/// `wobble apply`.
pub fn apply(args: ApplyArgs) -> Result<()> {
    let survey = read_survey_head(&args.input, args.head, &args.installation.patch()?)?;
    let doc = CalibrationDocument::read(&args.calibration)?;
    let params = ErrorParameters::from(doc.parameters);
    let crs = args
        .crs
        .resolve(survey.origin())
        .with_context(|| format!("{}: --crs", args.input.display()))?;
    // The local frame itself when the survey has no anchor (only
    // `Crs::Local` resolves then, and it ignores the frame).
    let frame = survey.origin().copied().unwrap_or_else(|| LocalFrame::new(0.0, 0.0));
    let projector = crs.projector(&frame)?;
    let corrected = corrected_soundings(&survey, &params)?;
    let soundings = &corrected.soundings;
    let decimals = if crs == Crs::Geographic { 9 } else { 4 };
    let [first, second] = crs.columns();
    if let SoundingFormat::Las | SoundingFormat::Laz = args.format {
        let compressed = matches!(args.format, SoundingFormat::Laz);
        write_las(&args.out, soundings, &projector, compressed)
            .with_context(|| format!("writing {}", args.out.display()))?;
        println!(
            "wrote {} corrected soundings to {} ({}) in {}",
            soundings.len(),
            args.out.display(),
            if compressed { "LAZ, LAS 1.4" } else { "LAS 1.4" },
            crs.describe()
        );
        return Ok(());
    }
    write_streamed(&args.out, |out| {
        writeln!(
            out,
            "# CRS: {}; depth: metres below the static waterline, positive down",
            crs.describe()
        )?;
        if matches!(args.format, SoundingFormat::Csv) {
            writeln!(out, "ping,beam,{first},{second},depth_m")?;
        }
        for s in soundings {
            let (a, b) = projector.project(s.north_m, s.east_m).map_err(std::io::Error::other)?;
            match args.format {
                SoundingFormat::Csv => writeln!(
                    out,
                    "{},{},{a:.decimals$},{b:.decimals$},{:.4}",
                    s.ping, s.beam, s.depth_m
                )?,
                // GIS order: x (east, longitude) first.
                SoundingFormat::Xyz => writeln!(out, "{b:.decimals$} {a:.decimals$} {:.4}", s.depth_m)?,
                SoundingFormat::Las | SoundingFormat::Laz => unreachable!("written above"),
            }
        }
        Ok(())
    })
    .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} corrected soundings to {} in {}",
        soundings.len(),
        args.out.display(),
        crs.describe()
    );
    if let Some(w) = corrected.skipped_warning() {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// The soundings as a LAS 1.4 point cloud at `path` (through a temporary
/// file, as [`write_streamed`]): point format 0, x east (or longitude), y
/// north (or latitude), z height (−depth), scaled to 0.1 mm (1e-9°
/// geographic) about the first point, the CRS as WKT; LASzip-compressed
/// when `compressed`.
fn write_las(
    path: &Path,
    soundings: &[wobble_calibrate::CorrectedSounding],
    projector: &wobble_survey::Projector,
    compressed: bool,
) -> std::io::Result<()> {
    let temporary = temporary_beside(path);
    let result =
        write_las_to(&temporary, soundings, projector, compressed).and_then(|()| std::fs::rename(&temporary, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

fn write_las_to(
    path: &Path,
    soundings: &[wobble_calibrate::CorrectedSounding],
    projector: &wobble_survey::Projector,
    compressed: bool,
) -> std::io::Result<()> {
    let las_error = |e: las::Error| std::io::Error::other(e.to_string());
    let crs = projector.crs();
    let first = soundings
        .first()
        .map_or(Ok((0.0, 0.0)), |s| projector.project(s.north_m, s.east_m));
    let (first_y, first_x) = first.map_err(std::io::Error::other)?;
    let horizontal = if crs == Crs::Geographic { 1e-9 } else { 1e-4 };
    let transform = |scale: f64, at: f64| las::Transform {
        scale,
        offset: (at / 1000.0).round() * 1000.0,
    };
    let mut builder = las::Builder::from((1, 4));
    // Format 0 (no GPS time, which a corrected sounding does not carry),
    // with the CRS as WKT (global encoding bit 4).
    builder.point_format = las::point::Format::new(0).map_err(las_error)?;
    builder.point_format.is_compressed = compressed;
    builder.has_wkt_crs = true;
    builder.generating_software = format!("wobble {}", env!("CARGO_PKG_VERSION"));
    builder.transforms = las::Vector {
        x: transform(horizontal, first_x),
        y: transform(horizontal, first_y),
        z: las::Transform {
            scale: 1e-4,
            offset: 0.0,
        },
    };
    let mut header = builder.into_header().map_err(las_error)?;
    if let Some(wkt) = crs.wkt() {
        header.set_wkt_crs(wkt.into_bytes()).map_err(las_error)?;
    }
    let out = BufWriter::new(std::fs::File::create(path)?);
    let mut writer = las::Writer::new(out, header).map_err(las_error)?;
    for s in soundings {
        let (y, x) = projector.project(s.north_m, s.east_m).map_err(std::io::Error::other)?;
        writer
            .write_point(las::Point {
                x,
                y,
                z: -s.depth_m,
                ..Default::default()
            })
            .map_err(las_error)?;
    }
    writer.close().map_err(las_error)?;
    let file = writer
        .into_inner()
        .map_err(las_error)?
        .into_inner()
        .map_err(|e| e.into_error())?;
    file.sync_all()
}

/// A temporary name beside `path` (hidden, with the process id).
fn temporary_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.partial-{}", std::process::id()))
}

/// Writes `path` through a buffered temporary file beside it, renamed into
/// place when `write` succeeds (nothing half-written is left otherwise):
/// a long line's text is streamed, never held whole.
fn write_streamed(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let temporary = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    let result = (|| {
        let mut out = BufWriter::new(std::fs::File::create(&temporary)?);
        write(&mut out)?;
        let file = out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result
}
