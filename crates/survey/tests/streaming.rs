//! The interchange tables are streamed in blocks parsed in parallel: block
//! boundaries anywhere (inside a row, at a line end, inside a CRLF pair),
//! block sizes and thread counts change nothing, errors are the first in
//! file order (a duplicate beam in an earlier block wins over a later
//! error), and on many mutated directories the result and the error are
//! exactly those of the previous whole-text reader (`reference/`).

#![allow(clippy::unwrap_used)]

mod reference;

use std::path::Path;
use wobble_survey::interchange::{ReadOptions, read_survey_dir, read_survey_dir_with};
use wobble_survey::{Installation, Survey, SurveyError};

const INSTALLATION: &str = r#"{
  "format": "wobble-interchange/1",
  "lever_arm_tx_m": [0.5, -0.1, 0.3],
  "lever_arm_rx_m": [0.4, 0.1, 0.3],
  "mount_tx_deg": [0.1, -0.2, 0.3],
  "mount_rx_deg": [-0.15, 0.1, 0.2],
  "ref_below_waterline_m": 0.25,
  "sound_speed_ms": 1500.0
}
"#;

/// Attitude 100.0..=102.0 s at 10 Hz (time t_i at line i + 2).
fn attitude_csv() -> String {
    let mut s = String::from("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    for i in 0..=20 {
        s += &format!("{:.1},{},-0.5,{},0.01\n", 100.0 + i as f64 / 10.0, i % 3, 40 + i);
    }
    s
}

/// Navigation 100.5..=101.5 s at 10 Hz (time t_i at line i + 2).
fn navigation_csv() -> String {
    let mut s = String::from("time_s,north_m,east_m\n");
    for i in 0..=10 {
        s += &format!("{:.1},{},{}\n", 100.5 + i as f64 / 10.0, i, 2 * i);
    }
    s
}

/// `pings` pings of `beams` beams (header at line 1, ping p beam b at line
/// 2 + (p - 1)·beams + b), with a sector column.
fn beams_csv(pings: u64, beams: u32) -> String {
    let mut s = String::from("ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg,sector\n");
    for p in 1..=pings {
        for b in 0..beams {
            let across = -60.0 + 120.0 * f64::from(b) / f64::from(beams.max(2) - 1);
            s += &format!(
                "{p},{b},{:.2},0.0{},{},{across},{}\n",
                100.9 + 0.01 * (p % 50) as f64,
                30 + b % 7,
                0.25 * (p % 3) as f64,
                b % 3
            );
        }
    }
    s
}

const SVP: &str = "depth_m,sound_speed_ms\n0,1500\n10,1495.5\n40,1490\n";

fn put(dir: &Path, name: &str, bytes: impl AsRef<[u8]>) {
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn fixture(beams: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    put(dir.path(), "installation.json", INSTALLATION);
    put(dir.path(), "attitude.csv", attitude_csv());
    put(dir.path(), "navigation.csv", navigation_csv());
    put(dir.path(), "beams.csv", beams);
    dir
}

fn read(dir: &Path, block_bytes: usize) -> Result<Survey, SurveyError> {
    read_survey_dir_with(dir, &ReadOptions { block_bytes })
}

/// What a read gave, comparable: the survey's bits or the error's full
/// `Debug` (variant, path, line, column, message).
fn outcome(result: Result<Survey, SurveyError>) -> Result<Vec<u8>, String> {
    match result {
        Ok(survey) => Ok(wobble_survey::binary::encode(&survey).unwrap()),
        Err(error) => Err(format!("{error:?}")),
    }
}

#[track_caller]
fn assert_bad_field(result: Result<Survey, SurveyError>, line: usize, column: &str) -> String {
    match result {
        Err(SurveyError::BadField {
            line: l,
            column: c,
            message,
            ..
        }) => {
            assert_eq!((l, c.as_str()), (line, column), "{message}");
            message
        }
        other => panic!("expected BadField at line {line}, got {other:?}"),
    }
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

// ---------------------------------------------------------------------------
// Block boundaries

/// Reads `beams` with every block size from 1 byte to past the file's end;
/// every read must give `expected` (if given; else what the default block
/// size gives). Returns how many block sizes put the
/// first block's end inside a row, right after a `\n`, and between a `\r`
/// and its `\n`.
fn every_block_size(beams: &str, expected: Option<&Result<Vec<u8>, String>>) -> [usize; 3] {
    let dir = fixture(beams);
    let default = outcome(read_survey_dir(dir.path()));
    let expected = expected.unwrap_or(&default);
    let bytes = beams.as_bytes();
    let mut kinds = [0; 3];
    for block_bytes in 1..=bytes.len() + 1 {
        let got = outcome(read(dir.path(), block_bytes));
        assert_eq!(&got, expected, "block of {block_bytes} bytes");
        let (before, after) = (bytes.get(block_bytes - 1), bytes.get(block_bytes));
        match (before, after) {
            (Some(b'\r'), Some(b'\n')) => kinds[2] += 1,
            (Some(b'\n'), _) => kinds[1] += 1,
            (Some(_), Some(_)) => kinds[0] += 1,
            _ => {}
        }
    }
    kinds
}

#[test]
fn block_boundaries_inside_rows_at_newlines_and_inside_crlf_pairs() {
    let lf = beams_csv(2, 3);
    let expected = outcome(read_survey_dir(fixture(&lf).path()));
    assert!(expected.is_ok(), "{expected:?}");
    // LF, CRLF, comments and blank lines (CRLF too) before the header and
    // between rows.
    let mut crlf = String::from("# exported\r\n\r\n");
    for (i, line) in lf.lines().enumerate() {
        crlf += line;
        crlf += "\r\n";
        if i == 2 {
            crlf += "# between rows\r\n   \r\n";
        }
    }
    for text in [&lf, &crlf] {
        let kinds = every_block_size(text, Some(&expected));
        assert!(kinds[0] > 0 && kinds[1] > 0, "{kinds:?}");
    }
    let kinds = every_block_size(&crlf, Some(&expected));
    assert!(kinds[2] > 0, "{kinds:?}");
    // The same with an error on the last row: the same error at every size.
    let broken = crlf.replace("2,2,100.92", "2,2,x");
    let error = outcome(read_survey_dir(fixture(&broken).path()));
    assert!(error.as_ref().is_err_and(|e| e.contains("line: 11")), "{error:?}");
    every_block_size(&broken, None);
}

#[test]
fn a_file_without_a_trailing_newline() {
    let text = beams_csv(3, 4);
    let expected = outcome(read_survey_dir(fixture(&text).path()));
    assert!(expected.is_ok());
    let crlf = text.replace('\n', "\r\n");
    let variants = [
        text.trim_end().to_owned(),
        crlf.trim_end().to_owned(),
        format!("{text}# trailing comment"),
        format!("{crlf}\r\n   "),
    ];
    for variant in variants {
        assert!(!variant.ends_with('\n'));
        for block_bytes in [1, 2, 5, 17, 64, 1024, ReadOptions::DEFAULT_BLOCK_BYTES] {
            let dir = fixture(&variant);
            assert_eq!(
                outcome(read(dir.path(), block_bytes)),
                expected,
                "{block_bytes}: {variant:?}"
            );
        }
    }
    // An error on the last, unterminated line names it.
    let broken = format!("{},7", text.trim_end());
    for block_bytes in [1, 7, 64, ReadOptions::DEFAULT_BLOCK_BYTES] {
        let result = read(fixture(&broken).path(), block_bytes);
        assert_bad_field(result, 13, "field 8");
    }
}

#[test]
fn block_sizes_and_thread_counts_give_identical_surveys() {
    let dir = fixture(&beams_csv(40, 50));
    put(dir.path(), "svp.csv", SVP);
    let expected = outcome(read_survey_dir(dir.path()));
    let survey = read_survey_dir(dir.path()).unwrap();
    assert_eq!(survey.beam_count(), 2000);
    assert!(survey.svp().is_some());
    for block_bytes in [64, 1024, ReadOptions::DEFAULT_BLOCK_BYTES] {
        for threads in [1, 2, 3] {
            let got = in_pool(threads, || outcome(read(dir.path(), block_bytes)));
            assert_eq!(got, expected, "{block_bytes} bytes, {threads} threads");
        }
    }
    // And the same as the previous reader.
    let reference = reference::read_survey_dir(dir.path(), survey.installation().clone());
    assert_eq!(outcome(reference), expected);
}

// ---------------------------------------------------------------------------
// Errors in file order across blocks

#[test]
fn a_duplicate_in_an_earlier_block_wins_over_a_later_error() {
    // Ping 1 beams 0..40 at lines 2..=41, ping 2 at 42..=81, ping 3 at 82..=121.
    let text = beams_csv(3, 40);
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    // Line 10 (ping 1 beam 8) repeats line 5's beam (3); line 100 has a bad
    // travel time.
    lines[9] = lines[9].replacen("1,8,", "1,3,", 1);
    lines[99] = lines[99].replacen(",0.03", ",-0.03", 1);
    let text = lines.join("\n") + "\n";
    for block_bytes in [64, 1024, ReadOptions::DEFAULT_BLOCK_BYTES] {
        for threads in [1, 2, 4] {
            let result = in_pool(threads, || read(fixture(&text).path(), block_bytes));
            let message = assert_bad_field(result, 10, "beam");
            assert_eq!(message, "ping 1 beam 3 appears twice (first at line 5)");
        }
    }
    // Without the duplicate, the later error.
    let mut fixed = lines.clone();
    fixed[9] = lines[9].replacen("1,3,", "1,8,", 1);
    let fixed = fixed.join("\n") + "\n";
    for block_bytes in [64, ReadOptions::DEFAULT_BLOCK_BYTES] {
        assert_bad_field(read(fixture(&fixed).path(), block_bytes), 100, "twtt_s");
    }
    // An error before the duplicate wins over it.
    let mut early = lines.clone();
    early[7] = early[7].replacen(",0.03", ",-1.0", 1);
    let early = early.join("\n") + "\n";
    for block_bytes in [64, ReadOptions::DEFAULT_BLOCK_BYTES] {
        assert_bad_field(read(fixture(&early).path(), block_bytes), 8, "twtt_s");
    }
}

#[test]
fn a_duplicate_row_with_a_bad_field_reports_the_duplicate() {
    let text = beams_csv(3, 40);
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    // Line 90 (ping 3 beam 8) is a repeat of ping 3 beam 1 (line 83) and
    // also has a steering angle beyond 90°: the duplicate is checked first.
    lines[89] = lines[89].replacen("3,8,", "3,1,", 1).replacen(",-", ",-95", 1);
    let text = lines.join("\n") + "\n";
    for block_bytes in [1, 64, 1000, ReadOptions::DEFAULT_BLOCK_BYTES] {
        let message = assert_bad_field(read(fixture(&text).path(), block_bytes), 90, "beam");
        assert!(message.contains("(first at line 83)"), "{message}");
    }
    // A bad ping number comes before the duplicate check.
    let mut bad_ping = lines.clone();
    bad_ping[89] = bad_ping[89].replacen("3,1,", "-3,1,", 1);
    let bad_ping = bad_ping.join("\n") + "\n";
    assert_bad_field(read(fixture(&bad_ping).path(), 64), 90, "ping");
}

#[test]
fn a_duplicate_in_a_ping_that_comes_back_later() {
    // Ping 1, then ping 2, then ping 1 again, in different blocks; the
    // repeat is at the last row, a later comment does not shift lines.
    let mut text = beams_csv(2, 30);
    text += "# ping 1 again\n1,30,101.0,0.03,0,0,0\n1,31,101.0,0.03,0,1,0\n1,12,101.0,0.03,0,2,0\n";
    for block_bytes in [16, 64, 333, ReadOptions::DEFAULT_BLOCK_BYTES] {
        let message = assert_bad_field(read(fixture(&text).path(), block_bytes), 65, "beam");
        assert_eq!(message, "ping 1 beam 12 appears twice (first at line 14)");
    }
    let ok = text.replace("1,12,101.0,0.03,0,2,0", "1,32,101.0,0.03,0,2,0");
    let survey = read(fixture(&ok).path(), 64).unwrap();
    let numbers: Vec<u32> = survey.pings()[0].beams.iter().map(|b| b.beam).collect();
    assert_eq!(numbers, (0..33).collect::<Vec<_>>());
}

#[test]
fn invalid_utf8_anywhere_wins_over_an_earlier_error() {
    let text = beams_csv(3, 40);
    let mut bytes = text.replacen("1,2,", "1,x,", 1).into_bytes();
    // Invalid UTF-8 on line 110.
    let at = text.match_indices('\n').nth(108).unwrap().0 + 1;
    bytes.splice(at..at, *b"\xe2\x82");
    let dir = fixture("");
    put(dir.path(), "beams.csv", &bytes);
    let expected = format!("{}: line 110: not valid UTF-8", dir.path().join("beams.csv").display());
    for block_bytes in [1, 64, 1024, ReadOptions::DEFAULT_BLOCK_BYTES] {
        let error = read(dir.path(), block_bytes).unwrap_err();
        assert!(matches!(error, SurveyError::Io { .. }), "{error:?}");
        assert_eq!(error.to_string(), expected);
    }
}

// ---------------------------------------------------------------------------
// The previous reader as the oracle

/// xorshift64*.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() >> 33) as usize % n.max(1)
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const TOKENS: &[&str] = &[
    "",
    "x",
    "nan",
    "inf",
    "-1",
    "1e999",
    "0",
    "-0",
    "1.5",
    "+3",
    " 7 ",
    "4294967296",
    "18446744073709551616",
    "2.0",
    "45",
    "90",
    "-90",
    "101.0",
    "101.2",
    "99",
    "0.03",
    "1",
    "2",
    "3",
    "5",
    "1e-320",
    "0x10",
    "\u{663}",
    "time_s",
    "beam",
    "depth_m",
];

/// One random change to a file's lines (without their `\n`).
fn mutate(rng: &mut Rng, lines: &mut Vec<Vec<u8>>, trailing_newline: &mut bool) {
    let n = lines.len();
    let line = if rng.below(8) == 0 { 0 } else { rng.below(n) };
    match rng.below(15) {
        0..=2 => {
            // Replace a field.
            if let Some(text) = lines.get(line) {
                let mut fields: Vec<Vec<u8>> = text.split(|&b| b == b',').map(<[u8]>::to_vec).collect();
                let k = rng.below(fields.len());
                fields[k] = rng.pick(TOKENS).as_bytes().to_vec();
                lines[line] = fields.join(&b","[..]);
            }
        }
        3 => {
            // Repeat a row later (a duplicate beam, or a time that does not increase).
            if n > 1 {
                let copy = lines[line].clone();
                let to = line + 1 + rng.below(n - line);
                lines.insert(to.min(n), copy);
            }
        }
        4 => {
            if n > 1 {
                lines.remove(line);
            }
        }
        5 => {
            let ignored: &[&[u8]] = &[b"# c", b"", b"   ", b"\t# x", b"\r", b" ,"];
            lines.insert(rng.below(n + 1), rng.pick(ignored).to_vec());
        }
        6 => {
            // A field fewer or more.
            if let Some(text) = lines.get_mut(line) {
                if rng.below(2) == 0 {
                    if let Some(comma) = text.iter().rposition(|&b| b == b',') {
                        text.truncate(comma);
                    }
                } else {
                    text.extend_from_slice(b",9");
                }
            }
        }
        7 => {
            // Invalid UTF-8.
            let bad: &[&[u8]] = &[b"\xff", b"\xc3", b"\xe2\x82", b"\x80"];
            if let Some(text) = lines.get_mut(line) {
                let at = rng.below(text.len() + 1);
                let bad = rng.pick(bad);
                text.splice(at..at, bad.iter().copied());
            }
        }
        8 => {
            // Valid non-ASCII: a letter, whitespace (trimmed), a BOM (not).
            let chars = ["\u{e9}", "\u{a0}", "\u{feff}", "\u{2003}"];
            if let Some(text) = lines.get_mut(line) {
                let at = if rng.below(2) == 0 { 0 } else { text.len() };
                let c = rng.pick(&chars);
                text.splice(at..at, c.bytes());
            }
        }
        9 => {
            if let Some(text) = lines.get_mut(line) {
                text.push(b'\r');
            }
        }
        10 => *trailing_newline = !*trailing_newline,
        11 => {
            let other = rng.below(n);
            lines.swap(line, other);
        }
        12 | 13 => {
            // A small number in the second field (in beams.csv, the beam:
            // duplicates here and there).
            if let Some(text) = lines.get(line) {
                let mut fields: Vec<Vec<u8>> = text.split(|&b| b == b',').map(<[u8]>::to_vec).collect();
                if let Some(field) = fields.get_mut(1) {
                    *field = rng.below(6).to_string().into_bytes();
                }
                lines[line] = fields.join(&b","[..]);
            }
        }
        _ => {
            if let Some(first) = lines.first_mut() {
                first.splice(0..0, *b"\xef\xbb\xbf");
            }
        }
    }
}

/// `text` without its last column (`beams.csv` without `sector`).
fn without_last_column(text: &str) -> String {
    text.lines()
        .map(|line| line.rsplit_once(',').map_or(line, |(head, _)| head).to_owned() + "\n")
        .collect()
}

fn lines_of(text: &str) -> Vec<Vec<u8>> {
    text.lines().map(|l| l.as_bytes().to_vec()).collect()
}

#[test]
fn the_streaming_reader_agrees_with_the_previous_reader_on_mutated_directories() {
    let dir = fixture(&beams_csv(3, 6));
    put(dir.path(), "svp.csv", SVP);
    let installation: Installation = read_survey_dir(dir.path()).unwrap().installation().clone();
    let files = [
        ("beams.csv", beams_csv(3, 6)),
        ("beams.csv", without_last_column(&beams_csv(3, 6))),
        ("attitude.csv", attitude_csv()),
        ("navigation.csv", navigation_csv()),
        ("svp.csv", SVP.to_owned()),
    ];
    let block_sizes = [1, 2, 3, 5, 8, 16, 31, 64, 128, ReadOptions::DEFAULT_BLOCK_BYTES];
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let (mut ok, mut errors) = (0, std::collections::BTreeMap::<String, usize>::new());
    for case in 0..600 {
        // The file to mutate; the others as in the fixture.
        let (name, text) = rng.pick(&files);
        for (other, original) in [
            ("beams.csv", beams_csv(3, 6)),
            ("attitude.csv", attitude_csv()),
            ("navigation.csv", navigation_csv()),
            ("svp.csv", SVP.to_owned()),
        ] {
            put(dir.path(), other, original);
        }
        let mut lines = lines_of(text);
        let mut trailing_newline = true;
        for _ in 0..1 + rng.below(3) {
            mutate(&mut rng, &mut lines, &mut trailing_newline);
        }
        let mut bytes = lines.join(&b"\n"[..]);
        if trailing_newline {
            bytes.push(b'\n');
        }
        if rng.below(20) == 0 {
            bytes.truncate(rng.below(bytes.len() + 1));
        }
        put(dir.path(), name, &bytes);
        let expected = outcome(reference::read_survey_dir(dir.path(), installation.clone()));
        for block_bytes in block_sizes {
            let got = outcome(read(dir.path(), block_bytes));
            assert_eq!(
                got,
                expected,
                "case {case}, {name} with {block_bytes}-byte blocks:\n{}",
                String::from_utf8_lossy(&bytes)
            );
        }
        match expected {
            Ok(_) => ok += 1,
            Err(message) => {
                let kind = message.split([' ', '{', '(']).next().unwrap_or_default().to_owned();
                let kind = if message.contains("appears twice") {
                    "duplicate".into()
                } else if message.contains("not valid UTF-8") {
                    "utf8".into()
                } else {
                    kind
                };
                *errors.entry(kind).or_default() += 1;
            }
        }
    }
    // The mutations reach the successes and every kind of error.
    println!("{ok} surveys read, errors: {errors:?}");
    assert!(ok >= 20, "{ok} {errors:?}");
    for kind in ["BadField", "duplicate", "utf8", "MissingColumn"] {
        assert!(errors.get(kind).is_some_and(|&n| n >= 3), "{kind}: {errors:?}");
    }
}
