//! Temporary phase timing (WOBBLE_TIMING=1): wall time since the last mark
//! and the resident set, on stderr.

use std::sync::Mutex;
use std::time::Instant;

static LAST: Mutex<Option<Instant>> = Mutex::new(None);

fn status_kib(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l[key.len()..].trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// Prints the phase that just ended.
pub fn mark(label: &str) {
    if std::env::var_os("WOBBLE_TIMING").is_none() {
        return;
    }
    let now = Instant::now();
    let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    let dt = last.map_or(0.0, |t| now.duration_since(t).as_secs_f64());
    *last = Some(now);
    eprintln!(
        "[timing] {label:<40} {dt:7.3} s  rss {:6.1} MB  hwm {:6.1} MB",
        status_kib("VmRSS:") as f64 / 1024.0,
        status_kib("VmHWM:") as f64 / 1024.0
    );
}
