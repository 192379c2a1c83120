//! A quick throughput check (the README number comes from
//! `examples/throughput.rs` on ~100 MB): real `.all` datagrams repeated to
//! 20 MB in memory, every datagram decoded.

mod common;

use std::io::Cursor;
use std::time::Instant;

use wobble_formats::all::AllReader;

#[test]
fn all_reader_streams_fast() {
    let Some(files) = common::sample_files() else {
        return;
    };
    let mut unit = Vec::new();
    for p in files.iter().filter(|p| p.extension().is_some_and(|e| e == "all")) {
        unit.extend(std::fs::read(p).expect("read sample"));
    }
    if unit.is_empty() {
        return;
    }
    let mut data = Vec::with_capacity(20_000_000 + unit.len());
    while data.len() < 20_000_000 {
        data.extend_from_slice(&unit);
    }
    let t = Instant::now();
    let mut r = AllReader::new(Cursor::new(&data[..]), "bench").expect("reader");
    let mut n = 0u64;
    let mut beams = 0u64;
    while let Some(d) = r.next_datagram().expect("in-memory read") {
        if let wobble_formats::all::AllDatagram::RawRangeAngle(x) = &d {
            beams += x.beams.len() as u64;
        }
        n += 1;
    }
    let rate = data.len() as f64 / 1e6 / t.elapsed().as_secs_f64();
    println!(
        "{n} datagrams, {beams} N beams, {:.1} MB at {rate:.0} MB/s",
        data.len() as f64 / 1e6
    );
    assert!(r.warnings().is_empty());
    assert!(beams > 0);
    // Loose floor so a loaded CI machine does not flake; typical is ~1 GB/s.
    assert!(rate > 50.0, "{rate:.0} MB/s");
}
