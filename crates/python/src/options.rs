//! Python's keyword arguments mapped onto the application layer's option
//! structs: every option of `wobble_app::LineOptions`,
//! `SiteSimulationOptions` and `CalibrateOptions` is a keyword of the same
//! name, its default the struct's, so the module has the CLI's options by
//! construction.

use crate::engine::Outputs;
use crate::{WobbleError, wobble_err};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use wobble_app::{CalibrateOptions, Heads, LineOptions, SiteSimulationOptions, parse};
use wobble_survey::InstallationPatch;

/// The keyword arguments of one call, taken one by one; any left over is
/// refused as Python refuses an unknown keyword.
pub(crate) struct Kwargs<'py> {
    function: &'static str,
    left: Bound<'py, PyDict>,
}

impl<'py> Kwargs<'py> {
    /// The keywords of a call of `function` (copied: the caller's dict is
    /// not emptied).
    pub(crate) fn new(py: Python<'py>, function: &'static str, kwargs: Option<&Bound<'py, PyDict>>) -> PyResult<Self> {
        let left = match kwargs {
            Some(k) => k.copy()?,
            None => PyDict::new(py),
        };
        Ok(Self { function, left })
    }

    /// The value of keyword `key`, if given, converted as a typed
    /// argument is (a wrong type is a `TypeError` naming the argument).
    pub(crate) fn take<T: FromPyObjectOwned<'py>>(&self, key: &str) -> PyResult<Option<T>> {
        let Some(value) = self.left.get_item(key)? else {
            return Ok(None);
        };
        self.left.del_item(key)?;
        match value.extract::<T>() {
            Ok(v) => Ok(Some(v)),
            Err(e) => {
                let e: PyErr = e.into();
                let py = self.left.py();
                Err(PyTypeError::new_err(format!("argument '{key}': {}", e.value(py))))
            }
        }
    }

    /// Sets `target` to keyword `key`'s value when given.
    pub(crate) fn set<T: FromPyObjectOwned<'py>>(&self, key: &str, target: &mut T) -> PyResult<()> {
        if let Some(v) = self.take(key)? {
            *target = v;
        }
        Ok(())
    }

    /// Refuses the keywords nobody took.
    pub(crate) fn finish(self) -> PyResult<()> {
        match self.left.keys().iter().next() {
            None => Ok(()),
            Some(key) => Err(PyTypeError::new_err(format!(
                "{}() got an unexpected keyword argument '{key}'",
                self.function
            ))),
        }
    }
}

/// `simulate`'s (and `simulate_site`'s line) keywords onto [`LineOptions`].
pub(crate) fn line_options(kw: &Kwargs<'_>) -> PyResult<LineOptions> {
    let mut o = LineOptions::default();
    kw.set("seed", &mut o.seed)?;
    kw.set("pings", &mut o.pings)?;
    kw.set("latency_ms", &mut o.latency_ms)?;
    kw.set("roll_scale", &mut o.roll_scale)?;
    kw.set("yaw_deg", &mut o.yaw_deg)?;
    kw.set("lever_dx", &mut o.lever_dx)?;
    kw.set("lever_dy", &mut o.lever_dy)?;
    kw.set("origin", &mut o.origin)?;
    kw.set("boresight_roll_deg", &mut o.boresight_roll_deg)?;
    kw.set("boresight_pitch_deg", &mut o.boresight_pitch_deg)?;
    kw.set("boresight_heading_deg", &mut o.boresight_heading_deg)?;
    kw.set("sss_error_m_per_s", &mut o.sss_error_m_per_s)?;
    kw.set("beams", &mut o.beams)?;
    kw.set("depth_m", &mut o.depth_m)?;
    kw.set("slope_deg", &mut o.slope_deg)?;
    kw.set("roughness_m", &mut o.roughness_m)?;
    if let Some(Some(v)) = kw.take::<Option<Vec<f64>>>("sand_waves")? {
        o.sand_waves = Some(parse::sand_waves(&v).map_err(app_err)?);
    }
    if let Some(Some(v)) = kw.take::<Option<Vec<f64>>>("bank")? {
        o.bank = Some(parse::bank(&v).map_err(app_err)?);
    }
    kw.set("seabed_seed", &mut o.seabed_seed)?;
    kw.set("line_centre", &mut o.line_centre)?;
    if let Some(name) = kw.take::<String>("sonar")? {
        o.sonar = parse::sonar(&name).map_err(app_err)?;
    }
    kw.set("svp", &mut o.svp)?;
    kw.set("noise_fraction", &mut o.noise_fraction)?;
    kw.set("heading_deg", &mut o.heading_deg)?;
    kw.set("speed_ms", &mut o.speed_ms)?;
    kw.set("motion_scale", &mut o.motion_scale)?;
    kw.set("max_steer_deg", &mut o.max_steer_deg)?;
    kw.set("installation_from", &mut o.installation_from)?;
    kw.set("head", &mut o.head)?;
    if o.head == 0 {
        return Err(wobble_err(anyhow::anyhow!("`head` counts from 1")));
    }
    o.installation = installation(kw)?;
    Ok(o)
}

/// `simulate_site`'s keywords onto [`SiteSimulationOptions`].
pub(crate) fn site_simulation_options(kw: &Kwargs<'_>) -> PyResult<SiteSimulationOptions> {
    let mut o = SiteSimulationOptions::default();
    if let Some(name) = kw.take::<String>("pattern")? {
        o.pattern = parse::pattern(&name).map_err(app_err)?;
    }
    kw.set("lines", &mut o.lines)?;
    kw.set("turn_s", &mut o.turn_s)?;
    o.line = line_options(kw)?;
    Ok(o)
}

/// `calibrate`'s and `calibrate_site`'s keywords onto
/// [`CalibrateOptions`]: the search, the parameters and the selection for
/// both; `split_half` for a line, `cell_m` and `smoothing_m` for a site;
/// `surface` for both (a line's "plane" or "quadric"; on a site also
/// "seabed", the default when the lines overlap).
pub(crate) fn calibrate_options(kw: &Kwargs<'_>, site: bool) -> PyResult<CalibrateOptions> {
    let mut o = CalibrateOptions::default();
    if let Some(name) = kw.take::<String>("method")? {
        o.method = parse::method(&name).map_err(app_err)?;
    }
    kw.set("seed", &mut o.seed)?;
    if let Some(names) = kw.take::<String>("solve")? {
        o.solve = Some(parse::solve(&names).map_err(app_err)?);
    }
    kw.set("pings", &mut o.pings)?;
    kw.set("symmetric", &mut o.symmetric)?;
    kw.set("flat_area", &mut o.flat_area)?;
    kw.set("max_across_m", &mut o.max_across_m)?;
    kw.set("beam_angles", &mut o.beam_angles)?;
    if let Some(Some(name)) = kw.take::<Option<String>>("surface")? {
        o.surface = Some(
            if site {
                parse::joint_surface(&name)
            } else {
                parse::line_surface(&name)
            }
            .map_err(app_err)?,
        );
    }
    if site {
        for (name, target) in [("cell_m", &mut o.cell_m), ("smoothing_m", &mut o.smoothing_m)] {
            kw.set(name, target)?;
            if let Some(v) = *target {
                if !(v.is_finite() && v > 0.0) {
                    return Err(WobbleError::new_err(format!(
                        "invalid {name} `{v}`: expected a positive number of metres"
                    )));
                }
            }
        }
    } else {
        kw.set("split_half", &mut o.split_half)?;
    }
    // Refuse bad options before reading a large file.
    if site {
        o.site_config().map_err(app_err)?;
    } else {
        o.config().map_err(app_err)?;
    }
    Ok(o)
}

/// A receive head as Python gives it: a number from 1, or `"all"`.
#[derive(FromPyObject)]
enum HeadArg {
    Number(u8),
    Name(String),
}

/// The `head` keyword (`default` when not given), as the CLI's `--head`.
pub(crate) fn heads(kw: &Kwargs<'_>, default: Heads) -> PyResult<Heads> {
    match kw.take::<HeadArg>("head")? {
        None => Ok(default),
        Some(HeadArg::Number(n)) => parse::heads(&n.to_string()).map_err(app_err),
        Some(HeadArg::Name(name)) => parse::heads(&name).map_err(app_err),
    }
}

/// The `installation` keyword: an installation.json over the input's own
/// (none when not given), as the CLI's `--installation`.
pub(crate) fn installation(kw: &Kwargs<'_>) -> PyResult<InstallationPatch> {
    match kw.take::<Option<PathBuf>>("installation")? {
        Some(Some(path)) => wobble_app::read_installation(&path).map_err(app_err),
        _ => Ok(InstallationPatch::default()),
    }
}

/// What a calibration reads and writes beside its options: how the paths
/// it is given are read (`head`, `installation`, as `--head` and
/// `--installation`) and the CLI's further outputs (`out_installation`,
/// `selection_report`, as `--out-installation` and `--selection-report`).
pub(crate) struct CalibrateIo {
    /// The receive heads of each path.
    pub(crate) heads: Heads,
    /// The user's installation over each path's own.
    pub(crate) installation: InstallationPatch,
    /// The further outputs.
    pub(crate) outputs: Outputs,
}

/// `calibrate`'s and `calibrate_site`'s reading and output keywords; a
/// selection report needs `flat_area` (in `options`), as on the CLI.
pub(crate) fn calibrate_io(kw: &Kwargs<'_>, options: &CalibrateOptions) -> PyResult<CalibrateIo> {
    let heads = heads(kw, Heads::One(1))?;
    let installation = installation(kw)?;
    let outputs = Outputs {
        out_installation: kw.take::<Option<PathBuf>>("out_installation")?.flatten(),
        selection_report: kw.take::<Option<PathBuf>>("selection_report")?.flatten(),
    };
    if outputs.selection_report.is_some() && !options.flat_area {
        return Err(WobbleError::new_err(
            "selection_report needs flat_area=True: it reports the flat-area selection's cells",
        ));
    }
    Ok(CalibrateIo {
        heads,
        installation,
        outputs,
    })
}

/// An application error as a `WobbleError`, with its chain.
pub(crate) fn app_err(e: wobble_app::AppError) -> PyErr {
    wobble_err(e.into())
}
