//! Where one stream of a performer's frames ends and the next begins.
//!
//! A sender that restarts its numbering (the capture software restarted, `motif replay` run
//! twice into one engine) or one frame numbered far ahead (2³¹ − 1 on a Vicon port) would
//! otherwise leave every later frame "late" for good. A frame far before the newest one of the
//! stream (by more than a short reorder window) or far after it (by more than a bound) starts a
//! new stream instead: the pipeline settles the open segment, starts over and counts a
//! `restart`. The same holds for capture times (OSC bundle timetags), when the sender gives
//! them. Frames late by less than the window are dropped and counted as before, and forward
//! gaps under the bound are bridged or end the segment (`bridge_gap_s`) as before.

/// How far a stream's numbering may move before a frame is taken for the start of a new one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamLimits {
    /// A frame more than this many seconds before the newest (by its number at the input rate,
    /// or by capture time) starts a new stream; a frame less late is a reordered one (dropped,
    /// `out_of_order`).
    pub reorder_window_s: f64,
    /// A frame more than this many seconds after the newest starts a new stream.
    pub max_jump_s: f64,
}

impl Default for StreamLimits {
    /// A quarter of a second of reordering (30 frames at 120 fps); ten minutes ahead.
    fn default() -> Self {
        StreamLimits {
            reorder_window_s: 0.25,
            max_jump_s: 600.0,
        }
    }
}

impl StreamLimits {
    /// What is wrong with the limits, named under `prefix` (e.g. `limits.`).
    pub fn problems(&self, prefix: &str) -> Vec<String> {
        let mut problems = Vec::new();
        if !(f64::MIN_POSITIVE..=60.0).contains(&self.reorder_window_s) {
            problems.push(format!(
                "{prefix}reorder_window_s must be in (0, 60] seconds"
            ));
        }
        if !(self.max_jump_s.is_finite() && self.max_jump_s >= self.reorder_window_s) {
            problems.push(format!(
                "{prefix}max_jump_s must be finite and at least reorder_window_s"
            ));
        }
        problems
    }
}

/// The newest frame of the current stream: its number and capture time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Newest {
    number: Option<u64>,
    time: Option<f64>,
}

impl Newest {
    /// Whether a frame numbered `number` (captured at `time`, if given) starts a new stream,
    /// its numbers counted at `fps`.
    pub fn jumps(&self, limits: &StreamLimits, fps: f64, number: u64, time: Option<f64>) -> bool {
        let by_number = self.number.is_some_and(|newest| {
            let back = newest.saturating_sub(number) as f64 / fps;
            let ahead = number.saturating_sub(newest) as f64 / fps;
            back > limits.reorder_window_s || ahead > limits.max_jump_s
        });
        let by_time = match (self.time, time) {
            (Some(newest), Some(t)) => {
                newest - t > limits.reorder_window_s || t - newest > limits.max_jump_s
            }
            _ => false,
        };
        by_number || by_time
    }

    /// Takes a frame of the current stream into account.
    pub fn note(&mut self, number: u64, time: Option<f64>) {
        self.number = Some(self.number.map_or(number, |n| n.max(number)));
        if let Some(t) = time {
            self.time = Some(self.time.map_or(t, |n| n.max(t)));
        }
    }

    /// Forgets the stream (the next frame starts one).
    pub fn clear(&mut self) {
        *self = Newest::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_far_back_or_far_ahead_start_a_stream_and_reordering_does_not() {
        let limits = StreamLimits::default();
        let mut newest = Newest::default();
        assert!(
            !newest.jumps(&limits, 120.0, 5_000, None),
            "the first frame"
        );
        for n in 0..=1_000 {
            newest.note(n, None);
        }
        // 30 frames at 120 fps is the window: late by it is reordering, by one more a restart.
        assert!(!newest.jumps(&limits, 120.0, 970, None));
        assert!(newest.jumps(&limits, 120.0, 969, None));
        assert!(newest.jumps(&limits, 120.0, 0, None));
        // Ten minutes ahead is a gap; a frame beyond it a new stream.
        assert!(!newest.jumps(&limits, 120.0, 1_000 + 72_000, None));
        assert!(newest.jumps(&limits, 120.0, 1_000 + 72_001, None));
        assert!(newest.jumps(&limits, 120.0, u64::from(u32::MAX), None));
        newest.clear();
        assert!(!newest.jumps(&limits, 120.0, 0, None));
    }

    #[test]
    fn capture_times_that_jump_start_a_stream_though_the_numbers_run_on() {
        let limits = StreamLimits::default();
        let mut newest = Newest::default();
        for n in 0..120 {
            newest.note(n, Some(1_000.0 + n as f64 / 120.0));
        }
        let t = 1_000.0 + 120.0 / 120.0;
        assert!(!newest.jumps(&limits, 120.0, 120, Some(t)));
        assert!(newest.jumps(&limits, 120.0, 120, Some(t - 2.0)));
        assert!(newest.jumps(&limits, 120.0, 120, Some(t + 3_600.0)));
        // A frame without a capture time is judged by its number alone.
        assert!(!newest.jumps(&limits, 120.0, 120, None));
    }

    #[test]
    fn limits_out_of_range_are_named() {
        let bad = StreamLimits {
            reorder_window_s: 0.0,
            max_jump_s: f64::INFINITY,
        };
        let problems = bad.problems("limits.");
        assert_eq!(problems.len(), 2, "{problems:?}");
        assert!(problems[0].contains("limits.reorder_window_s"));
        assert!(StreamLimits::default().problems("limits.").is_empty());
    }
}
