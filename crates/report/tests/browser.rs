//! report.html as a reader sees it: rendered by headless Chromium, and the
//! screenshot looked at. The page must not be blank; it holds six figures
//! (three relief maps, three charts) in their frames; each chart has dark
//! text and axes along its edges and both series colours in its plot, so a
//! chart the browser cannot draw fails. A copy of the page whose charts'
//! series the browser cannot draw must fail the same checks, so the checks
//! can fail.
//!
//! Needs `/usr/bin/chromium` (Debian's `chromium` package). Without it the
//! test says it is skipped, except under CI (`CI=true`), where it fails.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use wobble_calibrate::{CalibrationConfig, CorrectedSounding, apply_calibration, calibrate};
use wobble_motion::ErrorParameters;
use wobble_report::{KeyedSounding, ReportInput, ReportOptions, write_report};
use wobble_sim::{SimConfig, simulate};

const CHROMIUM: &str = "/usr/bin/chromium";
/// Window of the screenshot, px: as wide as a laptop's browser, and tall
/// enough for the whole page.
const WINDOW: (u32, u32) = (1200, 9000);
/// The colours of "before" and "after" in every chart.
const BEFORE: [u8; 3] = [200, 40, 30];
const AFTER: [u8; 3] = [30, 80, 200];
/// The 1 px frame the page's style sheet draws around every figure.
const FRAME: [u8; 3] = [221, 221, 221];

fn keyed(s: &[CorrectedSounding]) -> Vec<KeyedSounding> {
    s.iter()
        .map(|s| KeyedSounding {
            ping: s.ping,
            beam: s.beam,
            north_m: s.north_m,
            east_m: s.east_m,
            depth_m: s.depth_m,
        })
        .collect()
}

/// A simulated line with the combined errors, calibrated, as the report's
/// other tests make it.
fn input() -> ReportInput {
    let sim = simulate(&SimConfig {
        pings: 150,
        errors: ErrorParameters::PAPER_COMBINED,
        seed: 7,
        ..SimConfig::default()
    })
    .expect("simulates");
    let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
    let (before, _) = apply_calibration(&sim.survey, &ErrorParameters::NONE);
    let (after, _) = apply_calibration(&sim.survey, &cal.parameters);
    let truth: Vec<f64> = sim.true_soundings.iter().map(|p| p[2]).collect();
    let mut input =
        ReportInput::from_survey(&sim.survey, &keyed(&before), &keyed(&after), Some(&truth)).expect("input");
    input.set_calibration(&cal.to_document());
    input.title = "browser test".into();
    input
}

/// An RGB screenshot.
struct Shot {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Shot {
    fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let k = 3 * (y * self.width + x);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }
}

fn decode(path: &Path) -> Shot {
    let bytes = std::fs::read(path).expect("screenshot");
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let channels = info.color_type.samples();
    let (width, height) = (info.width as usize, info.height as usize);
    let rgb = buf[..width * height * channels]
        .chunks(channels)
        .flat_map(|p| if channels >= 3 { [p[0], p[1], p[2]] } else { [p[0]; 3] })
        .collect();
    Shot { width, height, rgb }
}

/// Renders `page` with headless Chromium (a fresh profile, nothing fetched)
/// into a PNG in `dir`.
fn screenshot(page: &Path, dir: &Path, name: &str) -> Shot {
    let profile = tempfile::tempdir_in(dir).expect("profile dir");
    let png = dir.join(format!("{name}.png"));
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("--window-size={},{}", WINDOW.0, WINDOW.1))
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts chromium");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waits for chromium") {
            break status;
        }
        if start.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("chromium did not finish within 180 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut stderr = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut stderr);
    }
    assert!(
        status.success() && png.is_file(),
        "chromium failed ({status}): {stderr}"
    );
    decode(&png)
}

fn near(p: [u8; 3], c: [u8; 3], tolerance: u8) -> bool {
    p.iter().zip(&c).all(|(a, b)| a.abs_diff(*b) <= tolerance)
}

fn dark(p: [u8; 3]) -> bool {
    p.iter().all(|&v| v < 90)
}

/// A rectangle of the screenshot: left, top, right, bottom (exclusive).
#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

impl Rect {
    fn count(&self, shot: &Shot, f: impl Fn([u8; 3]) -> bool) -> usize {
        (self.y0..self.y1)
            .flat_map(|y| (self.x0..self.x1).map(move |x| (x, y)))
            .filter(|&(x, y)| f(shot.pixel(x, y)))
            .count()
    }
}

/// The figures' frames, top to bottom: runs of frame-coloured pixels at
/// least 300 px long mark a frame's top and bottom edges.
fn figure_frames(shot: &Shot) -> Vec<Rect> {
    let mut edges: Vec<(usize, usize, usize)> = Vec::new(); // (row, x0, x1)
    for y in 0..shot.height {
        let mut x = 0;
        while x < shot.width {
            if near(shot.pixel(x, y), FRAME, 1) {
                let start = x;
                while x < shot.width && near(shot.pixel(x, y), FRAME, 1) {
                    x += 1;
                }
                if x - start >= 300 {
                    edges.push((y, start, x));
                }
            } else {
                x += 1;
            }
        }
    }
    // A top edge pairs with the next edge of the same span.
    let mut frames = Vec::new();
    let mut used = vec![false; edges.len()];
    for i in 0..edges.len() {
        if used[i] {
            continue;
        }
        let (y, x0, x1) = edges[i];
        if let Some(j) = (i + 1..edges.len())
            .find(|&j| !used[j] && edges[j].0 > y + 50 && edges[j].1.abs_diff(x0) <= 1 && edges[j].2.abs_diff(x1) <= 1)
        {
            used[i] = true;
            used[j] = true;
            frames.push(Rect {
                x0,
                y0: y + 1,
                x1,
                y1: edges[j].0,
            });
        }
    }
    frames.sort_by_key(|r| r.y0);
    frames
}

/// What a reader must see in the screenshot of a report whose figures are
/// `kinds` in page order (`true`: a chart): the errors found, if any.
fn look_at(shot: &Shot, kinds: &[bool]) -> Result<(), String> {
    let page = Rect {
        x0: 0,
        y0: 0,
        x1: shot.width,
        y1: shot.height,
    };
    let inked = page.count(shot, |p| p != [255, 255, 255]);
    if inked * 100 < page.count(shot, |_| true) {
        return Err(format!("the page is almost blank: {inked} pixels not white"));
    }
    let frames = figure_frames(shot);
    if frames.len() != kinds.len() {
        return Err(format!(
            "{} figure frames seen, {} figures on the page: {frames:?}",
            frames.len(),
            kinds.len()
        ));
    }
    let mut errors = Vec::new();
    for (k, (frame, chart)) in frames.iter().zip(kinds).enumerate() {
        let (w, h) = (frame.x1 - frame.x0, frame.y1 - frame.y0);
        if w < 600 || h < 300 {
            errors.push(format!("figure {k}: only {w} × {h} px"));
            continue;
        }
        if !chart {
            // A relief map: mostly colour, not paper.
            let ink = frame.count(shot, |p| p != [255, 255, 255]);
            if ink * 4 < w * h {
                errors.push(format!("figure {k}: a map with only {ink} of {} pixels drawn", w * h));
            }
            continue;
        }
        // Title along the top, ticks and the x label along the bottom, the
        // y label and ticks along the left: dark text in each strip.
        let strips = [
            (
                "title",
                Rect {
                    y1: frame.y0 + h / 12,
                    ..*frame
                },
            ),
            (
                "x axis",
                Rect {
                    y0: frame.y1 - h / 9,
                    ..*frame
                },
            ),
            (
                "y axis",
                Rect {
                    x1: frame.x0 + w / 12,
                    ..*frame
                },
            ),
        ];
        for (what, strip) in strips {
            let ink = strip.count(shot, dark);
            eprintln!(
                "figure {k} ({w} × {h} px at {}, {}): {ink} dark pixels in the {what} strip",
                frame.x0, frame.y0
            );
            if ink < 150 {
                errors.push(format!("figure {k}: {ink} dark pixels in the {what} strip"));
            }
        }
        for (what, colour) in [("before", BEFORE), ("after", AFTER)] {
            let n = frame.count(shot, |p| near(p, colour, 6));
            eprintln!("figure {k}: {n} pixels of the {what} colour");
            if n < 500 {
                errors.push(format!("figure {k}: {n} pixels of the {what} colour"));
            }
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("; "))
    }
}

/// Whether each `<figure>` of `html`, in order, holds a chart (SVG).
fn figure_kinds(html: &str) -> Vec<bool> {
    html.split("<figure ")
        .skip(1)
        .map(|f| f.split("</figure>").next().unwrap_or("").contains("<svg "))
        .collect()
}

#[test]
fn the_report_renders_in_chromium_with_legible_charts() {
    if !Path::new(CHROMIUM).exists() {
        if std::env::var("CI").is_ok_and(|v| v == "true") {
            panic!("{CHROMIUM} not installed (apt-get install chromium): under CI the browser check must run");
        }
        eprintln!("skipped: {CHROMIUM} not installed (apt-get install chromium)");
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let out: PathBuf = dir.path().join("report");
    write_report(&out, &input(), &ReportOptions::default()).expect("writes the report");
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).expect("html");
    let kinds = figure_kinds(&html);
    assert_eq!(
        kinds,
        [false, true, true, true, false, false],
        "the figures in page order"
    );

    let shot = screenshot(&page, dir.path(), "report");
    assert_eq!((shot.width, shot.height), (WINDOW.0 as usize, WINDOW.1 as usize));
    if let Err(e) = look_at(&shot, &kinds) {
        panic!("report.html as rendered: {e}");
    }

    // The same page with the charts' series (paths and dots) unknown to
    // the browser must fail, on every chart.
    let broken = out.join("broken.html");
    std::fs::write(
        &broken,
        html.replace("<path ", "<broken-path ")
            .replace("<circle ", "<broken-circle "),
    )
    .expect("writes");
    let shot = screenshot(&broken, dir.path(), "broken");
    let e = look_at(&shot, &kinds).expect_err("the checks pass a page whose charts show no data");
    for k in [1, 2, 3] {
        assert!(
            e.contains(&format!("figure {k}: ")),
            "figure {k} passes without its series: {e}"
        );
    }
}
