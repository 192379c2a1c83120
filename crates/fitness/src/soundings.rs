//! Which soundings an evaluator holds: a sounding named by its ping and
//! beam, and a list of them kept as runs of consecutive beams.

use serde::{Deserialize, Serialize};

/// A sounding: index of its ping in `survey.pings()` and of the beam in
/// that ping's `beams`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SoundingIndex {
    /// Ping position in the survey.
    pub ping: u32,
    /// Beam position in the ping.
    pub beam: u32,
}

/// A list of soundings kept as runs of consecutive beams of one ping, in
/// the order they were pushed: what an evaluator stores instead of one
/// [`SoundingIndex`] per sounding (a selection of whole swaths is a few
/// runs per ping, so 16 bytes per run instead of 8 per sounding).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SoundingRuns {
    runs: Vec<Run>,
    len: usize,
}

/// `count` soundings from `(ping, first_beam)` on, the first at list
/// position `offset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    ping: u32,
    first_beam: u32,
    offset: usize,
}

impl SoundingRuns {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `s`, extending the last run when `s` is its next beam.
    pub fn push(&mut self, s: SoundingIndex) {
        if let Some(last) = self.runs.last() {
            let count = self.len - last.offset;
            if last.ping == s.ping && u64::from(last.first_beam) + count as u64 == u64::from(s.beam) {
                self.len += 1;
                return;
            }
        }
        self.runs.push(Run {
            ping: s.ping,
            first_beam: s.beam,
            offset: self.len,
        });
        self.len += 1;
    }

    /// Number of soundings.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of runs.
    pub fn run_count(&self) -> usize {
        self.runs.len()
    }

    /// The sounding at list position `i`.
    pub fn get(&self, i: usize) -> Option<SoundingIndex> {
        if i >= self.len {
            return None;
        }
        let r = self.runs[self.runs.partition_point(|r| r.offset <= i) - 1];
        Some(SoundingIndex {
            ping: r.ping,
            beam: r.first_beam + (i - r.offset) as u32,
        })
    }

    /// The soundings in order.
    pub fn iter(&self) -> impl Iterator<Item = SoundingIndex> + '_ {
        self.runs.iter().enumerate().flat_map(move |(k, r)| {
            let end = self.runs.get(k + 1).map_or(self.len, |n| n.offset);
            (0..(end - r.offset) as u32).map(move |j| SoundingIndex {
                ping: r.ping,
                beam: r.first_beam + j,
            })
        })
    }

    /// The soundings as a plain list.
    pub fn to_vec(&self) -> Vec<SoundingIndex> {
        self.iter().collect()
    }

    /// Heap bytes held (16 per run).
    pub fn heap_bytes(&self) -> usize {
        self.runs.capacity() * std::mem::size_of::<Run>()
    }

    /// Releases spare capacity.
    pub fn shrink_to_fit(&mut self) {
        self.runs.shrink_to_fit();
    }
}

impl FromIterator<SoundingIndex> for SoundingRuns {
    fn from_iter<I: IntoIterator<Item = SoundingIndex>>(iter: I) -> Self {
        let mut runs = Self::new();
        for s in iter {
            runs.push(s);
        }
        runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Runs hold exactly the soundings pushed, in order, at any position.
        #[test]
        fn sounding_runs_equal_the_plain_list(raw in proptest::collection::vec((0u32..4, 0u32..6), 0..200)) {
            let plain: Vec<SoundingIndex> = raw.iter().map(|&(ping, beam)| SoundingIndex { ping, beam }).collect();
            let runs: SoundingRuns = plain.iter().copied().collect();
            prop_assert_eq!(runs.len(), plain.len());
            prop_assert_eq!(runs.to_vec(), plain.clone());
            for (i, s) in plain.iter().enumerate() {
                prop_assert_eq!(runs.get(i), Some(*s));
            }
            prop_assert_eq!(runs.get(plain.len()), None);
            prop_assert!(runs.run_count() <= plain.len());
        }
    }

    #[test]
    fn consecutive_beams_of_a_ping_are_one_run() {
        let runs: SoundingRuns = (0..3)
            .flat_map(|ping| (5..250).map(move |beam| SoundingIndex { ping, beam }))
            .collect();
        assert_eq!(runs.run_count(), 3);
        assert_eq!(runs.len(), 735);
        assert_eq!(runs.get(245), Some(SoundingIndex { ping: 1, beam: 5 }));
        assert_eq!(runs.get(244), Some(SoundingIndex { ping: 0, beam: 249 }));
    }
}
