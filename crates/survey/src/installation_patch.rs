//! An installation of which any part may be unknown: what a vendor file
//! says of its installation, or what a user gives to override or complete
//! it (`installation.json` with keys left out, `--installation FILE.json`).
//!
//! Georeferencing needs every field, and a field nobody gave is not zero:
//! [`InstallationPatch::complete`] refuses with the names of the missing
//! fields instead of guessing.

use crate::{Installation, TxSectorOffsets};
use glam::DVec3;
use thiserror::Error;
use wobble_beam::RayOrigin;
use wobble_frames::Mount;

/// Each installation field, known (`Some`) or not (`None`). Field meanings
/// and units are those of [`Installation`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct InstallationPatch {
    /// Lever arm from the reference point to the tx acoustic centre, vessel frame, m.
    pub lever_arm_tx_m: Option<DVec3>,
    /// Lever arm from the reference point to the rx acoustic centre, vessel frame, m.
    pub lever_arm_rx_m: Option<DVec3>,
    /// Rotation of the tx array relative to the vessel.
    pub mount_tx: Option<Mount>,
    /// Rotation of the rx array relative to the vessel.
    pub mount_rx: Option<Mount>,
    /// Depth of the reference point below the static waterline, m.
    pub ref_below_waterline_m: Option<f64>,
    /// Sound speed at the arrays, m/s.
    pub sound_speed_ms: Option<f64>,
    /// Transmit sector phase centres. Optional even in a complete
    /// installation: not given, every sector leaves from the TX lever arm.
    pub tx_sector_offsets: Option<TxSectorOffsets>,
}

/// An installation that lacks fields georeferencing needs.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "{source_name} lacks the installation's {}: give {} in an installation.json (interchange §2) with --installation FILE.json",
    missing.join(", "),
    if missing.len() == 1 { "it" } else { "them" }
)]
pub struct IncompleteInstallation {
    /// What the installation came from (a file name, "the XTF file header").
    pub source_name: String,
    /// The missing fields, by their `installation.json` key names.
    pub missing: Vec<&'static str>,
}

impl InstallationPatch {
    /// Every field of `installation`, known.
    pub fn from_installation(installation: &Installation) -> Self {
        Self {
            lever_arm_tx_m: Some(installation.lever_arm_tx_m),
            lever_arm_rx_m: Some(installation.lever_arm_rx_m),
            mount_tx: Some(installation.mount_tx),
            mount_rx: Some(installation.mount_rx),
            ref_below_waterline_m: Some(installation.ref_below_waterline_m),
            sound_speed_ms: Some(installation.sound_speed_ms),
            tx_sector_offsets: Some(installation.tx_sector_offsets.clone()),
        }
    }

    /// Whether no field is given.
    pub fn is_empty(&self) -> bool {
        self.missing().len() == 6 && self.tx_sector_offsets.is_none()
    }

    /// The `installation.json` keys of the fields not given, in the order
    /// of interchange §2.
    pub fn missing(&self) -> Vec<&'static str> {
        let known = [
            ("lever_arm_tx_m", self.lever_arm_tx_m.is_some()),
            ("lever_arm_rx_m", self.lever_arm_rx_m.is_some()),
            ("mount_tx_deg", self.mount_tx.is_some()),
            ("mount_rx_deg", self.mount_rx.is_some()),
            ("ref_below_waterline_m", self.ref_below_waterline_m.is_some()),
            ("sound_speed_ms", self.sound_speed_ms.is_some()),
        ];
        known.iter().filter(|(_, k)| !k).map(|(key, _)| *key).collect()
    }

    /// `self` laid over `below`: each field of `self` that is given wins.
    pub fn overlaid_on(&self, below: &InstallationPatch) -> InstallationPatch {
        InstallationPatch {
            lever_arm_tx_m: self.lever_arm_tx_m.or(below.lever_arm_tx_m),
            lever_arm_rx_m: self.lever_arm_rx_m.or(below.lever_arm_rx_m),
            mount_tx: self.mount_tx.or(below.mount_tx),
            mount_rx: self.mount_rx.or(below.mount_rx),
            ref_below_waterline_m: self.ref_below_waterline_m.or(below.ref_below_waterline_m),
            sound_speed_ms: self.sound_speed_ms.or(below.sound_speed_ms),
            tx_sector_offsets: self
                .tx_sector_offsets
                .clone()
                .or_else(|| below.tx_sector_offsets.clone()),
        }
    }

    /// `installation` with every given field of `self` in place of its own
    /// (the ray origin is kept; sector offsets are replaced only when
    /// `self` gives them).
    pub fn over(&self, installation: &Installation) -> Installation {
        let full = self.overlaid_on(&Self::from_installation(installation));
        Installation {
            lever_arm_tx_m: full.lever_arm_tx_m.unwrap_or(installation.lever_arm_tx_m),
            lever_arm_rx_m: full.lever_arm_rx_m.unwrap_or(installation.lever_arm_rx_m),
            mount_tx: full.mount_tx.unwrap_or(installation.mount_tx),
            mount_rx: full.mount_rx.unwrap_or(installation.mount_rx),
            ref_below_waterline_m: full.ref_below_waterline_m.unwrap_or(installation.ref_below_waterline_m),
            sound_speed_ms: full.sound_speed_ms.unwrap_or(installation.sound_speed_ms),
            ray_origin: installation.ray_origin,
            tx_sector_offsets: full
                .tx_sector_offsets
                .unwrap_or_else(|| installation.tx_sector_offsets.clone()),
        }
    }

    /// The installation, if every field is given; otherwise the names of
    /// the missing ones, said to come from `source_name`.
    pub fn complete(&self, source_name: &str, ray_origin: RayOrigin) -> Result<Installation, IncompleteInstallation> {
        match (
            self.lever_arm_tx_m,
            self.lever_arm_rx_m,
            self.mount_tx,
            self.mount_rx,
            self.ref_below_waterline_m,
            self.sound_speed_ms,
        ) {
            (Some(tx), Some(rx), Some(mount_tx), Some(mount_rx), Some(z), Some(c)) => Ok(Installation {
                lever_arm_tx_m: tx,
                lever_arm_rx_m: rx,
                mount_tx,
                mount_rx,
                ref_below_waterline_m: z,
                sound_speed_ms: c,
                ray_origin,
                tx_sector_offsets: self.tx_sector_offsets.clone().unwrap_or_default(),
            }),
            _ => Err(IncompleteInstallation {
                source_name: source_name.to_string(),
                missing: self.missing(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full() -> Installation {
        Installation {
            lever_arm_tx_m: DVec3::new(1.0, 2.0, 3.0),
            lever_arm_rx_m: DVec3::new(1.1, 2.1, 3.1),
            mount_tx: Mount::new(0.01, 0.02, 0.03),
            mount_rx: Mount::new(0.04, 0.05, 0.06),
            ref_below_waterline_m: 0.7,
            sound_speed_ms: 1490.0,
            ray_origin: RayOrigin::BistaticOffset,
            tx_sector_offsets: TxSectorOffsets::NONE,
        }
    }

    #[test]
    fn a_full_patch_completes_to_the_installation() {
        let inst = full();
        let patch = InstallationPatch::from_installation(&inst);
        assert!(patch.missing().is_empty());
        assert_eq!(patch.complete("x", RayOrigin::BistaticOffset), Ok(inst.clone()));
        assert_eq!(patch.over(&Installation::default()).lever_arm_rx_m, inst.lever_arm_rx_m);
    }

    #[test]
    fn missing_fields_are_named_not_zeroed() {
        let patch = InstallationPatch {
            sound_speed_ms: Some(1500.0),
            mount_rx: Some(Mount::default()),
            ..InstallationPatch::default()
        };
        let err = patch
            .complete("r2.xtf", RayOrigin::Midpoint)
            .expect_err("nothing given: incomplete");
        assert_eq!(
            err.missing,
            vec![
                "lever_arm_tx_m",
                "lever_arm_rx_m",
                "mount_tx_deg",
                "ref_below_waterline_m"
            ]
        );
        let text = err.to_string();
        assert!(
            text.starts_with("r2.xtf lacks the installation's lever_arm_tx_m, "),
            "{text}"
        );
        assert!(text.contains("--installation"), "{text}");
    }

    #[test]
    fn the_upper_patch_wins_and_completes_the_lower() {
        let file = InstallationPatch {
            lever_arm_tx_m: Some(DVec3::X),
            sound_speed_ms: Some(1480.0),
            ..InstallationPatch::default()
        };
        let user = InstallationPatch {
            sound_speed_ms: Some(1500.0),
            ..InstallationPatch::from_installation(&full())
        };
        let merged = user.overlaid_on(&file);
        assert_eq!(merged.sound_speed_ms, Some(1500.0));
        assert_eq!(merged.lever_arm_tx_m, Some(full().lever_arm_tx_m));
        let partial_user = InstallationPatch {
            ref_below_waterline_m: Some(2.0),
            ..InstallationPatch::default()
        };
        let merged = partial_user.overlaid_on(&file);
        assert_eq!(merged.lever_arm_tx_m, Some(DVec3::X));
        assert_eq!(merged.ref_below_waterline_m, Some(2.0));
        let inst = partial_user.over(&full());
        assert_eq!(inst.ref_below_waterline_m, 2.0);
        assert_eq!(inst.ray_origin, RayOrigin::BistaticOffset);
        assert_eq!(inst.mount_rx, full().mount_rx);
    }
}
