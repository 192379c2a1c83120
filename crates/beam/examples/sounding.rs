//! Where does one beam land? The same tx/rx steering and two-way travel
//! time, georeferenced with straight rays and through a sound-speed
//! profile that slows with depth (the rays bend away from the vertical).
//!
//! `cargo run --release -p wobble-beam --example sounding`

use glam::DVec3;
use wobble_beam::{ArrayPose, BeamObservation, RayModel, RayOrigin, SoundSpeedProfile, sounding_position};

/// North, east, down of a position, m.
fn ned(p: DVec3) -> String {
    format!("{:7.3} {:7.3} {:7.3}", p.x, p.y, p.z)
}

fn main() -> Result<(), wobble_beam::GeometryError> {
    // Level arrays at one point 2 m below the waterline (so only the rays
    // differ): tx along the keel (x), rx across it (y).
    let pose = |axis: DVec3| ArrayPose {
        centre_m: DVec3::new(0.0, 0.0, 2.0),
        axis,
    };
    let (tx, rx) = (pose(DVec3::X), pose(DVec3::Y));
    let profile = SoundSpeedProfile::new(vec![0.0, 20.0, 200.0], vec![1500.0, 1490.0, 1480.0])?;
    let straight = RayModel::Straight { sound_speed_ms: 1500.0 };
    let bent = RayModel::Profile {
        profile: &profile,
        sound_speed_at_arrays_ms: 1500.0,
        origin: RayOrigin::Midpoint,
    };
    println!("rx steer° | straight N E D (m)      | profile N E D (m)");
    for rx_deg in [0.0f64, 30.0, 60.0] {
        let beam = BeamObservation {
            tx_steer_rad: 0.0,
            rx_steer_rad: rx_deg.to_radians(),
            twtt_s: 0.1,
        };
        let a = sounding_position(&tx, &rx, &beam, &straight)?;
        let b = sounding_position(&tx, &rx, &beam, &bent)?;
        println!("{rx_deg:9.0} | {} | {}", ned(a), ned(b));
    }
    Ok(())
}
