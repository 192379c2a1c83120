//! Prints [`wobble_formats::inspect`] for each file given on the command line.
//!
//! `cargo run --release -p wobble-formats --example inspect -- [--json] FILE...`

fn main() {
    let mut json = false;
    for arg in std::env::args().skip(1) {
        if arg == "--json" {
            json = true;
            continue;
        }
        match wobble_formats::inspect(&arg) {
            Ok(ins) if json => println!("{}", wobble_formats::inspection_json(&ins)),
            Ok(ins) => {
                println!("{}: {} {:?}", ins.path, ins.format, ins.sonar_model);
                println!("  counts: {:?}", ins.datagram_counts);
                println!(
                    "  pings {} ({} datagrams, {} heads), beams {:?}, valid {:?}, extra {:?}, sectors {:?}",
                    ins.pings,
                    ins.ping_datagrams,
                    ins.rx_heads,
                    ins.beams_per_ping.map(|r| (r.min, r.max)),
                    ins.valid_beams_per_ping.map(|r| (r.min, r.max)),
                    ins.extra_detections_per_ping.map(|r| (r.min, r.max)),
                    ins.tx_sectors_per_ping.map(|r| (r.min, r.max)),
                );
                for s in &ins.attitude {
                    println!(
                        "  attitude {} sensor {} active {:?}: {} samples in {} dgms, {} null, {:.1} Hz, {:.2} s",
                        s.source,
                        s.sensor,
                        s.active,
                        s.samples,
                        s.datagrams,
                        s.null_samples,
                        s.rate_hz.unwrap_or(f64::NAN),
                        s.span_s.unwrap_or(f64::NAN)
                    );
                }
                println!(
                    "  svp {:?}, time {:?}, ping time {:?}, A span {:?}, depth {:?}",
                    ins.sound_speed_profiles,
                    ins.time_span.map(|r| r.max - r.min),
                    ins.ping_time_span.map(|r| r.max - r.min),
                    ins.attitude_span("A"),
                    ins.depth_range_m.map(|r| (r.min, r.max))
                );
                for w in &ins.warnings {
                    println!("  warning: {w}");
                }
            }
            Err(e) => eprintln!("{arg}: {e}"),
        }
    }
}
