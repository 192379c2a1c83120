//! `wobble inspect`: what a sonar file holds.

use anyhow::{Context, Result};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;
use wobble_formats::{Inspection, Range, inspect as inspect_file, inspection_json};

/// Arguments of `wobble inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// A Kongsberg .all or .kmall file or a GSF file.
    pub file: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `wobble inspect`.
pub fn inspect(args: InspectArgs) -> Result<()> {
    if !args.file.exists() {
        anyhow::bail!("{}: no such file or directory", args.file.display());
    }
    if args.file.is_dir() {
        anyhow::bail!(
            "{}: is a directory (inspect takes a .all, .kmall or .gsf file)",
            args.file.display()
        );
    }
    let ins = inspect_file(&args.file).with_context(|| format!("inspecting {}", args.file.display()))?;
    if args.json {
        println!("{}", inspection_json(&ins));
    } else {
        print!("{}", render(&ins));
    }
    Ok(())
}

fn range_u32(r: Option<Range<u32>>) -> String {
    match r {
        Some(r) if r.min == r.max => r.min.to_string(),
        Some(r) => format!("{}–{}", r.min, r.max),
        None => "–".into(),
    }
}

/// UTC date and time of `t` seconds since 1970 (`yyyy-mm-dd hh:mm:ss.sss`).
fn utc(t: f64) -> String {
    if !t.is_finite() {
        return "?".into();
    }
    let days = (t / 86_400.0).floor();
    let secs = t - days * 86_400.0;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    let h = (secs / 3600.0).floor();
    let mi = ((secs - h * 3600.0) / 60.0).floor();
    let s = secs - h * 3600.0 - mi * 60.0;
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02}:{s:06.3}", h as u32, mi as u32)
}

/// The human-readable summary.
pub fn render(ins: &Inspection) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", ins.path);
    let _ = writeln!(
        o,
        "  format      {} ({} bytes), sonar {}{}",
        ins.format,
        ins.file_size,
        ins.sonar_model.as_deref().unwrap_or("unknown"),
        ins.sonar_serial
            .as_deref()
            .map_or(String::new(), |s| format!(", serial {s}"))
    );
    let counts: Vec<String> = ins.datagram_counts.iter().map(|(k, v)| format!("{k}:{v}")).collect();
    let _ = writeln!(o, "  datagrams   {}", counts.join(" "));
    let _ = writeln!(
        o,
        "  pings       {} ({} ping datagrams, {} RX head{})",
        ins.pings,
        ins.ping_datagrams,
        ins.rx_heads,
        if ins.rx_heads == 1 { "" } else { "s" }
    );
    let _ = writeln!(
        o,
        "  beams/ping  {} ({} valid), tx sectors {}",
        range_u32(ins.beams_per_ping),
        range_u32(ins.valid_beams_per_ping),
        range_u32(ins.tx_sectors_per_ping)
    );
    if ins.extra_detections > 0 {
        let _ = writeln!(
            o,
            "  extra       {} extra detections ({} per ping)",
            ins.extra_detections,
            range_u32(ins.extra_detections_per_ping)
        );
    }
    if ins.attitude.is_empty() {
        let _ = writeln!(o, "  attitude    none");
    }
    for s in &ins.attitude {
        let active = match s.active {
            Some(true) => ", active",
            Some(false) => ", not active",
            None => "",
        };
        let nulls = if s.null_samples > 0 {
            format!(", {} null", s.null_samples)
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "  attitude    {} sensor {}{active}: {} samples in {} datagrams{nulls}, {} Hz, {} s",
            s.source,
            s.sensor,
            s.samples,
            s.datagrams,
            s.rate_hz.map_or("?".into(), |r| format!("{r:.1}")),
            s.span_s.map_or("?".into(), |r| format!("{r:.2}")),
        );
    }
    if !ins.sound_speed_profiles.is_empty() {
        let points: Vec<String> = ins.sound_speed_profiles.iter().map(u64::to_string).collect();
        let _ = writeln!(o, "  profiles    {} ({} points)", points.len(), points.join(", "));
    }
    if let Some(t) = ins.time_span {
        let _ = writeln!(
            o,
            "  time        {} – {} UTC ({:.2} s)",
            utc(t.min),
            utc(t.max),
            t.max - t.min
        );
    }
    if let Some(t) = ins.ping_time_span {
        let _ = writeln!(
            o,
            "  ping time   {:.2} s from the first to the last ping{}",
            t.max - t.min,
            if ins.pings > 1 && t.max > t.min {
                format!(", {:.1} pings/s", (ins.pings - 1) as f64 / (t.max - t.min))
            } else {
                String::new()
            }
        );
    }
    match ins.depth_range_m {
        Some(d) => {
            let _ = writeln!(o, "  depth       {:.2}–{:.2} m below the water line", d.min, d.max);
        }
        None => {
            let _ = writeln!(o, "  depth       –");
        }
    }
    if let Some(r) = ins.nadir_slant_range_m {
        let _ = writeln!(
            o,
            "  nadir range {:.2}–{:.2} m slant range at the array's nadir",
            r.min, r.max
        );
    }
    for w in &ins.warnings {
        let _ = writeln!(o, "  warning     {w}");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::utc;

    #[test]
    fn utc_formats_dates() {
        assert_eq!(utc(0.0), "1970-01-01 00:00:00.000");
        assert_eq!(utc(951_868_801.5), "2000-03-01 00:00:01.500");
    }
}
