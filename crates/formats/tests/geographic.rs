//! wobble's soundings on the earth against the sonar's own: every `.kmall`
//! sample file with an installation records, per beam, the latitude and
//! longitude the sonar computed (`#MRZ` ping position plus the sounding's
//! `deltaLatitude_deg`/`deltaLongitude_deg`). wobble's soundings go to WGS
//! 84 through the survey's own anchor (`Survey::origin`, the map `wobble
//! apply --crs EPSG:4326` uses). Two things are compared:
//!
//! * each sounding's displacement on WGS 84 from its ping's reference
//!   point, wobble's against the sonar's `delta` latitude and longitude:
//!   this must agree as well as the heading-frame x/y comparison of
//!   `validation.rs` does (`docs/validation.md`), so the map adds nothing;
//! * the ping's reference point itself, wobble's navigation (the `#SPO`
//!   fixes interpolated, extrapolated by dead reckoning before the first)
//!   against the sonar's ping position: these cut files hold few fixes and
//!   the two interpolate them differently by centimetres, while a wrong
//!   anchor, datum or axis order would cost metres.

mod xyz_compare;

use std::path::Path;
use wobble_fitness::reference::georeference_record;
use wobble_formats::kmall;
use wobble_formats::read_surveys;
use wobble_motion::ErrorParameters;

/// What one file gives: per beam the distance (m) between wobble's and the
/// sonar's displacement from the ping's reference point, and per ping the
/// distance between the two reference points.
struct Distances {
    soundings: Vec<f64>,
    pings: Vec<f64>,
}

/// The comparison of `path`'s first RX head; `None` without an
/// installation (#IIP) to georeference with.
fn distances(path: &Path) -> Option<Distances> {
    let file = kmall::File::read(path).ok()?;
    let reads = read_surveys(path, &xyz_compare::options()).ok()?;
    let read = reads.first()?;
    let survey = &read.survey;
    let frame = survey.origin()?;
    let fans = file
        .mrz
        .iter()
        .map(|m| u64::from(m.common.rx_fans_per_ping.max(1)))
        .max()
        .unwrap_or(1);
    let mut out = Distances {
        soundings: Vec::new(),
        pings: Vec::new(),
    };
    for ping in survey.pings() {
        let cnt = ((ping.ping / fans) % 65_536) as u16;
        let fan = (ping.ping % fans) as u8;
        let Some(m) = file.mrz.iter().find(|m| {
            m.common.ping_cnt == cnt
                && u64::from(m.common.rx_fan_index) % fans == u64::from(fan)
                && m.common.rx_transducer_ind + 1 == read.rx_head
        }) else {
            continue;
        };
        let Some((north0, east0)) = survey.navigation().position_at(m.header.time()) else {
            continue;
        };
        // Both reference points through the same map: a metre on the
        // ellipsoid is a metre here (the map's radii are the origin's, a
        // few hundred metres away at most).
        let (lat0, lon0) = (m.ping_info.latitude_deg, m.ping_info.longitude_deg);
        let (sonar_north0, sonar_east0) = frame.to_local(lat0, lon0);
        let (wobble_lat0, wobble_lon0) = frame.to_geographic(north0, east0);
        let (back_north0, back_east0) = frame.to_local(wobble_lat0, wobble_lon0);
        out.pings
            .push((sonar_north0 - back_north0).hypot(sonar_east0 - back_east0));
        let sectors = ping.sector_count();
        for b in ping.records() {
            let Some(s) = m.soundings.iter().find(|s| u32::from(s.sounding_index) == b.beam) else {
                continue;
            };
            let Ok(p) = georeference_record(survey, &ErrorParameters::NONE, &b, sectors) else {
                continue;
            };
            // wobble's sounding on WGS 84, and back to metres.
            let (lat, lon) = frame.to_geographic(p.x, p.y);
            let (north, east) = frame.to_local(lat, lon);
            let (sonar_north, sonar_east) = frame.to_local(lat0 + s.delta_latitude_deg, lon0 + s.delta_longitude_deg);
            let wobble = (north - back_north0, east - back_east0);
            let sonar = (sonar_north - sonar_north0, sonar_east - sonar_east0);
            out.soundings.push((wobble.0 - sonar.0).hypot(wobble.1 - sonar.1));
        }
    }
    Some(out)
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|d| d * d).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// (file prefix, largest RMS horizontal distance of the displacements, m):
/// the across and along RMS of `validation.rs`'s table combined, plus
/// about 20 % (at least 5 mm).
const GUARDS: [(&str, f64); 3] = [("em2040p_eg", 0.07), ("em2042_OS01", 0.26), ("em2042_OS02", 0.013)];

/// The ping positions agree within this, m (they differ by how the sparse
/// fixes are interpolated; a wrong anchor is metres off).
const PING_POSITION_M: f64 = 0.2;

#[test]
fn soundings_land_where_the_sonar_put_them_on_wgs84() {
    let dir = Path::new(wobble_testdata::DATA_DIR);
    if wobble_testdata::missing(dir) {
        return;
    }
    let mut files: Vec<_> = std::fs::read_dir(dir.join("kmall"))
        .expect("kmall folder")
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    let mut compared = 0;
    for path in files {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        let Some(d) = distances(&path) else {
            // Only the two MRZ-version samples lack #IIP.
            assert!(name.starts_with("em2040_MRZ_version"), "{name}: not compared");
            continue;
        };
        let worst_ping = d.pings.iter().copied().fold(0.0, f64::max);
        println!(
            "{name}: {} beams, displacement RMS {:.4} m, max {:.4} m; {} pings, reference point RMS {:.4} m, max {worst_ping:.4} m",
            d.soundings.len(),
            rms(&d.soundings),
            d.soundings.iter().copied().fold(0.0, f64::max),
            d.pings.len(),
            rms(&d.pings),
        );
        let (_, limit) = GUARDS
            .iter()
            .find(|(prefix, _)| name.starts_with(prefix))
            .unwrap_or_else(|| panic!("{name}: no guard for this file"));
        assert!(d.soundings.len() > 1000, "{name}: only {} beams", d.soundings.len());
        assert!(
            rms(&d.soundings) <= *limit,
            "{name}: displacement RMS {} m > {limit} m",
            rms(&d.soundings)
        );
        assert!(
            worst_ping <= PING_POSITION_M,
            "{name}: ping positions {worst_ping} m apart"
        );
        compared += 1;
    }
    assert_eq!(compared, GUARDS.len());
}
