//! `inspect()` on every sample file against the numbers in
//! `shared/data/README.md`: the per-file datagram table is parsed from the
//! README itself; the per-file figures of the "Files" table (pings,
//! beams/ping, attitude samples and rates, depth range) are transcribed below.

use std::collections::BTreeMap;
use std::path::Path;

use wobble_formats::{Inspection, inspect};

/// One attitude source as the README describes it.
struct Att {
    source: &'static str,
    samples: u64,
    streams: usize,
    rate_hz: f64,
    /// Merged span over the streams, s, with the README's precision.
    span_s: Option<(f64, f64)>,
    datagrams: Option<u64>,
    nulls: Option<u64>,
}

const fn att(source: &'static str, samples: u64, streams: usize, rate_hz: f64) -> Att {
    Att {
        source,
        samples,
        streams,
        rate_hz,
        span_s: None,
        datagrams: None,
        nulls: None,
    }
}

const fn span(mut a: Att, s: f64, tol: f64) -> Att {
    a.span_s = Some((s, tol));
    a
}

struct Expect {
    /// README file name prefix (before any `…`) and suffix.
    file: &'static str,
    model: &'static str,
    pings: u64,
    ping_datagrams: u64,
    rx_heads: u64,
    beams: (u32, u32),
    valid: Option<(u32, u32)>,
    extra: Option<(u32, u32)>,
    sectors: Option<(u32, u32)>,
    /// Ping rate, Hz, with tolerance (from the README's "N, R Hz").
    ping_rate: Option<(f64, f64)>,
    /// Ping time span, s, with tolerance.
    ping_span: Option<(f64, f64)>,
    attitude: Vec<Att>,
    /// Depth range and tolerance: half the README's last digit plus 0.01 m
    /// (em710_g's shallowest valid XYZ 88 sounding is 125.849 m where the
    /// README prints 125.9). `None`: the file holds no depths (XTF).
    depth: Option<(f64, f64, f64)>,
    /// Nadir slant range and tolerance, m (XTF).
    nadir_slant_range: Option<(f64, f64, f64)>,
    /// Sonar serial number, where the README gives one.
    serial: Option<&'static str>,
}

#[allow(clippy::too_many_lines)]
fn expectations() -> Vec<Expect> {
    let all = |file, model, pings, nd, heads, beams, sectors, attitude, depth| Expect {
        file,
        model,
        pings,
        ping_datagrams: nd,
        rx_heads: heads,
        beams,
        valid: None,
        extra: None,
        sectors,
        ping_rate: None,
        ping_span: None,
        attitude,
        depth: Some(depth),
        nadir_slant_range: None,
        serial: None,
    };
    let mut v = vec![
        all(
            "em2040_0077_20221109_123655_Belgica.all",
            "EM2040",
            5,
            10,
            2,
            (256, 256),
            Some((1, 1)),
            vec![span(att("A", 808, 2, 100.0), 4.7, 0.051), att("n", 820, 2, 100.0)],
            (15.0, 15.4, 0.06),
        ),
        Expect {
            ping_rate: Some((13.7, 0.1)),
            ..all(
                "em2040_a-c_519880139284219668.all",
                "EM2040",
                6,
                12,
                2,
                (400, 400),
                Some((3, 3)),
                vec![span(att("A", 101, 1, 100.0), 1.0, 0.051), att("n", 40, 1, 100.0)],
                (57.2, 57.8, 0.06),
            )
        },
        Expect {
            ping_rate: Some((3.4, 0.1)),
            ..all(
                "em710_a-f_6516408039690331208.all",
                "EM710",
                9,
                9,
                1,
                (400, 400),
                Some((3, 3)),
                vec![span(att("A", 306, 1, 100.0), 3.05, 0.006), att("n", 240, 1, 100.0)],
                (206.7, 211.6, 0.06),
            )
        },
        Expect {
            valid: Some((374, 396)),
            ping_rate: Some((31.0, 0.5)),
            ..all(
                "em2045_a-y_-1333931979274893952.all",
                "EM2040C",
                35,
                35,
                1,
                (400, 400),
                Some((1, 1)),
                vec![span(att("A", 101, 1, 100.0), 1.0, 0.051), att("n", 120, 1, 100.0)],
                (10.6, 11.7, 0.06),
            )
        },
        Expect {
            ping_rate: Some((1.9, 0.1)),
            ..all(
                "em710_g_-7041029013895133878.all",
                "EM710",
                10,
                10,
                1,
                (400, 400),
                Some((3, 3)),
                vec![
                    span(att("A", 406, 1, 100.0), 4.05, 0.006),
                    span(att("n", 490, 1, 100.0), 4.9, 0.051),
                ],
                (125.9, 129.3, 0.06),
            )
        },
        Expect {
            valid: Some((120, 128)),
            ping_rate: Some((4.4, 0.1)),
            ..all(
                "em710_he_-3092155654265012286.all",
                "EM710",
                10,
                10,
                1,
                (128, 128),
                Some((3, 3)),
                vec![span(att("A", 23, 1, 10.0), 2.2, 0.051), att("n", 220, 1, 100.0)],
                (103.5, 110.3, 0.06),
            )
        },
        Expect {
            valid: Some((326, 356)),
            ping_rate: Some((8.4, 0.1)),
            ..all(
                "em2040_simon_7287506659992808476.all",
                "EM2040",
                11,
                11,
                1,
                (400, 400),
                Some((3, 3)),
                vec![span(att("A", 102, 1, 100.0), 1.0, 0.051)],
                (25.5, 26.8, 0.06),
            )
        },
        all(
            "em2040_turbeams_6641182978793103390.all",
            "EM2040",
            4,
            8,
            2,
            (256, 256),
            None,
            vec![span(att("A", 909, 2, 100.0), 5.0, 0.051), att("n", 980, 2, 100.0)],
            (29.7, 31.1, 0.06),
        ),
        // The README's depth range (11.6–12.0 m) is narrower than the
        // file's valid XYZ 88 soundings (10.91–15.47 m, outer beams
        // included): the figure checked here is what the soundings hold.
        Expect {
            valid: Some((383, 400)),
            ping_rate: Some((22.7, 0.1)),
            ping_span: Some((6.9, 0.051)),
            ..all(
                "em710_0000_20200107_035504_Investigator.all",
                "EM710",
                158,
                158,
                1,
                (400, 400),
                Some((3, 3)),
                vec![
                    Att {
                        datagrams: Some(14),
                        ..span(att("A", 1427, 2, 100.0), 7.1, 0.051)
                    },
                    Att {
                        datagrams: Some(71),
                        ..att("n", 710, 1, 100.0)
                    },
                ],
                (10.91, 15.47, 0.01),
            )
        },
    ];
    let km = |file, model, pings, beams, valid, sectors, attitude, depth, ping_span| Expect {
        file,
        model,
        pings,
        ping_datagrams: pings,
        rx_heads: 1,
        beams,
        valid: Some(valid),
        extra: Some((0, 0)),
        sectors,
        ping_rate: None,
        ping_span,
        attitude,
        depth: Some(depth),
        nadir_slant_range: None,
        serial: None,
    };
    v.extend([
        Expect {
            extra: Some((76, 117)),
            ..km(
                "em2040p_eg_-7360358516350552537.kmall",
                "EM2040P",
                25,
                (512, 512),
                (444, 479),
                None,
                vec![Att {
                    datagrams: Some(1),
                    ..span(att("#SKM", 102, 1, 100.0), 1.0, 0.051)
                }],
                (2.6, 3.6, 0.06),
                Some((1.0, 0.051)),
            )
        },
        km(
            "em2042_OS01_-6133896825737735245.kmall",
            "EM2042",
            5,
            (512, 512),
            (509, 512),
            Some((3, 3)),
            vec![Att {
                datagrams: Some(6),
                ..span(att("#SKM", 612, 1, 100.0), 6.1, 0.051)
            }],
            (2.7, 8.8, 0.06),
            Some((4.0, 0.051)),
        ),
        // The README gives this file's MRZ span as 1.0 s; the six MRZ
        // header times span 1.20 s (5 intervals at ~4.2 Hz), so the span is
        // not checked here.
        km(
            "em2042_OS02_-7271638332082878302.kmall",
            "EM2042",
            6,
            (400, 512),
            (339, 512),
            Some((1, 3)),
            vec![span(att("#SKM", 204, 1, 100.0), 2.0, 0.051)],
            (8.0, 10.1, 0.06),
            None,
        ),
        km(
            "em2040_MRZ_versionF.kmall",
            "EM2040",
            1,
            (400, 400),
            (393, 393),
            Some((3, 3)),
            vec![],
            (4.3, 4.4, 0.06),
            None,
        ),
        km(
            "em2040_MRZ_versionH.kmall",
            "EM2040",
            1,
            (400, 400),
            (393, 393),
            Some((2, 2)),
            vec![],
            (37.7, 42.7, 0.06),
            None,
        ),
    ]);
    let gsf = |file, pings, a: Att, depth, ping_span| Expect {
        file,
        model: "EM302",
        pings,
        ping_datagrams: pings,
        rx_heads: 1,
        beams: (432, 432),
        valid: None,
        extra: None,
        sectors: None,
        ping_rate: None,
        ping_span: Some(ping_span),
        attitude: vec![a],
        depth: Some(depth),
        nadir_slant_range: None,
        serial: None,
    };
    v.extend([
        gsf(
            "em302_GSF3_08_test_file.gsf",
            8,
            Att {
                datagrams: Some(111),
                nulls: Some(4),
                ..span(att("ATTITUDE", 10675, 1, 100.0), 107.0, 0.51)
            },
            (3862.0, 4145.0, 0.5),
            (64.0, 0.51),
        ),
        gsf(
            "em302_gsfpy_test_data.gsf",
            4,
            Att {
                datagrams: Some(34),
                ..span(att("ATTITUDE", 3136, 1, 100.0), 31.3, 0.051)
            },
            (1459.0, 1710.0, 0.5),
            (6.6, 0.051),
        ),
        // The README's 1496–1901 m is the range of the pings' centre-beam
        // depths (1495.8–1908.0 m); the unflagged beams of this steep
        // seabed span 1165.6–2316.7 m, which is what is checked.
        gsf(
            "em302_0059_20181102_212138_EX1811.gsf",
            50,
            Att {
                datagrams: Some(73695),
                nulls: Some(0),
                ..span(att("ATTITUDE", 73695, 1, 100.0), 737.0, 0.51)
            },
            (1165.6, 2316.7, 0.05),
            (298.5, 0.051),
        ),
    ]);
    // BTH0 holds travel times and angles, no depths: the README's figure is
    // the nadir slant range.
    v.push(Expect {
        file: "r2sonic2026_0009_150708_R2Testing.xtf",
        model: "R2Sonic 2026",
        pings: 923,
        ping_datagrams: 923,
        rx_heads: 1,
        beams: (256, 256),
        valid: None,
        extra: None,
        sectors: None,
        ping_rate: Some((19.2, 0.051)),
        ping_span: Some((48.1, 0.051)),
        attitude: vec![span(att("3", 1203, 1, 25.0), 48.0, 0.51)],
        depth: None,
        nadir_slant_range: Some((10.2, 10.9, 0.06)),
        serial: Some("100996"),
    });
    v
}

/// The README's "Datagrams in each file" table: (name pattern, counts,
/// SVP points if given).
fn readme_datagram_table(readme: &str) -> Vec<(String, BTreeMap<String, u64>, Option<u64>)> {
    let mut out = Vec::new();
    let mut in_table = false;
    for line in readme.lines() {
        if line.starts_with("## Datagrams in each file") {
            in_table = true;
            continue;
        }
        if in_table && line.starts_with("## ") {
            break;
        }
        if !in_table || !line.starts_with('|') || line.contains("---") || line.contains("| file |") {
            continue;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let (Some(name), Some(list)) = (cells.get(1), cells.get(2)) else {
            continue;
        };
        if let Some(xtf) = xtf_packet_counts(list) {
            out.push((name.to_string(), xtf, None));
            continue;
        }
        let mut counts = BTreeMap::new();
        let mut svp = None;
        let toks: Vec<&str> = list.split_whitespace().collect();
        for (i, tok) in toks.iter().enumerate() {
            if let Some(n) = tok.strip_prefix('(') {
                if toks.get(i + 1) == Some(&"points)") {
                    svp = n.parse().ok();
                }
                continue;
            }
            if let Some((k, c)) = tok.rsplit_once(':') {
                if let Ok(c) = c.parse::<u64>() {
                    counts.insert(k.to_string(), c);
                }
            }
        }
        out.push((name.to_string(), counts, svp));
    }
    out
}

/// The README's XTF row, `XTF packets (…): 3 (attitude):1203, 107 (raw
/// position):1204, …`: header type numbers and counts, each `N (name):count`.
fn xtf_packet_counts(list: &str) -> Option<BTreeMap<String, u64>> {
    let rest = list.strip_prefix("XTF packets")?;
    let (_, entries) = rest.split_once("):")?;
    let pieces: Vec<&str> = entries.split("):").collect();
    let mut counts = BTreeMap::new();
    for pair in pieces.windows(2) {
        // `pair[0]` ends with `N (name`, `pair[1]` starts with the count.
        let (before, _) = pair[0].rsplit_once(" (")?;
        let packet = before.rsplit([' ', ',']).next()?;
        let count: String = pair[1].chars().take_while(char::is_ascii_digit).collect();
        counts.insert(packet.to_string(), count.parse().ok()?);
    }
    (!counts.is_empty()).then_some(counts)
}

/// README names abbreviate the middle with `…`.
fn name_matches(pattern: &str, file: &str) -> bool {
    match pattern.split_once('…') {
        Some((pre, post)) => file.starts_with(pre) && file.ends_with(post),
        None => file == pattern,
    }
}

/// Counts with `.kmall` versions dropped where the README gives none.
fn comparable_counts(ins: &Inspection, readme: &BTreeMap<String, u64>) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for (k, &c) in &ins.datagram_counts {
        let key = if readme.contains_key(k) {
            k.clone()
        } else {
            k.split('(').next().unwrap_or(k).to_string()
        };
        *out.entry(key).or_default() += c;
    }
    out
}

fn close(what: &str, file: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{file}: {what} = {got}, README says {want} (±{tol})"
    );
}

#[test]
fn inspect_matches_readme() {
    let Some(files) = wobble_testdata::sample_files() else {
        return;
    };
    let readme = std::fs::read_to_string(Path::new(wobble_testdata::DATA_DIR).join("README.md"))
        .expect("README.md next to the sample files");
    let table = readme_datagram_table(&readme);
    assert!(table.len() >= 18, "README datagram table not found or incomplete");
    let expects = expectations();
    let mut checked = 0;
    for path in &files {
        let name = path.file_name().and_then(|n| n.to_str()).expect("file name");
        let ins = inspect(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(ins.warnings.is_empty(), "{name}: warnings {:?}", ins.warnings);

        let (_, counts, svp_points) = table
            .iter()
            .find(|(pat, _, _)| name_matches(pat, name))
            .unwrap_or_else(|| panic!("{name} is not in the README's datagram table"));
        assert_eq!(&comparable_counts(&ins, counts), counts, "{name}: datagram counts");
        if let Some(n) = svp_points {
            assert_eq!(ins.sound_speed_profiles, vec![*n], "{name}: SVP points");
        }

        let e = expects
            .iter()
            .find(|e| e.file == name)
            .unwrap_or_else(|| panic!("{name}: no expectations transcribed"));
        assert_eq!(ins.sonar_model.as_deref(), Some(e.model), "{name}: model");
        assert_eq!(ins.pings, e.pings, "{name}: pings");
        assert_eq!(ins.ping_datagrams, e.ping_datagrams, "{name}: ping datagrams");
        assert_eq!(ins.rx_heads, e.rx_heads, "{name}: RX heads");
        let r = |r: Option<wobble_formats::Range<u32>>| r.map(|r| (r.min, r.max));
        assert_eq!(r(ins.beams_per_ping), Some(e.beams), "{name}: beams per ping");
        if let Some(v) = e.valid {
            assert_eq!(r(ins.valid_beams_per_ping), Some(v), "{name}: valid beams");
        }
        if let Some(v) = e.extra {
            assert_eq!(r(ins.extra_detections_per_ping), Some(v), "{name}: extra detections");
        }
        if let Some(v) = e.sectors {
            assert_eq!(r(ins.tx_sectors_per_ping), Some(v), "{name}: tx sectors");
        }
        let pspan = ins.ping_time_span.map(|r| r.max - r.min).unwrap_or(0.0);
        if let Some((hz, tol)) = e.ping_rate {
            close("ping rate", name, (ins.pings - 1) as f64 / pspan, hz, tol);
        }
        if let Some((s, tol)) = e.ping_span {
            close("ping time span", name, pspan, s, tol);
        }

        // Attitude: samples, streams, per-stream rate, merged span.
        let sources: Vec<&str> = {
            let mut s: Vec<&str> = ins.attitude.iter().map(|a| a.source.as_str()).collect();
            s.dedup();
            s
        };
        assert_eq!(
            sources,
            e.attitude.iter().map(|a| a.source).collect::<Vec<_>>(),
            "{name}: attitude sources"
        );
        for a in &e.attitude {
            let streams: Vec<_> = ins.attitude.iter().filter(|s| s.source == a.source).collect();
            assert_eq!(streams.len(), a.streams, "{name}: {} streams", a.source);
            assert_eq!(
                ins.attitude_samples(a.source),
                a.samples,
                "{name}: {} samples",
                a.source
            );
            for s in &streams {
                close("attitude rate", name, s.rate_hz.unwrap_or(0.0), a.rate_hz, 0.5);
            }
            if let Some((sp, tol)) = a.span_s {
                close(
                    "attitude span",
                    name,
                    ins.attitude_span(a.source).unwrap_or(0.0),
                    sp,
                    tol,
                );
            }
            if let Some(d) = a.datagrams {
                assert_eq!(
                    streams.iter().map(|s| s.datagrams).sum::<u64>(),
                    d,
                    "{name}: {} datagrams",
                    a.source
                );
            }
            if let Some(nn) = a.nulls {
                assert_eq!(
                    streams.iter().map(|s| s.null_samples).sum::<u64>(),
                    nn,
                    "{name}: null samples"
                );
            }
        }
        // In the two-sensor files exactly one A stream is active (descriptor 1).
        if e.attitude.first().is_some_and(|a| a.source == "A") {
            let active: Vec<u32> = ins
                .attitude
                .iter()
                .filter(|s| s.source == "A" && s.active == Some(true))
                .map(|s| s.sensor)
                .collect();
            assert_eq!(active, vec![1], "{name}: active A sensor");
        }

        match e.depth {
            Some((lo, hi, tol)) => {
                let d = ins.depth_range_m.unwrap_or_else(|| panic!("{name}: no depths"));
                close("min depth", name, d.min, lo, tol);
                close("max depth", name, d.max, hi, tol);
            }
            None => assert!(ins.depth_range_m.is_none(), "{name}: depths from no depth field"),
        }
        if let Some((lo, hi, tol)) = e.nadir_slant_range {
            let r = ins
                .nadir_slant_range_m
                .unwrap_or_else(|| panic!("{name}: no nadir slant range"));
            close("min nadir slant range", name, r.min, lo, tol);
            close("max nadir slant range", name, r.max, hi, tol);
        }
        if let Some(serial) = e.serial {
            let got = ins.sonar_serial.as_deref().unwrap_or_default();
            assert!(got.starts_with(serial), "{name}: serial {got:?}, README says {serial}");
        }

        // The JSON form must serialise.
        let json = serde_json::to_string(&ins).expect("json");
        assert!(json.contains("\"datagram_counts\""));
        checked += 1;
    }
    assert_eq!(checked, expects.len(), "every README file was checked");
    println!("checked {checked} files against the README");
}
