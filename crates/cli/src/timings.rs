//! `--timings`: the wall and CPU time of each stage of a calibration and
//! the peak resident set at its end, printed to stderr at the end, so that
//! where the time and the memory go can be measured with the command
//! itself.

use std::time::Instant;
use wobble_calibrate::Stage;

/// The stages seen so far and when each began.
pub struct StageTimes {
    marks: Vec<Mark>,
}

/// When a stage began.
struct Mark {
    name: String,
    wall: Instant,
    cpu_s: Option<f64>,
    peak_bytes: Option<u64>,
}

impl Mark {
    fn now(name: &str) -> Self {
        Self {
            name: name.to_owned(),
            wall: Instant::now(),
            cpu_s: cpu_s(),
            peak_bytes: crate::memory::peak_resident_bytes(),
        }
    }
}

/// The process's CPU time (user + system, all threads), s, from
/// `/proc/self/stat`; `None` where there is none. Its fields 14 and 15 are
/// in clock ticks, 100 per second on Linux (`sysconf(_SC_CLK_TCK)`).
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let after_name = &stat[stat.rfind(')')? + 1..];
    let mut fields = after_name.split_whitespace().skip(11);
    let user: f64 = fields.next()?.parse().ok()?;
    let system: f64 = fields.next()?.parse().ok()?;
    Some((user + system) / 100.0)
}

impl StageTimes {
    /// Times from `start` (the command's start); the first stage, until the
    /// calibration's own first, is reading the inputs.
    pub fn new(start: Instant) -> Self {
        Self {
            marks: vec![Mark {
                wall: start,
                cpu_s: Some(0.0),
                ..Mark::now("reading the inputs")
            }],
        }
    }

    /// `stage` begins now (the previous one ends).
    pub fn begin(&mut self, stage: Stage) {
        self.begin_named(stage.describe());
    }

    /// A stage outside the calibration (e.g. writing the document) begins.
    pub fn begin_named(&mut self, name: &str) {
        self.marks.push(Mark::now(name));
    }

    /// Prints each stage's wall and CPU time and the peak resident set at
    /// its end (the stage where it grows is where the peak is), and the
    /// whole, to stderr; a stage run several times (the whole site after
    /// the ladder) is listed each time. The first stage's CPU time is
    /// counted from the process's start, a few milliseconds before the
    /// command's.
    pub fn print(&self) {
        let end = Mark::now("");
        let column = |v: Option<String>| v.unwrap_or_else(|| "-".to_owned());
        eprintln!("{:<10}{:>6} {:>7} {:>8}", "timings:", "wall s", "CPU s", "peak MB");
        let print = |name: &str, began: &Mark, ended: &Mark| {
            let cpu = began.cpu_s.zip(ended.cpu_s).map(|(b, e)| format!("{:.2}", e - b));
            let peak = ended.peak_bytes.map(|p| format!("{:.1}", p as f64 / 1e6));
            eprintln!(
                "{:>16.3} {:>7} {:>8}  {name}",
                (ended.wall - began.wall).as_secs_f64(),
                column(cpu),
                column(peak)
            );
        };
        for (i, began) in self.marks.iter().enumerate() {
            print(&began.name, began, self.marks.get(i + 1).unwrap_or(&end));
        }
        print("in all", &self.marks[0], &end);
    }
}
