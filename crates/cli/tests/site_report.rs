//! `wobble report L1 L2 --calibration site.json` through the binary: a
//! simulated reciprocal pair over sand waves, calibrated with the shared
//! seabed surface, reported as a site.

mod common;

use common::{json, ok, refused, wobble};

#[test]
fn a_site_report_shows_the_residuals_about_the_shared_surface_fall() {
    let tmp = tempfile::tempdir().expect("tmp");
    let site = tmp.path().join("site");
    let s = site.to_str().expect("utf8");
    ok(&[
        "simulate-site",
        s,
        "--lines",
        "2",
        "--pings",
        "200",
        "--sand-waves",
        "0.3,25,100",
        "--roughness-m",
        "0.05",
    ]);
    let (l1, l2) = (site.join("line1"), site.join("line2"));
    let (l1, l2) = (l1.to_str().expect("utf8"), l2.to_str().expect("utf8"));
    let cal = tmp.path().join("cal.json");
    let c = cal.to_str().expect("utf8");
    let run = wobble(&["calibrate", l1, l2, "--joint", "--quiet", "--timings", "--out", c]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(json(&cal)["seabed_surface"]["kind"], "shared_grid");
    // `--timings`: each stage on a line of its own, in the order run.
    let timings = String::from_utf8_lossy(&run.stderr);
    let stages = [
        "reading the inputs",
        "selecting and preparing each line's soundings",
        "a plane per line first",
        "laying out the shared seabed surface",
        "refining the whole site",
        "σ, the RMS before and the relief",
        "in all",
    ];
    let at: Vec<usize> = stages
        .iter()
        .map(|s| timings.find(s).unwrap_or_else(|| panic!("{s} missing: {timings}")))
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{timings}");

    let out_dir = tmp.path().join("report");
    let o = out_dir.to_str().expect("utf8");
    let stdout = ok(&["report", l1, l2, "--calibration", c, "--out", o]);
    assert!(stdout.contains("site of 2 lines"), "{stdout}");
    assert!(stdout.contains("RMS about the surface"), "{stdout}");
    for name in [
        "report.html",
        "site_surface.png",
        "site_surface.tif",
        "site_residual_maps.png",
        "site_residuals.svg",
        "site_summary.json",
        "line1_relief_compare.png",
        "line2_relief_compare.png",
    ] {
        let p = out_dir.join(name);
        assert!(p.is_file() && p.metadata().expect("meta").len() > 0, "{name} missing");
    }
    let png = std::fs::read(out_dir.join("site_surface.png")).expect("png");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let summary = json(&out_dir.join("site_summary.json"));
    let before = summary["rms_before_m"].as_f64().expect("before");
    let after = summary["rms_after_m"].as_f64().expect("after");
    assert!(after < before, "RMS about the surface {before} → {after}");
    for line in summary["lines"].as_array().expect("lines") {
        assert!(line["rms_after_m"].as_f64() < line["rms_before_m"].as_f64(), "{line}");
    }
    // The recorded surface is the one rebuilt.
    let recorded = json(&cal);
    assert_eq!(summary["cell_m"], recorded["seabed_surface"]["cell_m"]);
    assert_eq!(summary["smoothing_m"], recorded["seabed_surface"]["smoothing_m"]);
    let html = std::fs::read_to_string(out_dir.join("report.html")).expect("html");
    // Four maps embedded, the residual histogram inline as SVG.
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 4);
    assert_eq!(html.matches("<svg ").count(), 1);
    assert!(html.contains("line1") && html.contains("line2"));

    // The same command twice gives the same files.
    let again = tmp.path().join("again");
    ok(&[
        "report",
        l1,
        l2,
        "--calibration",
        c,
        "--out",
        again.to_str().expect("utf8"),
    ]);
    for name in ["site_surface.png", "site_residual_maps.png", "site_summary.json"] {
        assert_eq!(
            std::fs::read(out_dir.join(name)).expect("first"),
            std::fs::read(again.join(name)).expect("second"),
            "{name} differs"
        );
    }

    // Refusals name what is wrong and write nothing.
    let bad = tmp.path().join("bad");
    let b = bad.to_str().expect("utf8");
    let missing = site.join("line9");
    refused(
        &[
            "report",
            l1,
            missing.to_str().expect("utf8"),
            "--calibration",
            c,
            "--out",
            b,
        ],
        "line9",
    );
    refused(
        &["report", l1, l2, "--calibration", c, "--truth", c, "--out", b],
        "--truth",
    );
    let mut broken = recorded.clone();
    broken["seabed_surface"]["smoothing_m"] = serde_json::json!(-1.0);
    let broken_path = tmp.path().join("broken.json");
    std::fs::write(&broken_path, broken.to_string()).expect("write");
    refused(
        &[
            "report",
            l1,
            l2,
            "--calibration",
            broken_path.to_str().expect("utf8"),
            "--out",
            b,
        ],
        "broken.json",
    );
    assert!(!bad.exists());
}
