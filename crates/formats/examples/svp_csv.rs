//! Prints the sound-speed profile of a vendor file as an interchange
//! `svp.csv` (to put a real profile under a simulated line, e.g. for the
//! profile-ray timings of `docs/performance.md`).
//!
//! `cargo run --release -p wobble-formats --example svp_csv -- FILE > svp.csv`

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: svp_csv FILE");
        std::process::exit(2);
    };
    let (survey, _) = match wobble_formats::read_any(std::path::Path::new(&path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let Some(profile) = survey.svp() else {
        eprintln!("{path}: no sound-speed profile");
        std::process::exit(1);
    };
    println!("depth_m,sound_speed_ms");
    for (d, c) in profile.depths_m().iter().zip(profile.speeds_ms()) {
        println!("{d},{c}");
    }
}
