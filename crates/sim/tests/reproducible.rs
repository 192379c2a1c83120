//! Simulations without a seabed seed are what they always were: hashes of
//! their bytes (binary survey, truth.json, true soundings) recorded from the
//! simulator before lines could be placed and before seabed seeds, crest
//! directions and banks existed (the centred line: when lines could first
//! be placed).

use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SonarKind, simulate};
use wobble_survey::binary;

/// FNV-1a, 64 bit: a stable hash (std's `DefaultHasher` may change between
/// Rust releases).
fn fnv1a(bytes: &[u8], mut hash: u64) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

fn fingerprint(config: &SimConfig) -> u64 {
    let sim = simulate(config).expect("simulates");
    let mut h = 0xcbf2_9ce4_8422_2325;
    h = fnv1a(&binary::encode(&sim.survey).expect("encodes"), h);
    h = fnv1a(&serde_json::to_vec(&sim.truth).expect("truth"), h);
    for p in &sim.true_soundings {
        for v in p {
            h = fnv1a(&v.to_le_bytes(), h);
        }
    }
    h
}

fn cases() -> Vec<(&'static str, SimConfig)> {
    let base = SimConfig {
        pings: 12,
        beams: Some(48),
        ..SimConfig::default()
    };
    vec![
        ("default", base.clone()),
        (
            "combined over sand waves and roughness",
            SimConfig {
                seed: 7,
                errors: ErrorParameters::PAPER_COMBINED,
                sand_waves: Some((0.3, 25.0)),
                roughness_m: 0.05,
                heading_deg: 110.0,
                ..base.clone()
            },
        ),
        (
            "centred line on a slope",
            SimConfig {
                seed: 9,
                slope_deg: 3.0,
                line_centre_m: Some((120.0, -40.0)),
                roughness_m: 0.1,
                ..base.clone()
            },
        ),
        (
            "EM1002 with a profile",
            SimConfig {
                seed: 11,
                sonar: SonarKind::Em1002,
                pings: 4,
                svp: true,
                sand_waves: Some((0.5, 60.0)),
                ..base
            },
        ),
    ]
}

#[test]
fn simulations_without_a_seabed_seed_are_unchanged() {
    let expected: [u64; 4] = [
        0x9b9e_f00b_f620_9950,
        0x533c_05f3_ab75_7b4a,
        0x68a8_2a6f_2ced_62de,
        0x38d5_d7db_686e_3466,
    ];
    for ((name, config), e) in cases().iter().zip(expected) {
        let got = fingerprint(config);
        assert_eq!(got, e, "{name}: {got:#018x} instead of {e:#018x}");
    }
}

/// The pings of a line, and the lines of a site, are simulated in parallel:
/// the bytes must not depend on how many threads there are.
#[test]
fn simulations_do_not_depend_on_the_thread_count() {
    let site = wobble_sim::SiteConfig {
        lines: 3,
        pattern: wobble_sim::SitePattern::Star,
        line: SimConfig {
            pings: 70,
            beams: Some(64),
            roughness_m: 0.05,
            sand_waves: Some((0.3, 25.0)),
            errors: ErrorParameters::PAPER_COMBINED,
            ..SimConfig::default()
        },
        ..wobble_sim::SiteConfig::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        pool.install(|| {
            // More pings than one block of the simulator, so that blocks
            // follow one another.
            let mut prints: Vec<u64> = cases()
                .iter()
                .map(|(_, config)| {
                    fingerprint(&SimConfig {
                        pings: 150,
                        ..config.clone()
                    })
                })
                .collect();
            let site = wobble_sim::simulate_site(&site).expect("site");
            let mut h = fnv1a(&serde_json::to_vec(&site.truth).expect("truth"), 0xcbf2_9ce4_8422_2325);
            for line in &site.lines {
                h = fnv1a(&binary::encode(&line.survey).expect("encodes"), h);
                for p in &line.true_soundings {
                    for v in p {
                        h = fnv1a(&v.to_le_bytes(), h);
                    }
                }
            }
            prints.push(h);
            prints
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}
