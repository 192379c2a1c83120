//! Transmit sector phase centres of Kongsberg heads
//! ([`wobble_survey::TxSectorOffsets`]).
//!
//! A Kongsberg TX array transmits the port and starboard sectors of a
//! three-sector ping from the port and starboard parts of the array. The
//! offsets are applied in the vessel frame whichever way the TX is mounted
//! (the sector that ensonifies the port side leaves from the port side),
//! on three-sector pings only: `docs/validation.md` § 2 measures that rule
//! on every sample file (EM2040 `simon` 72 → 100 % of beams within target,
//! EM2042 `OS02` 91 → 97 %, no file worse), and the centre phase centre
//! that one-sector pings use is not settled by those files.

use glam::DVec3;
use wobble_survey::{SectorTable, TxSectorOffsets};

/// `.kmall`: `#IIP` records the port, centre and starboard phase centres
/// (`IPX…`, `ICX…`, `ISX…`). The reader's TX lever arm already holds the
/// centre, so the table is the port and starboard centres relative to it.
/// `field` reads one key of the TX entry; without the port and starboard
/// keys there is no table.
pub(crate) fn from_iip_fields(field: impl Fn(&str) -> Option<f64>) -> TxSectorOffsets {
    let triple =
        |keys: [&str; 3]| -> Option<DVec3> { Some(DVec3::new(field(keys[0])?, field(keys[1])?, field(keys[2])?)) };
    let (Some(port), Some(starboard)) = (triple(["IPX", "IPY", "IPZ"]), triple(["ISX", "ISY", "ISZ"])) else {
        return TxSectorOffsets::NONE;
    };
    let centre = triple(["ICX", "ICY", "ICZ"]).unwrap_or(DVec3::ZERO);
    three_sectors([port - centre, DVec3::ZERO, starboard - centre])
}

/// `.all`: the `I` datagram holds no internal offsets, so the table is
/// Kongsberg's values for the model (the `#IIP` values of the same arrays
/// in `.kmall`, tabulated with the same numbers by NOAA's Kluster,
/// `install_parameter_modifier` in `xarray_conversion.py`): the EM2040's
/// port, centre and starboard sectors. Other models get no table (the
/// EM2040C's internal offset is one for the whole array, not per sector).
pub(crate) fn for_all_model(model: u16) -> TxSectorOffsets {
    match model {
        2040 => three_sectors([
            DVec3::new(0.0, -0.0554, -0.012),
            DVec3::new(0.0, 0.0131, -0.006),
            DVec3::new(0.0, 0.0554, -0.012),
        ]),
        _ => TxSectorOffsets::NONE,
    }
}

fn three_sectors(offsets_m: [DVec3; 3]) -> TxSectorOffsets {
    if offsets_m.iter().any(|o| !o.is_finite()) {
        return TxSectorOffsets::NONE;
    }
    TxSectorOffsets::new(vec![SectorTable {
        sectors: 3,
        offsets_m: offsets_m.to_vec(),
    }])
    .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kmall_offsets_are_relative_to_the_centre_sector() {
        let values = [
            ("IPX", 0.0),
            ("IPY", -0.049),
            ("IPZ", -0.006),
            ("ICX", 0.0),
            ("ICY", 0.0),
            ("ICZ", -0.018),
            ("ISX", 0.0),
            ("ISY", 0.049),
            ("ISZ", -0.006),
        ];
        let field = |k: &str| values.iter().find(|(key, _)| *key == k).map(|(_, v)| *v);
        let o = from_iip_fields(field);
        assert!((o.offset_m(3, 0) - DVec3::new(0.0, -0.049, 0.012)).length() < 1e-15);
        assert_eq!(o.offset_m(3, 1), DVec3::ZERO);
        assert!((o.offset_m(3, 2) - DVec3::new(0.0, 0.049, 0.012)).length() < 1e-15);
        assert_eq!(o.offset_m(1, 0), DVec3::ZERO);
        // Without the port and starboard keys: no table.
        assert_eq!(
            from_iip_fields(|k: &str| (k == "ICX").then_some(0.1)),
            TxSectorOffsets::NONE
        );
    }

    #[test]
    fn only_the_em2040_has_an_all_table() {
        assert_eq!(for_all_model(2040).offset_m(3, 0), DVec3::new(0.0, -0.0554, -0.012));
        for model in [2045, 710, 302, 0] {
            assert!(for_all_model(model).is_zero(), "EM{model}");
        }
    }
}
