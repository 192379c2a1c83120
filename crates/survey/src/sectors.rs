//! Transmit sector phase centres: where, relative to the TX array's
//! acoustic centre, each transmit sector of a multi-sector ping leaves.
//!
//! Multi-sector heads (Kongsberg EM2040, EM2042, EM710 …) transmit their
//! port and starboard sectors from different parts of the TX array, a few
//! centimetres apart. The offsets depend on how many sectors the ping has
//! (a one-sector ping uses another part of the array than the centre
//! sector of a three-sector ping), so they are tabulated per sector count.
//! They are vessel-frame lever-arm increments: a sector's transmit lever
//! arm is `lever_arm_tx_m + offset`, turned with the attitude like the
//! lever arm itself.

use crate::SurveyError;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The phase centres of the sectors of pings with `sectors` transmit
/// sectors, by sector number (`offsets_m[k]` for sector `k`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectorTable {
    /// How many transmit sectors a ping has for this table to apply.
    pub sectors: u16,
    /// Offset of each sector's phase centre from the TX lever arm, vessel
    /// frame, m; as many as `sectors`.
    pub offsets_m: Vec<DVec3>,
}

/// Transmit sector phase centres by sector count; a ping whose sector count
/// no table names transmits every sector from the TX lever arm itself.
///
/// ```
/// use glam::DVec3;
/// use wobble_survey::{SectorTable, TxSectorOffsets};
/// let port = DVec3::new(0.0, -0.05, -0.01);
/// let starboard = DVec3::new(0.0, 0.05, -0.01);
/// let offsets = TxSectorOffsets::new(vec![SectorTable {
///     sectors: 3,
///     offsets_m: vec![port, DVec3::ZERO, starboard],
/// }])
/// .unwrap();
/// assert_eq!(offsets.offset_m(3, 2), starboard);
/// assert_eq!(offsets.offset_m(1, 0), DVec3::ZERO);
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TxSectorOffsets {
    tables: Vec<SectorTable>,
}

impl TxSectorOffsets {
    /// No offsets: every sector leaves from the TX lever arm.
    pub const NONE: Self = Self { tables: Vec::new() };

    /// Validates the tables: each names a sector count of at least one,
    /// once, with that many finite offsets.
    pub fn new(tables: Vec<SectorTable>) -> Result<Self, SurveyError> {
        let me = Self { tables };
        me.validate()?;
        Ok(me)
    }

    /// Checks what [`Self::new`] checks (a decoded value was not built by it).
    pub fn validate(&self) -> Result<(), SurveyError> {
        let tables = &self.tables;
        for (i, t) in tables.iter().enumerate() {
            if t.sectors == 0 {
                return Err(SurveyError::Invalid(format!(
                    "transmit sector table {i}: a ping has at least one sector"
                )));
            }
            if t.offsets_m.len() != usize::from(t.sectors) {
                return Err(SurveyError::Invalid(format!(
                    "transmit sector table {i}: {} offsets for {} sectors",
                    t.offsets_m.len(),
                    t.sectors
                )));
            }
            if t.offsets_m.iter().any(|o| !o.is_finite()) {
                return Err(SurveyError::Invalid(format!(
                    "transmit sector table {i}: an offset is not finite"
                )));
            }
            if tables[..i].iter().any(|o| o.sectors == t.sectors) {
                return Err(SurveyError::Invalid(format!(
                    "transmit sector table {i}: a second table for {}-sector pings",
                    t.sectors
                )));
            }
        }
        Ok(())
    }

    /// Whether every sector of every ping leaves from the TX lever arm
    /// (no table, or only zero offsets).
    pub fn is_zero(&self) -> bool {
        self.tables
            .iter()
            .all(|t| t.offsets_m.iter().all(|o| *o == DVec3::ZERO))
    }

    /// The tables, in the order given.
    pub fn tables(&self) -> &[SectorTable] {
        &self.tables
    }

    /// The phase-centre offset of sector `sector` of a ping with
    /// `sectors_in_ping` transmit sectors, vessel frame, m (zero where no
    /// table says otherwise).
    pub fn offset_m(&self, sectors_in_ping: u16, sector: u16) -> DVec3 {
        self.tables
            .iter()
            .find(|t| t.sectors == sectors_in_ping)
            .and_then(|t| t.offsets_m.get(usize::from(sector)))
            .copied()
            .unwrap_or(DVec3::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three() -> SectorTable {
        SectorTable {
            sectors: 3,
            offsets_m: vec![DVec3::new(0.0, -0.05, -0.01), DVec3::ZERO, DVec3::new(0.0, 0.05, -0.01)],
        }
    }

    #[test]
    fn offsets_apply_only_to_pings_of_their_sector_count() {
        let o = TxSectorOffsets::new(vec![three()]).expect("valid");
        assert_eq!(o.offset_m(3, 0), DVec3::new(0.0, -0.05, -0.01));
        assert_eq!(o.offset_m(3, 1), DVec3::ZERO);
        assert_eq!(o.offset_m(2, 0), DVec3::ZERO);
        assert_eq!(o.offset_m(1, 0), DVec3::ZERO);
        // A sector number the ping cannot have: no offset, no panic.
        assert_eq!(o.offset_m(3, 7), DVec3::ZERO);
        assert!(!o.is_zero());
        assert!(TxSectorOffsets::NONE.is_zero());
    }

    #[test]
    fn malformed_tables_are_refused_with_the_reason() {
        let mut short = three();
        short.offsets_m.pop();
        let e = TxSectorOffsets::new(vec![short]).expect_err("short").to_string();
        assert!(e.contains("2 offsets for 3 sectors"), "{e}");
        let e = TxSectorOffsets::new(vec![three(), three()])
            .expect_err("twice")
            .to_string();
        assert!(e.contains("second table for 3-sector"), "{e}");
        let mut bad = three();
        bad.offsets_m[1].x = f64::NAN;
        assert!(TxSectorOffsets::new(vec![bad]).is_err());
        let none = SectorTable {
            sectors: 0,
            offsets_m: vec![],
        };
        assert!(TxSectorOffsets::new(vec![none]).is_err());
    }
}
