//! A quick throughput check (the README number comes from
//! `cargo xtask measure formats-throughput` on ~100 MB): real `.all`
//! datagrams repeated to 20 MB in memory, every datagram decoded.

use std::io::Cursor;
use std::time::Instant;

use wobble_formats::all;

#[test]
fn all_reader_streams_fast() {
    let Some(files) = wobble_testdata::sample_files() else {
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
    let mut r = all::Reader::new(Cursor::new(&data[..]), "bench").expect("reader");
    let mut n = 0u64;
    let mut beams = 0u64;
    while let Some(d) = r.next_datagram().expect("in-memory read") {
        if let wobble_formats::all::Datagram::RawRangeAngle(x) = &d {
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

/// The R2Sonic XTF's packets repeated after its file header to 20 MB,
/// every packet decoded (BTH0 sections included).
#[test]
fn xtf_reader_streams_fast() {
    let Some(files) = wobble_testdata::sample_files() else {
        return;
    };
    let xtf: Vec<_> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("xtf")))
        .collect();
    assert!(!xtf.is_empty(), "no .xtf sample file");
    for p in xtf {
        let file = std::fs::read(p).expect("read sample");
        let header_len = wobble_formats::xtf::FILE_HEADER_LEN;
        let (header, packets) = file.split_at(header_len);
        let mut data = Vec::with_capacity(20_000_000 + file.len());
        data.extend_from_slice(header);
        while data.len() < 20_000_000 {
            data.extend_from_slice(packets);
        }
        let t = Instant::now();
        let mut r = wobble_formats::xtf::Reader::new(Cursor::new(&data[..]), "bench").expect("reader");
        let (mut n, mut points) = (0u64, 0u64);
        while let Some(packet) = r.next_packet().expect("in-memory read") {
            if let wobble_formats::xtf::Packet::Bathy(b) = &packet {
                points += b.bth0.points() as u64;
            }
            n += 1;
        }
        let rate = data.len() as f64 / 1e6 / t.elapsed().as_secs_f64();
        println!(
            "{}: {n} packets, {points} BTH0 points, {:.1} MB at {rate:.0} MB/s",
            p.display(),
            data.len() as f64 / 1e6
        );
        assert!(r.warnings().is_empty(), "{:?}", r.warnings());
        assert!(points > 0);
        // Loose floor so a loaded CI machine does not flake; the target is
        // 200 MB/s (see docs/performance.md for the measured figure).
        assert!(rate > 50.0, "{rate:.0} MB/s");
    }
}
