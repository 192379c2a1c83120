//! Where is the transducer, in north/east/down from the reference point,
//! as the vessel rolls, pitches and turns? The lever arm is measured once
//! in the vessel frame; the attitude carries it into the local level frame,
//! and the mount carries an array's own axes into the vessel frame.
//!
//! `cargo run --release -p wobble-frames --example lever_arm`

use wobble_frames::{Array, Attitude, FrameVec, Level, Mount, Vessel};

fn main() {
    // 2 m forward, 0.5 m to starboard, 3 m below the reference point.
    let lever_arm: FrameVec<Vessel> = FrameVec::new(2.0, 0.5, 3.0);
    // A receive array mounted with 0.3° of roll: its along-array axis.
    let rx_axis: FrameVec<Array> = FrameVec::new(0.0, 1.0, 0.0);
    let rx_axis = Mount::from_degrees(0.3, 0.0, 0.0).r_vessel_from_array() * rx_axis;
    println!("roll° pitch° heading° | transducer N E D (m) | rx axis N E D");
    for (roll, pitch, heading) in [(0.0, 0.0, 0.0), (5.0, 0.0, 0.0), (0.0, 3.0, 90.0), (-4.0, 2.0, 225.0)] {
        let r_level_from_vessel = Attitude::from_degrees(roll, pitch, heading).r_level_from_vessel();
        let arm: FrameVec<Level> = r_level_from_vessel * lever_arm;
        let axis: FrameVec<Level> = r_level_from_vessel * rx_axis;
        println!(
            "{roll:5.1} {pitch:6.1} {heading:8.1} | {:6.3} {:6.3} {:6.3} | {:6.3} {:6.3} {:6.3}",
            arm.v.x, arm.v.y, arm.v.z, axis.v.x, axis.v.y, axis.v.z
        );
    }
}
