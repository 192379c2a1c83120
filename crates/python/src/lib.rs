//! # wobble-python
//!
//! Python bindings of wobble: the extension module `wobble._wobble`,
//! re-exported by the Python package `wobble` (`python/wobble/`), built
//! with maturin (`maturin build --release -m crates/python/Cargo.toml`).
//! `docs/python.md` is the user's guide.
//!
//! - `read_survey(path) -> Survey`: an interchange directory, a `.wbs`
//!   survey, or a Kongsberg `.all` / `.kmall` or GSF file (as the CLI reads
//!   them), and `read_surveys(path) -> list[Survey]`: every receive head;
//! - `simulate(outdir, **options) -> str`: `wobble simulate`, and
//!   `simulate_site(outdir, **options) -> list[str]`: `wobble
//!   simulate-site`;
//! - `calibrate(survey_or_path, **options) -> dict`: `wobble calibrate`,
//!   returning the `calibration.json` document, and
//!   `calibrate_site(surveys, **options) -> dict`: `wobble calibrate L1
//!   L2 … --joint` (the application layer's joint flow, the CLI's
//!   document);
//! - `installation_values(survey_or_path, calibration) -> dict`: the
//!   values to enter that `wobble calibrate` prints;
//! - `apply(survey_or_path, calibration) -> dict` of NumPy arrays (`ping`,
//!   `beam`, `north_m`, `east_m`, `depth_m`): `wobble apply`;
//! - `WobbleError` (a `ValueError`) carries the CLI's error text.
//!
//! The Rust work runs with the interpreter detached (the GIL released), so
//! Python threads, Dask's threaded workers included, run calibrations in
//! parallel. Functions and `Survey` objects pickle, so Dask and
//! `multiprocessing` can ship them to other processes.
//!
//! The keyword options are those of the application layer's option structs
//! (`wobble-app`, shared with the CLI), each keyword a field of the same
//! name with the struct's default (`options.rs`), so the module and the
//! CLI have the same options, built alike.
//!
//! May depend on: `wobble-app` and every wobble library crate (like the
//! CLI, it is a face of the workspace and holds no algorithms), `pyo3`,
//! `numpy`, `anyhow`, `serde_json`.

mod engine;
mod options;

use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use std::ffi::CString;
use std::path::PathBuf;
use std::sync::Arc;
use wobble_calibrate::{Parameter, ParameterSet};
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, ParameterValues};

pyo3::create_exception!(
    wobble,
    WobbleError,
    PyValueError,
    "An error reported by wobble; the message is the CLI's (`error: ...` without the prefix)."
);

/// An `anyhow` chain as a `WobbleError`, worded as the CLI prints it.
fn wobble_err(e: anyhow::Error) -> PyErr {
    WobbleError::new_err(format!("{e:#}"))
}

/// Issues a Python `UserWarning` (the CLI prints these to stderr).
fn warn(py: Python<'_>, message: &str) -> PyResult<()> {
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    PyErr::warn(py, &py.get_type::<PyUserWarning>(), &text, 1)
}

/// A survey line in memory: installation, attitude, navigation, pings.
///
/// Made by `wobble.read_survey(path)` or `wobble.Survey(path)`. Immutable;
/// pickles (as the `.wbs` encoding), so it can be sent to Dask workers,
/// though sending a path to shared storage is cheaper.
#[pyclass(frozen, module = "wobble", name = "Survey")]
pub struct PySurvey {
    inner: Arc<wobble_survey::Survey>,
    source: Option<String>,
    warnings: Vec<String>,
}

impl PySurvey {
    /// A line the application layer read, its name as the source; its
    /// warnings are issued as `UserWarning`s.
    fn from_read(py: Python<'_>, read: wobble_app::ReadLine) -> PyResult<Self> {
        for w in &read.warnings {
            warn(py, w)?;
        }
        Ok(Self {
            inner: Arc::new(read.survey),
            source: Some(read.name),
            warnings: read.warnings,
        })
    }

    fn read(py: Python<'_>, path: PathBuf, head: u8, installation: Option<PathBuf>) -> PyResult<Self> {
        if head == 0 {
            return Err(wobble_err(anyhow::anyhow!("`head` counts from 1")));
        }
        let (survey, warnings) = py
            .detach(|| engine::read_survey_head(&path, head, installation.as_deref()))
            .map_err(wobble_err)?;
        for w in &warnings {
            warn(py, w)?;
        }
        Ok(Self {
            inner: Arc::new(survey),
            source: Some(path.display().to_string()),
            warnings,
        })
    }
}

#[pymethods]
impl PySurvey {
    /// Reads a survey: `Survey(path, head=1, installation=None)` is
    /// `read_survey(path, head=1, installation=None)`.
    #[new]
    #[pyo3(signature = (path, *, head=1, installation=None))]
    fn new(py: Python<'_>, path: PathBuf, head: u8, installation: Option<PathBuf>) -> PyResult<Self> {
        Self::read(py, path, head, installation)
    }

    /// Number of pings.
    #[getter]
    fn pings(&self) -> usize {
        self.inner.pings().len()
    }

    /// Number of soundings (beams of all pings).
    #[getter]
    fn soundings(&self) -> usize {
        self.inner.beam_count()
    }

    /// `(first transmit, last receive)` time of any beam, seconds since
    /// 1970-01-01 UTC, or `None` without beams.
    #[getter]
    fn time_span(&self) -> Option<(f64, f64)> {
        engine::time_span(&self.inner)
    }

    /// Seconds from the first transmit to the last receive (0 without beams).
    #[getter]
    fn duration_s(&self) -> f64 {
        engine::time_span(&self.inner).map_or(0.0, |(a, b)| b - a)
    }

    /// First and last ping numbers, or `None` without pings.
    #[getter]
    fn ping_numbers(&self) -> Option<(u64, u64)> {
        let p = self.inner.pings();
        Some((p.first()?.ping, p.last()?.ping))
    }

    /// Whether the survey has a sound-speed profile (rays are traced).
    #[getter]
    fn has_svp(&self) -> bool {
        self.inner.svp().is_some()
    }

    /// The path it was read from (`None` if unknown).
    #[getter]
    fn source(&self) -> Option<String> {
        self.source.clone()
    }

    /// The reader's warnings (vendor files), also issued as `UserWarning`s.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    fn __repr__(&self) -> String {
        let source = self
            .source
            .as_deref()
            .map(|s| format!(" from {s:?}"))
            .unwrap_or_default();
        format!(
            "<wobble.Survey{source}: {} pings, {} soundings, {:.1} s>",
            self.pings(),
            self.soundings(),
            self.duration_s()
        )
    }

    /// Pickle support: the survey's `.wbs` bytes, its source and warnings.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let inner = Arc::clone(&me.inner);
        let bytes = py.detach(|| engine::encode_survey(&inner)).map_err(wobble_err)?;
        let rebuild = py.get_type::<PySurvey>().getattr("_from_pickle")?;
        let args = (PyBytes::new(py, &bytes), me.source.clone(), me.warnings.clone());
        PyTuple::new(py, [rebuild, args.into_pyobject(py)?.into_any()])
    }

    /// Rebuilds a pickled survey (see `__reduce__`).
    #[classmethod]
    fn _from_pickle(
        _cls: &Bound<'_, pyo3::types::PyType>,
        py: Python<'_>,
        bytes: Vec<u8>,
        source: Option<String>,
        warnings: Vec<String>,
    ) -> PyResult<Self> {
        let survey = py.detach(|| engine::decode_survey(&bytes)).map_err(wobble_err)?;
        Ok(Self {
            inner: Arc::new(survey),
            source,
            warnings,
        })
    }
}

/// A `Survey` argument or a path to read (the functions take either).
fn survey_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<(Arc<wobble_survey::Survey>, String)> {
    if let Ok(s) = obj.cast::<PySurvey>() {
        let s = s.get();
        return Ok((
            Arc::clone(&s.inner),
            s.source.clone().unwrap_or_else(|| "survey".into()),
        ));
    }
    let Ok(path) = obj.extract::<PathBuf>() else {
        let kind = obj.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "expected a wobble.Survey or a path (str or os.PathLike), got {kind}"
        )));
    };
    let s = PySurvey::read(py, path, 1, None)?;
    let label = s.source.clone().unwrap_or_default();
    Ok((s.inner, label))
}

/// Reads a survey line: an interchange directory, a binary `.wbs` survey, or
/// a Kongsberg `.all` / `.kmall` or GSF file (RX head `head`, 1 by default,
/// of a system with several). `installation`: an `installation.json` whose
/// keys (every one but `format` optional) override or complete the file's
/// installation, as the CLI's `--installation` (an XTF file gives no
/// waterline and is refused without one). Vendor conversion warnings are
/// issued as `UserWarning`s and kept in `Survey.warnings`. Raises
/// `WobbleError` with the CLI's message.
#[pyfunction]
#[pyo3(signature = (path, *, head=1, installation=None))]
fn read_survey(py: Python<'_>, path: PathBuf, head: u8, installation: Option<PathBuf>) -> PyResult<PySurvey> {
    PySurvey::read(py, path, head, installation)
}

/// Reads the receive heads `head` of an input: `"all"` (the default) for
/// every head of a vendor file, one `Survey` each, or a head number, as the
/// CLI's `--head`. Each `Survey.source` is the line's name in the CLI's
/// outputs (`PATH (head N)`), so `calibrate_site(read_surveys(path))`
/// names the lines as `wobble calibrate PATH --head all --joint` does.
/// `installation` as `read_survey`'s. Interchange directories and `.wbs`
/// surveys have one head.
#[pyfunction]
#[pyo3(signature = (path, **options))]
fn read_surveys(py: Python<'_>, path: PathBuf, options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<PySurvey>> {
    let kw = options::Kwargs::new(py, "read_surveys", options)?;
    let heads = options::heads(&kw, wobble_app::Heads::All)?;
    let installation = options::installation(&kw)?;
    kw.finish()?;
    let reads = py
        .detach(|| engine::read_heads(&path, heads, &installation, &mut None))
        .map_err(wobble_err)?;
    reads.into_iter().map(|r| PySurvey::from_read(py, r)).collect()
}

/// Simulates a survey line with known wobble errors into the interchange
/// directory `outdir` (with `truth.json`), as `wobble simulate` does, and
/// returns `outdir` as a string. The keywords are the CLI's options with
/// `_` for `-`, their defaults the CLI's: `seed=1`, `pings=400`, the
/// injected errors `latency_ms=10.0` (attitude late by this much),
/// `roll_scale=1.02`, `yaw_deg=2.0`, `lever_dx=0.5`, `lever_dy=0.5` (m)
/// and the patch test's `boresight_roll_deg`, `boresight_pitch_deg`,
/// `boresight_heading_deg`, `sss_error_m_per_s` (0); `beams` and `depth_m`
/// (None: the sonar's), `sonar` ("em2040" or "em1002"), `svp`,
/// `noise_fraction=0.0003`; the seabed `slope_deg`, `roughness_m`,
/// `sand_waves` (amplitude m, wavelength m[, crest direction ° from
/// north]), `bank` (height m, width m[, crest direction °]),
/// `seabed_seed`; the line `heading_deg=30.0`, `speed_ms=4.0`,
/// `motion_scale=1.0`, `line_centre` (north m, east m), `origin` (latitude,
/// longitude), `max_steer_deg=90.0`; `installation_from` (an input whose
/// installation is taken, RX head `head=1`) and `installation` (an
/// installation.json over it). Reader warnings are `UserWarning`s.
#[pyfunction]
#[pyo3(signature = (outdir, **options))]
fn simulate(py: Python<'_>, outdir: PathBuf, options: Option<&Bound<'_, PyDict>>) -> PyResult<String> {
    let kw = options::Kwargs::new(py, "simulate", options)?;
    let options = options::line_options(&kw)?;
    kw.finish()?;
    let warnings = py.detach(|| engine::simulate(&outdir, &options)).map_err(wobble_err)?;
    for w in &warnings {
        warn(py, w)?;
    }
    Ok(outdir.display().to_string())
}

/// Simulates a calibration site, as `wobble simulate-site OUTDIR` does:
/// `lines=2` lines through one centre over one seabed (`pattern`
/// "reciprocal", "cross" or "star"), `turn_s=60.0` seconds apart, each an
/// interchange directory `OUTDIR/lineK` with its own truth.json, and the
/// site's truth.json in OUTDIR. The other keywords are those of
/// `simulate`: `seed` is the site's, `heading_deg` the first line's,
/// `line_centre` the point every line passes at its middle ping. Returns
/// the line directories, ready for `calibrate_site`.
#[pyfunction]
#[pyo3(signature = (outdir, **options))]
fn simulate_site(py: Python<'_>, outdir: PathBuf, options: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let kw = options::Kwargs::new(py, "simulate_site", options)?;
    let options = options::site_simulation_options(&kw)?;
    kw.finish()?;
    let (dirs, warnings) = py
        .detach(|| engine::simulate_site(&outdir, &options))
        .map_err(wobble_err)?;
    for w in &warnings {
        warn(py, w)?;
    }
    Ok(dirs.iter().map(|d| d.display().to_string()).collect())
}

/// Estimates the wobble parameters of one line, as `wobble calibrate LINE`
/// does, and returns the `calibration.json` document as a dict
/// (`parameters`, `uncertainty_1sigma`, `rms_before_m`, `rms_after_m`,
/// `soundings_used`, `evaluations`, `solved`, `correlation`, `warnings`,
/// `method`, `motion`). `survey_or_path` is a `Survey` or a path to read
/// (receive head `head=1` of a vendor file, `installation` an
/// installation.json over the file's, as `--head` and `--installation`).
/// Keywords, as the CLI's options: `method` "de" (default), "ga" or "none";
/// `seed=1`; `solve` a comma-separated subset of
/// latency,roll_scale,yaw_misalignment,lever_arm_x,lever_arm_y (default:
/// all five); `surface` "plane" (default) or "quadric"; the selection
/// `pings` (an `(A, B)` range of ping positions), `symmetric`, `flat_area`,
/// `max_across_m` (|across-track| at most, m), `beam_angles` (`(MIN, MAX)`
/// |steering|, degrees); `split_half=True` estimates only the parameters
/// whose halves of the line agree, as `--split-half` (its checks are in
/// the result's `split_half`); `out_installation` a path: the corrected
/// installation.json written there and the calibration of what it cannot
/// hold beside it as `NAME.remaining.json`, as `--out-installation`;
/// `selection_report` a path (with `flat_area=True`): the flat-area
/// selection's cells written there as JSON, as `--selection-report`. Same
/// inputs and seed, same result as the CLI, bit for bit. Runs without the
/// GIL.
#[pyfunction]
#[pyo3(signature = (survey_or_path, **options))]
fn calibrate<'py>(
    py: Python<'py>,
    survey_or_path: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = options::Kwargs::new(py, "calibrate", options)?;
    let options = options::calibrate_options(&kw, false)?;
    let io = options::calibrate_io(&kw, &options)?;
    kw.finish()?;
    let mut lines = lines_arg(py, std::slice::from_ref(survey_or_path), &io)?;
    if lines.len() > 1 {
        return Err(WobbleError::new_err(format!(
            "{} has {} receive heads: calibrate them together with calibrate_site (they share the motion \
             sensor), or choose one with head=",
            lines[0].0,
            lines.len()
        )));
    }
    let (label, survey) = lines.pop().ok_or_else(|| wobble_err(anyhow::anyhow!("no line read")))?;
    let json = py
        .detach(|| engine::calibrate(&survey, &label, &options, &io.outputs))
        .map_err(wobble_err)?;
    py.import("json")?.call_method1("loads", (json,))
}

/// The lines of `items` (`Survey`s, used as they are, or paths, read with
/// the receive heads and installation of `io`, every vendor file in the
/// local frame of the first): (name, survey) each, the name a `Survey`'s
/// source or the CLI's name of the line read.
fn lines_arg(
    py: Python<'_>,
    items: &[Bound<'_, PyAny>],
    io: &options::CalibrateIo,
) -> PyResult<Vec<(String, Arc<wobble_survey::Survey>)>> {
    let mut lines = Vec::with_capacity(items.len());
    let mut origin_deg = None;
    for item in items {
        if let Ok(s) = item.cast::<PySurvey>() {
            let s = s.get();
            let name = s.source.clone().unwrap_or_else(|| "survey".into());
            lines.push((name, Arc::clone(&s.inner)));
            continue;
        }
        let Ok(path) = item.extract::<PathBuf>() else {
            let kind = item.get_type().name()?;
            return Err(PyTypeError::new_err(format!(
                "expected a wobble.Survey or a path (str or os.PathLike), got {kind}"
            )));
        };
        let reads = py
            .detach(|| engine::read_heads(&path, io.heads, &io.installation, &mut origin_deg))
            .map_err(wobble_err)?;
        for r in reads {
            let s = PySurvey::from_read(py, r)?;
            lines.push((s.source.unwrap_or_default(), s.inner));
        }
    }
    Ok(lines)
}

/// Calibrates the lines of a calibration site jointly, as `wobble calibrate
/// L1 L2 … --joint` does: `surveys` is a list of `wobble.Survey`s or paths
/// (read with `head` and `installation` as `--head` and `--installation`:
/// `head="all"` makes each receive head of a vendor file a line; every
/// vendor file in the local frame of the first). With several lines they
/// share one seabed surface (`surface="seabed"`, the default; lines that do
/// not overlap fall back to a plane per line for the wobble errors, with a
/// `UserWarning` saying so) and `solve` defaults to all nine, leaving out
/// what the lines cannot determine; `surface="plane"` (or "quadric") is
/// the joint-planes mode: one parameter vector, a plane per line, the five
/// wobble errors. Keywords otherwise as `calibrate`'s (`method`, `seed`,
/// the selection, `out_installation`, `selection_report` of the first
/// line), and `cell_m`, `smoothing_m` as `--cell-m` and `--smoothing-m`
/// (default: chosen from the data). Returns the calibration.json document
/// the CLI writes: with the shared surface `seabed_surface`,
/// `observability` and `planes_estimate`; always `lines`, `per_line` (each
/// line calibrated alone) and `inconsistent`. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (surveys, **options))]
fn calibrate_site<'py>(
    py: Python<'py>,
    surveys: Vec<Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = options::Kwargs::new(py, "calibrate_site", options)?;
    let options = options::calibrate_options(&kw, true)?;
    let io = options::calibrate_io(&kw, &options)?;
    kw.finish()?;
    let lines = lines_arg(py, &surveys, &io)?;
    let (json, note) = py
        .detach(|| {
            let owned = lines.iter().map(|(name, s)| (name.clone(), (**s).clone())).collect();
            engine::calibrate_site(owned, &options, &io.outputs)
        })
        .map_err(wobble_err)?;
    if let Some(note) = note {
        warn(py, &note)?;
    }
    py.import("json")?.call_method1("loads", (json,))
}

/// The parameters of a calibration: a dict as `calibrate` returns (or
/// `json.load` of a calibration.json gives), or a path to calibration.json.
fn calibration_arg(obj: &Bound<'_, PyAny>) -> PyResult<ErrorParameters> {
    if let Ok(dict) = obj.cast::<PyDict>() {
        if let Some(format) = dict.get_item("format")? {
            let format: String = format.extract()?;
            if format != "wobble-calibration/1" {
                return Err(WobbleError::new_err(format!(
                    "calibration: unknown format `{format}` (expected `wobble-calibration/1`)"
                )));
            }
        }
        let Some(params) = dict.get_item("parameters")? else {
            return Err(WobbleError::new_err(
                "calibration: missing field `parameters` (expected a calibration.json document as wobble.calibrate returns)",
            ));
        };
        let params = params.cast::<PyDict>()?;
        let field = |key: &str| -> PyResult<f64> {
            match params.get_item(key)? {
                Some(v) => v.extract::<f64>(),
                None => Err(WobbleError::new_err(format!(
                    "calibration: `parameters` has no field `{key}`"
                ))),
            }
        };
        let optional = |key: &str| -> PyResult<Option<f64>> {
            match params.get_item(key)? {
                Some(v) if !v.is_none() => Ok(Some(v.extract::<f64>()?)),
                _ => Ok(None),
            }
        };
        let values = ParameterValues {
            boresight_roll_deg: optional("boresight_roll_deg")?,
            boresight_pitch_deg: optional("boresight_pitch_deg")?,
            boresight_heading_deg: optional("boresight_heading_deg")?,
            surface_sound_speed_error_m_per_s: optional("surface_sound_speed_error_m_per_s")?,
            latency_s: field("latency_s")?,
            roll_scale: field("roll_scale")?,
            yaw_misalignment_deg: field("yaw_misalignment_deg")?,
            lever_arm_error_x_m: field("lever_arm_error_x_m")?,
            lever_arm_error_y_m: field("lever_arm_error_y_m")?,
        };
        return Ok(values.into());
    }
    let Ok(path) = obj.extract::<PathBuf>() else {
        let kind = obj.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "expected a calibration dict or a path to calibration.json, got {kind}"
        )));
    };
    let doc = CalibrationDocument::read(&path).map_err(|e| wobble_err(e.into()))?;
    Ok(doc.parameters.into())
}

/// The parameters solved by a calibration: its `solved` list of file keys
/// (a dict as `calibrate` returns, or a path to calibration.json).
fn solved_arg(obj: &Bound<'_, PyAny>) -> PyResult<ParameterSet> {
    let keys: Vec<String> = if let Ok(dict) = obj.cast::<PyDict>() {
        match dict.get_item("solved")? {
            Some(v) => v.extract()?,
            None => Vec::new(),
        }
    } else {
        let path: PathBuf = obj.extract()?;
        let doc = CalibrationDocument::read(&path).map_err(|e| wobble_err(e.into()))?;
        match doc.extra.get("solved") {
            Some(v) => serde_json::from_value(v.clone()).map_err(|e| wobble_err(e.into()))?,
            None => Vec::new(),
        }
    };
    if keys.is_empty() {
        return Err(WobbleError::new_err(
            "calibration: no `solved` parameters (expected a calibration.json document as wobble.calibrate returns)",
        ));
    }
    keys.iter().try_fold(ParameterSet::none(), |set, key| {
        Parameter::ALL
            .into_iter()
            .find(|p| p.file_key() == key)
            .map(|p| set.with(p))
            .ok_or_else(|| WobbleError::new_err(format!("calibration: unknown parameter `{key}` in `solved`")))
    })
}

/// The installation values a calibration implies, as `wobble calibrate`
/// prints them under "values to enter": a dict with `lever_arm_tx_m`,
/// `lever_arm_rx_m` (`{"recorded": [x, y, z], "corrected": [x, y, z]}`,
/// vessel frame, m; `None` unless a lever-arm error was solved),
/// `mount_tx_deg`, `mount_rx_deg` (roll, pitch, heading likewise; `None`
/// unless a boresight angle was solved), `latency_s`, `roll_scale`,
/// `yaw_misalignment_deg`, `surface_sound_speed_error_m_per_s` (`None`
/// unless solved), and `remaining`: the calibration of what an
/// installation cannot hold, the document `out_installation` writes
/// beside it. `survey_or_path` is the line as recorded (for a site, the
/// first line); `calibration` a dict as `calibrate` or `calibrate_site`
/// returns, or a path to calibration.json.
#[pyfunction]
fn installation_values<'py>(
    py: Python<'py>,
    survey_or_path: &Bound<'py, PyAny>,
    calibration: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let params = calibration_arg(calibration)?;
    let solved = solved_arg(calibration)?;
    let (survey, _) = survey_arg(py, survey_or_path)?;
    let values = wobble_app::InstallationValues::of(&params, solved, survey.installation());
    let json = values.to_json().to_string();
    py.import("json")?.call_method1("loads", (json,))
}

/// Applies a calibration, as `wobble apply` does: every sounding of
/// `survey_or_path` georeferenced with the errors corrected. `calibration`
/// is a dict as `calibrate` returns (or a path to calibration.json).
/// Returns a dict of NumPy arrays of equal length: `ping` (uint64), `beam`
/// (uint32), `north_m`, `east_m`, `depth_m` (float64; depth below the static
/// waterline). Soundings that cannot be corrected are left out, with a
/// `UserWarning`; none at all raises `WobbleError`. Runs without the GIL.
#[pyfunction]
fn apply<'py>(
    py: Python<'py>,
    survey_or_path: &Bound<'py, PyAny>,
    calibration: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = calibration_arg(calibration)?;
    // A clean ModuleNotFoundError, rather than rust-numpy's panic, without NumPy.
    py.import("numpy")?;
    let (survey, _) = survey_arg(py, survey_or_path)?;
    let c = py.detach(|| engine::apply(&survey, &params)).map_err(wobble_err)?;
    if c.skipped > 0 {
        warn(py, &engine::skipped_warning(c.skipped))?;
    }
    let out = PyDict::new(py);
    out.set_item("ping", PyArray1::from_vec(py, c.ping))?;
    out.set_item("beam", PyArray1::from_vec(py, c.beam))?;
    out.set_item("north_m", PyArray1::from_vec(py, c.north_m))?;
    out.set_item("east_m", PyArray1::from_vec(py, c.east_m))?;
    out.set_item("depth_m", PyArray1::from_vec(py, c.depth_m))?;
    Ok(out)
}

/// wobble: calibrate multibeam sonar wobble errors (roll scale, latency, yaw
/// misalignment, X/Y lever arms) from the flatness of the seabed.
#[pymodule(name = "_wobble")]
mod wobble_module {
    #[pymodule_export]
    use super::{
        PySurvey, WobbleError, apply, calibrate, calibrate_site, installation_values, read_survey, read_surveys,
        simulate, simulate_site,
    };

    #[pymodule_export]
    #[allow(non_upper_case_globals, reason = "Python's name for a package version")]
    const __version__: &str = env!("CARGO_PKG_VERSION");
}
