//! Seeded mutations of the real sample files: truncations at random
//! offsets, flipped bytes, corrupted length fields, zero-length datagrams,
//! inserted garbage and duplicated datagrams. The readers must neither
//! panic nor fail (they are reading memory, so only warnings are expected),
//! must keep the datagrams before a truncation, and must not allocate from
//! unchecked length fields: the reader's buffer never exceeds the input
//! size, and no single allocation during a read exceeds a small multiple of
//! the input size (a counting allocator records the largest request).

// The counting allocator below needs `unsafe impl GlobalAlloc`; it only
// forwards to the system allocator.
#![allow(unsafe_code)]

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Cursor;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::Rng;
use wobble_formats::Format;
use wobble_formats::{all, gsf, kmall, xtf};

/// Forwards to [`System`], recording the largest single request.
struct PeakAlloc;

static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for PeakAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        PEAK.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: same layout contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc`/`realloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        PEAK.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: PeakAlloc = PeakAlloc;

/// The peak is process-wide: tests that measure it take this lock.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// What one read of a (possibly damaged) buffer produced.
struct Outcome {
    /// Offsets of the datagrams decoded.
    offsets: Vec<u64>,
    warnings: usize,
    buffer_capacity: usize,
}

fn read(format: Format, data: &[u8]) -> Outcome {
    let src = Cursor::new(data);
    let name = "mutated";
    let mut offsets = Vec::new();
    macro_rules! drain {
        ($reader:expr, $next:ident) => {{
            let mut r = $reader.expect("opening an in-memory stream cannot fail");
            loop {
                match r.$next() {
                    Ok(Some(d)) => offsets.push(d.header().offset),
                    Ok(None) => break,
                    Err(e) => panic!("reader returned an error on memory input: {e}"),
                }
            }
            Outcome {
                offsets,
                warnings: r.warnings().len(),
                buffer_capacity: r.buffer_capacity(),
            }
        }};
    }
    match format {
        Format::All => drain!(all::Reader::new(src, name), next_datagram),
        Format::Kmall => drain!(kmall::Reader::new(src, name), next_datagram),
        Format::Gsf => drain!(gsf::Reader::new(src, name), next_record),
        Format::Xtf => drain!(xtf::Reader::new(src, name), next_packet),
        other => panic!("{other}: a format this test does not know; add its reader"),
    }
}

/// Offsets of the length fields of every datagram (from a clean read).
fn boundaries(format: Format, data: &[u8]) -> Vec<u64> {
    read(format, data).offsets
}

/// Where a datagram's length field starts, bytes from the datagram's start
/// (XTF: after the magic, type, sub-channel, channel count and reserved words).
fn length_field_at(format: Format) -> usize {
    if format == Format::Xtf { 10 } else { 0 }
}

fn read_u32(format: Format, b: &[u8]) -> u32 {
    let at = length_field_at(format);
    let a = [b[at], b[at + 1], b[at + 2], b[at + 3]];
    if format == Format::Gsf {
        u32::from_be_bytes(a)
    } else {
        u32::from_le_bytes(a)
    }
}

fn write_u32(format: Format, b: &mut [u8], v: u32) {
    let a = if format == Format::Gsf {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    };
    let at = length_field_at(format);
    b[at..at + 4].copy_from_slice(&a);
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Truncate,
    FlipBytes,
    CorruptLength,
    ZeroLength,
    InsertGarbage,
    Duplicate,
    /// Flip bytes inside one datagram's body and, for `.all`, fix the
    /// checksum so the damaged body reaches the decoder.
    FlipBodyFixChecksum,
}

const KINDS: [Kind; 7] = [
    Kind::Truncate,
    Kind::FlipBytes,
    Kind::CorruptLength,
    Kind::ZeroLength,
    Kind::InsertGarbage,
    Kind::Duplicate,
    Kind::FlipBodyFixChecksum,
];

/// Mutations per file (18 files → 504 reads).
const PER_FILE: usize = 28;

/// Recomputes the `.all` checksum of the datagram at `start..end`.
fn fix_all_checksum(d: &mut [u8], start: usize, end: usize) {
    let sum = d[start + 5..end - 3]
        .iter()
        .fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
    d[end - 2..end].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn mutated_files_never_panic_and_allocate_boundedly() {
    let _guard = serial();
    let Some(files) = wobble_testdata::sample_files() else {
        return;
    };
    let mut total = 0usize;
    let mut warned = 0usize;
    for (fi, path) in files.iter().enumerate() {
        let format = wobble_formats::detect_format(path).expect("format");
        let clean = std::fs::read(path).expect("read sample");
        let bounds = boundaries(format, &clean);
        assert!(!bounds.is_empty());
        let n_clean = bounds.len();
        let mut rng = Rng(0x5eed_0000 + fi as u64);
        for m in 0..PER_FILE {
            let kind = KINDS[m % KINDS.len()];
            let mut data = clean.clone();
            // Datagrams wholly before this offset must survive.
            let mut keep_before = 0u64;
            let mut min_kept = 0usize;
            match kind {
                Kind::Truncate => {
                    let cut = rng.below(data.len());
                    data.truncate(cut);
                    keep_before = cut as u64;
                }
                Kind::FlipBytes => {
                    let n = 1 + rng.below(8);
                    for _ in 0..n {
                        let i = rng.below(data.len());
                        data[i] ^= 1 << rng.below(8);
                    }
                    // Each flip can cost the datagram it hits and the one
                    // a corrupted length would swallow.
                    min_kept = n_clean.saturating_sub(2 * n + 1);
                }
                Kind::CorruptLength => {
                    let at = bounds[rng.below(bounds.len())] as usize;
                    let old = read_u32(format, &data[at..]);
                    let new = match rng.below(5) {
                        0 => u32::MAX,
                        1 => rng.next_u64() as u32,
                        2 => old.wrapping_add(1 + rng.below(64) as u32),
                        3 => old.saturating_sub(1 + rng.below(64) as u32),
                        _ => (data.len() as u32).wrapping_mul(2),
                    };
                    write_u32(format, &mut data[at..], new);
                    min_kept = n_clean.saturating_sub(2);
                }
                Kind::ZeroLength => {
                    let at = bounds[rng.below(bounds.len())] as usize;
                    if rng.below(2) == 0 {
                        write_u32(format, &mut data[at..], 0);
                        min_kept = n_clean.saturating_sub(1);
                    } else {
                        // Insert a bare zero length field (and the next header bytes).
                        data.splice(at..at, [0u8; 8]);
                        min_kept = n_clean;
                    }
                }
                Kind::InsertGarbage => {
                    let at = bounds[rng.below(bounds.len())] as usize;
                    let n = 1 + rng.below(300);
                    let junk: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
                    data.splice(at..at, junk);
                    min_kept = n_clean;
                }
                Kind::Duplicate => {
                    let i = rng.below(bounds.len());
                    let start = bounds[i] as usize;
                    let end = bounds.get(i + 1).map_or(data.len(), |&e| e as usize);
                    let copy = data[start..end].to_vec();
                    data.splice(end..end, copy);
                    min_kept = n_clean + 1;
                }
                Kind::FlipBodyFixChecksum => {
                    let i = rng.below(bounds.len());
                    let start = bounds[i] as usize;
                    let end = bounds.get(i + 1).map_or(data.len(), |&e| e as usize);
                    // Skip the framing: length/type at the start, trailer at the end.
                    let (lo, hi) = (start + 8, end.saturating_sub(4));
                    if hi > lo {
                        for _ in 0..1 + rng.below(6) {
                            let j = lo + rng.below(hi - lo);
                            data[j] = rng.next_u64() as u8;
                        }
                        if format == Format::All {
                            fix_all_checksum(&mut data, start, end);
                        }
                    }
                    min_kept = n_clean.saturating_sub(1);
                }
            }

            PEAK.store(0, Ordering::Relaxed);
            let out = read(format, &data);
            let peak = PEAK.load(Ordering::Relaxed);
            let ctx = format!("{} mutation {m} ({kind:?})", path.display());

            assert!(
                out.buffer_capacity <= data.len(),
                "{ctx}: reader buffer {} > input {}",
                out.buffer_capacity,
                data.len()
            );
            // Decoded arrays may expand a byte per value into an f64.
            let bound = 8 * data.len() + 64 * 1024;
            assert!(peak <= bound, "{ctx}: largest allocation {peak} B > {bound} B");
            if matches!(kind, Kind::Truncate) {
                let expected: Vec<u64> = bounds
                    .iter()
                    .zip(bounds.iter().skip(1).copied().chain([clean.len() as u64]))
                    .filter(|&(_, end)| end <= keep_before)
                    .map(|(&s, _)| s)
                    .collect();
                assert_eq!(
                    &out.offsets[..expected.len().min(out.offsets.len())],
                    &expected[..],
                    "{ctx}: datagrams before the cut at {keep_before} were lost"
                );
                if !bounds.contains(&keep_before) && keep_before > 0 {
                    assert!(out.warnings > 0, "{ctx}: no warning for a cut mid-datagram");
                }
            } else {
                assert!(
                    out.offsets.len() >= min_kept,
                    "{ctx}: kept {} of {n_clean} datagrams, expected at least {min_kept}",
                    out.offsets.len()
                );
            }
            if out.warnings > 0 {
                warned += 1;
            }
            total += 1;
        }
    }
    println!("{total} mutated reads, {warned} with warnings");
    assert!(total >= 300 || files.len() < 10);
}

/// Every datagram of every file, damaged in a few bytes (framing kept), fed
/// straight to the decoders: errors are fine, panics are not.
#[test]
fn decoders_survive_damaged_datagrams() {
    let _guard = serial();
    let Some(files) = wobble_testdata::sample_files() else {
        return;
    };
    let mut decoded = 0usize;
    let mut failed = 0usize;
    for (fi, path) in files.iter().enumerate() {
        let format = wobble_formats::detect_format(path).expect("format");
        let clean = std::fs::read(path).expect("read sample");
        let bounds = boundaries(format, &clean);
        let mut rng = Rng(0xdec0_de00 + fi as u64);
        let mut gsf = wobble_formats::gsf::Decoder::new();
        for (i, &start) in bounds.iter().enumerate() {
            let start = start as usize;
            let end = bounds.get(i + 1).map_or(clean.len(), |&e| e as usize);
            for _ in 0..3 {
                let mut d = clean[start..end].to_vec();
                let n = d.len();
                for _ in 0..1 + rng.below(4) {
                    let j = 8 + rng.below(n.saturating_sub(12).max(1));
                    if j < n {
                        // Favour count-like values: 0, 0xff or random.
                        d[j] = match rng.below(3) {
                            0 => 0,
                            1 => 0xff,
                            _ => rng.next_u64() as u8,
                        };
                    }
                }
                PEAK.store(0, Ordering::Relaxed);
                let ok = match format {
                    Format::All => wobble_formats::all::decode_datagram(&d, start as u64, false).is_ok(),
                    Format::Kmall => wobble_formats::kmall::decode_datagram(&d, start as u64).is_ok(),
                    Format::Gsf => gsf.decode(&d, start as u64).is_ok(),
                    Format::Xtf => wobble_formats::xtf::decode_packet(&d, start as u64).is_ok(),
                    other => panic!("{other}: a format this test does not know; add its decoder"),
                };
                let peak = PEAK.load(Ordering::Relaxed);
                assert!(
                    peak <= 8 * n + 4096,
                    "{}: datagram at {start}: allocation {peak} B for a {n} B datagram",
                    path.display()
                );
                decoded += 1;
                if !ok {
                    failed += 1;
                }
            }
        }
    }
    println!("{decoded} damaged datagrams decoded, {failed} rejected with an error");
    assert!(failed > 0 || decoded == 0);
}

#[test]
fn empty_and_tiny_inputs() {
    let _guard = serial();
    for format in [Format::All, Format::Kmall, Format::Gsf, Format::Xtf] {
        for data in [&[][..], &[0u8][..], &[0u8; 7][..], &[0xffu8; 64][..], &[0u8; 64][..]] {
            let out = read(format, data);
            assert!(out.offsets.is_empty(), "{format:?} {data:?}");
            assert!(out.buffer_capacity <= data.len().max(8));
        }
    }
}
