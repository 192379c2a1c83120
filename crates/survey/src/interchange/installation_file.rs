//! `installation.json`: read (whole, or as a patch with keys missing) and
//! written.

use super::json::{self, Json};
use super::{INTERCHANGE_FORMAT, bad_document, degrees_for_file, read_text, write_atomically};
use crate::{Installation, InstallationPatch, SectorTable, SurveyError, TxSectorOffsets};
use glam::DVec3;
use std::path::Path;
use wobble_frames::Mount;

pub(super) fn read_installation(path: &Path) -> Result<Installation, SurveyError> {
    let patch = read_installation_patch(path)?;
    if let Some(key) = patch.missing().first() {
        return Err(bad_document(path, format!("missing key `{key}`")));
    }
    let installation = patch.over(&Installation::default());
    installation.validate().map_err(|e| bad_document(path, e.to_string()))?;
    Ok(installation)
}

/// Reads an `installation.json` of which every key but `format` may be
/// missing: what a user gives to override or complete the installation a
/// vendor file holds (`--installation FILE.json`).
pub fn read_installation_patch(path: &Path) -> Result<InstallationPatch, SurveyError> {
    let text = read_text(path, "installation: lever arms, mounts, waterline, sound speed")?;
    let doc = json::parse(&text).map_err(|m| bad_document(path, m))?;
    if !matches!(doc, Json::Object(_)) {
        return Err(bad_document(
            path,
            format!("expected a JSON object, found {}", doc.kind()),
        ));
    }
    match doc.get("format") {
        Some(Json::String(format)) if format == INTERCHANGE_FORMAT => {}
        Some(Json::String(other)) => {
            return Err(bad_document(
                path,
                format!("key `format`: unknown format version `{other}` (expected `{INTERCHANGE_FORMAT}`)"),
            ));
        }
        Some(other) => {
            return Err(bad_document(
                path,
                format!(
                    "key `format`: expected the string `{INTERCHANGE_FORMAT}`, found {}",
                    other.kind()
                ),
            ));
        }
        None => {
            return Err(bad_document(
                path,
                format!("missing key `format` (expected `{INTERCHANGE_FORMAT}`)"),
            ));
        }
    }
    let number = |key: &str, value: &Json| -> Result<f64, SurveyError> {
        let v = value
            .as_f64()
            .ok_or_else(|| bad_document(path, format!("key `{key}`: expected a number, found {}", value.kind())))?;
        if !v.is_finite() {
            return Err(bad_document(path, format!("key `{key}`: the number is not finite")));
        }
        Ok(v)
    };
    let scalar = |key: &str| doc.get(key).map(|v| number(key, v)).transpose();
    let triple = |key: &str| -> Result<Option<[f64; 3]>, SurveyError> {
        match doc.get(key) {
            None => Ok(None),
            Some(Json::Array(items)) if items.len() == 3 => {
                let mut out = [0.0; 3];
                for (slot, item) in out.iter_mut().zip(items) {
                    *slot = number(key, item)?;
                }
                Ok(Some(out))
            }
            Some(other) => Err(bad_document(
                path,
                format!("key `{key}`: expected an array of 3 numbers, found {}", other.kind()),
            )),
        }
    };
    let mount =
        |key: &str| triple(key).map(|t| t.map(|[r, p, h]| Mount::new(r.to_radians(), p.to_radians(), h.to_radians())));
    let patch = InstallationPatch {
        lever_arm_tx_m: triple("lever_arm_tx_m")?.map(DVec3::from_array),
        lever_arm_rx_m: triple("lever_arm_rx_m")?.map(DVec3::from_array),
        mount_tx: mount("mount_tx_deg")?,
        mount_rx: mount("mount_rx_deg")?,
        ref_below_waterline_m: scalar("ref_below_waterline_m")?,
        sound_speed_ms: scalar("sound_speed_ms")?,
        tx_sector_offsets: doc
            .get(SECTOR_OFFSETS_KEY)
            .map(|v| sector_offsets(path, v, &number))
            .transpose()?,
    };
    if let Some(c) = patch.sound_speed_ms {
        if !(c > 1000.0 && c < 2000.0) {
            return Err(bad_document(
                path,
                format!("key `sound_speed_ms`: {c} m/s is not a sound speed in water"),
            ));
        }
    }
    Ok(patch)
}

/// wobble's own key of `installation.json` (not in interchange §2; other
/// readers ignore it): the transmit sector phase centres,
/// `[{"sectors": 3, "offsets_m": [[x, y, z], [x, y, z], [x, y, z]]}, …]`,
/// vessel frame, metres from `lever_arm_tx_m`.
pub const SECTOR_OFFSETS_KEY: &str = "tx_sector_offsets_m";

/// The value of [`SECTOR_OFFSETS_KEY`]; `number` reads one finite number.
fn sector_offsets(
    path: &Path,
    value: &Json,
    number: &dyn Fn(&str, &Json) -> Result<f64, SurveyError>,
) -> Result<TxSectorOffsets, SurveyError> {
    let key = SECTOR_OFFSETS_KEY;
    let Json::Array(tables) = value else {
        return Err(bad_document(
            path,
            format!(
                "key `{key}`: expected an array of sector tables, found {}",
                value.kind()
            ),
        ));
    };
    let mut out = Vec::with_capacity(tables.len());
    for (i, table) in tables.iter().enumerate() {
        let here = format!("{key}[{i}]");
        let sectors = match table.get("sectors") {
            Some(v) => number(&format!("{here}.sectors"), v)?,
            None => return Err(bad_document(path, format!("key `{here}`: missing key `sectors`"))),
        };
        if !(sectors >= 1.0 && sectors <= f64::from(u16::MAX) && sectors.fract() == 0.0) {
            return Err(bad_document(
                path,
                format!("key `{here}.sectors`: {sectors} is not a count of sectors"),
            ));
        }
        let Some(Json::Array(rows)) = table.get("offsets_m") else {
            return Err(bad_document(
                path,
                format!("key `{here}.offsets_m`: expected an array of [x, y, z] offsets"),
            ));
        };
        let mut offsets_m = Vec::with_capacity(rows.len());
        for (k, row) in rows.iter().enumerate() {
            let at = format!("{here}.offsets_m[{k}]");
            match row {
                Json::Array(xyz) if xyz.len() == 3 => offsets_m.push(DVec3::new(
                    number(&at, &xyz[0])?,
                    number(&at, &xyz[1])?,
                    number(&at, &xyz[2])?,
                )),
                other => {
                    return Err(bad_document(
                        path,
                        format!("key `{at}`: expected an array of 3 numbers, found {}", other.kind()),
                    ));
                }
            }
        }
        out.push(SectorTable {
            sectors: sectors as u16,
            offsets_m,
        });
    }
    TxSectorOffsets::new(out).map_err(|e| bad_document(path, format!("key `{key}`: {e}")))
}

#[derive(serde::Serialize)]
struct InstallationFile {
    format: &'static str,
    lever_arm_tx_m: [f64; 3],
    lever_arm_rx_m: [f64; 3],
    mount_tx_deg: [f64; 3],
    mount_rx_deg: [f64; 3],
    ref_below_waterline_m: f64,
    sound_speed_ms: f64,
    #[serde(rename = "tx_sector_offsets_m", skip_serializing_if = "Vec::is_empty")]
    tx_sector_offsets: Vec<SectorTableFile>,
}

#[derive(serde::Serialize)]
struct SectorTableFile {
    sectors: u16,
    offsets_m: Vec<[f64; 3]>,
}

fn mount_degrees(mount: &Mount) -> [f64; 3] {
    [mount.roll_rad, mount.pitch_rad, mount.heading_rad].map(degrees_for_file)
}

/// Writes `installation` as an interchange `installation.json` at `path`
/// (through a temporary file, so nothing half-written is left). Its ray
/// origin is not written: the file expresses only the midpoint (§4).
pub fn write_installation(path: &Path, installation: &Installation) -> Result<(), SurveyError> {
    write_atomically(path, installation_json(path, installation)?.as_bytes())
}

/// The text of `installation.json` (`path` names it in errors).
pub(super) fn installation_json(path: &Path, installation: &Installation) -> Result<String, SurveyError> {
    let file = InstallationFile {
        format: INTERCHANGE_FORMAT,
        lever_arm_tx_m: installation.lever_arm_tx_m.to_array(),
        lever_arm_rx_m: installation.lever_arm_rx_m.to_array(),
        mount_tx_deg: mount_degrees(&installation.mount_tx),
        mount_rx_deg: mount_degrees(&installation.mount_rx),
        ref_below_waterline_m: installation.ref_below_waterline_m,
        sound_speed_ms: installation.sound_speed_ms,
        tx_sector_offsets: installation
            .tx_sector_offsets
            .tables()
            .iter()
            .map(|t| SectorTableFile {
                sectors: t.sectors,
                offsets_m: t.offsets_m.iter().map(|o| o.to_array()).collect(),
            })
            .collect(),
    };
    // serde_json writes the shortest string that parses back to each f64.
    let mut text = serde_json::to_string_pretty(&file).map_err(|e| bad_document(path, e.to_string()))?;
    text.push('\n');
    Ok(text)
}
