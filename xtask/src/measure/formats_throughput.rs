//! Streaming throughput: repeats the real sample files' datagrams to about
//! 100 MB per format and decodes every datagram, from memory and from a
//! temporary file (deleted afterwards).
//!
//! `cargo xtask measure formats-throughput [MB]`

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::time::Instant;

use wobble_formats::xtf::{self, FILE_HEADER_LEN};
use wobble_formats::{all, gsf, kmall};

const DATA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data");

fn files(sub: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(DATA_DIR).join(sub))
        .map(|rd| rd.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// Whole sample files of one format, concatenated and repeated to `target`
/// bytes (every datagram a real one, in file order). XTF: the first file's
/// 1024-byte file header once, then the packets of every file.
fn build(sub: &str, target: usize) -> Vec<u8> {
    let mut unit = Vec::new();
    let mut head = Vec::new();
    for p in files(sub) {
        if let Ok(b) = std::fs::read(&p) {
            if sub == "xtf" && b.len() > FILE_HEADER_LEN {
                if head.is_empty() {
                    head.extend_from_slice(&b[..FILE_HEADER_LEN]);
                }
                unit.extend_from_slice(&b[FILE_HEADER_LEN..]);
            } else {
                unit.extend_from_slice(&b);
            }
        }
    }
    if unit.is_empty() {
        return unit;
    }
    let mut out = Vec::with_capacity(target + unit.len());
    out.extend_from_slice(&head);
    while out.len() < target {
        out.extend_from_slice(&unit);
    }
    out
}

/// Decodes every datagram; returns (datagrams, warnings).
fn decode(sub: &str, src: impl std::io::Read + std::io::Seek) -> (u64, usize) {
    let mut n = 0u64;
    match sub {
        "all" => {
            let Ok(mut r) = all::Reader::new(src, "bench") else {
                return (0, 0);
            };
            while let Ok(Some(_)) = r.next_datagram() {
                n += 1;
            }
            (n, r.warnings().len())
        }
        "kmall" => {
            let Ok(mut r) = kmall::Reader::new(src, "bench") else {
                return (0, 0);
            };
            while let Ok(Some(_)) = r.next_datagram() {
                n += 1;
            }
            (n, r.warnings().len())
        }
        "xtf" => {
            let Ok(mut r) = xtf::Reader::new(src, "bench") else {
                return (0, 0);
            };
            while let Ok(Some(_)) = r.next_packet() {
                n += 1;
            }
            (n, r.warnings().len())
        }
        _ => {
            let Ok(mut r) = gsf::Reader::new(src, "bench") else {
                return (0, 0);
            };
            while let Ok(Some(_)) = r.next_record() {
                n += 1;
            }
            (n, r.warnings().len())
        }
    }
}

/// Decodes about `mb` megabytes of each format, from memory and from a file.
pub fn run(mb: usize) {
    if !Path::new(DATA_DIR).is_dir() {
        println!("note: {DATA_DIR} not found; nothing to measure");
        return;
    }
    for sub in ["all", "kmall", "gsf", "xtf"] {
        let data = build(sub, mb * 1_000_000);
        if data.is_empty() {
            continue;
        }
        let size = data.len() as f64 / 1e6;
        // Warm-up and memory run.
        let _ = decode(sub, Cursor::new(&data[..data.len().min(5_000_000)]));
        let t = Instant::now();
        let (n, w) = decode(sub, Cursor::new(&data[..]));
        let mem = size / t.elapsed().as_secs_f64();

        let tmp = std::env::temp_dir().join(format!("wobble-formats-bench-{}.{sub}", std::process::id()));
        let file_rate = match std::fs::write(&tmp, &data) {
            Ok(()) => {
                let t = Instant::now();
                let r = match sub {
                    "all" => all::Reader::open(&tmp).map(|mut r| while let Ok(Some(_)) = r.next_datagram() {}),
                    "kmall" => kmall::Reader::open(&tmp).map(|mut r| while let Ok(Some(_)) = r.next_datagram() {}),
                    "xtf" => xtf::Reader::open(&tmp).map(|mut r| while let Ok(Some(_)) = r.next_packet() {}),
                    _ => gsf::Reader::open(&tmp).map(|mut r| while let Ok(Some(_)) = r.next_record() {}),
                };
                let rate = size / t.elapsed().as_secs_f64();
                let _ = std::fs::remove_file(&tmp);
                r.ok().map(|()| rate)
            }
            Err(_) => None,
        };
        println!(
            "{sub:>5}: {size:.1} MB, {n} datagrams decoded, {w} warnings: {mem:.0} MB/s from memory, {} from a file",
            file_rate.map_or("n/a".to_string(), |r| format!("{r:.0} MB/s"))
        );
    }
}
