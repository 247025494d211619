//! The segmenter's settings and its counters of odd input.

use serde::{Deserialize, Serialize};

use crate::transforms::bounds::Verdict;

/// Segmentation settings (any left out of a TOML table take their default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmenterConfig {
    /// `ln` probability per frame of entering an action from the background.
    pub enter_log_prob: f64,
    /// `ln` probability per frame of leaving an action for the background.
    pub exit_log_prob: f64,
    /// The shortest segment, as a fraction of the action's shortest training sample.
    pub min_fraction: f64,
    /// Seconds back in the background before a segment is decided.
    pub decision_delay_s: f64,
    /// Seconds inside an action before `onset`.
    pub onset_s: f64,
    /// The longest stretch scored for a segment's style, in seconds (the ring buffer).
    pub max_segment_s: f64,
    /// Emit a `likelihoods` event every this many frames (0: never).
    #[serde(default)]
    pub likelihood_every: u64,
    /// Gaps in frame numbers up to this long (seconds) are bridged with interpolated frames;
    /// longer ones end the open segment and restart the stage.
    #[serde(default = "bridge_default")]
    pub bridge_gap_s: f64,
    /// Beside each action model, decode with a path through each of the action's style
    /// models, reached from the action's path (see [`crate::segment`]).
    #[serde(default = "style_paths_default")]
    pub style_paths: bool,
    /// With style paths: `ln` probability per frame of moving between an action's paths
    /// without ending the segment.
    #[serde(default = "switch_default")]
    pub switch_log_prob: f64,
    /// With style paths: seconds a segment must have lasted in its action's own model before
    /// it may move to a style path.
    #[serde(default = "switch_after_default")]
    pub switch_after_s: f64,
}

fn style_paths_default() -> bool {
    true
}

fn switch_default() -> f64 {
    -200.0
}

fn switch_after_default() -> f64 {
    0.3
}

fn bridge_default() -> f64 {
    0.25
}

impl SegmenterConfig {
    /// These settings with the enter, exit and switch log-probabilities multiplied by `scale`
    /// (a model's [`penalty_scale`](crate::recognizer::Recognizer::penalty_scale)).
    pub fn scaled(mut self, scale: f64) -> SegmenterConfig {
        self.enter_log_prob *= scale;
        self.exit_log_prob *= scale;
        self.switch_log_prob *= scale;
        self
    }
}

impl Default for SegmenterConfig {
    /// Entering costs e^-40 and leaving e^-150 (leaving dearer, so a slow walk is not cut into
    /// pieces at its pauses), chosen on the tuning streams of `tests/segment_stream.rs`;
    /// half the shortest training sample; decisions after 0.3 s; onsets after 0.3 s; gaps up to
    /// 0.25 s bridged.
    fn default() -> Self {
        SegmenterConfig {
            enter_log_prob: -40.0,
            exit_log_prob: -150.0,
            min_fraction: 0.5,
            decision_delay_s: 0.3,
            onset_s: 0.3,
            max_segment_s: 60.0,
            likelihood_every: 0,
            bridge_gap_s: bridge_default(),
            style_paths: style_paths_default(),
            switch_log_prob: switch_default(),
            switch_after_s: switch_after_default(),
        }
    }
}

impl SegmenterConfig {
    /// Every setting out of its range, by its name: ln probabilities negative, durations not
    /// negative (and a style window of at most 10 minutes, since it is held in memory), the
    /// shortest segment a fraction in (0, 10].
    pub fn problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        let mut check = |name: &str, value: f64, ok: bool, rule: &str| {
            if !(ok && value.is_finite()) {
                problems.push(format!("{name} = {value} must be {rule}"));
            }
        };
        for (name, value) in [
            ("enter_log_prob", self.enter_log_prob),
            ("exit_log_prob", self.exit_log_prob),
            ("switch_log_prob", self.switch_log_prob),
        ] {
            check(name, value, value < 0.0, "negative");
        }
        for (name, value) in [
            ("decision_delay_s", self.decision_delay_s),
            ("onset_s", self.onset_s),
            ("bridge_gap_s", self.bridge_gap_s),
            ("switch_after_s", self.switch_after_s),
        ] {
            check(name, value, value >= 0.0, "0 or more seconds");
        }
        let window = self.max_segment_s;
        check(
            "max_segment_s",
            window,
            window > 0.0 && window <= 600.0,
            "in (0, 600] seconds",
        );
        let fraction = self.min_fraction;
        check(
            "min_fraction",
            fraction,
            fraction > 0.0 && fraction <= 10.0,
            "in (0, 10]",
        );
        problems
    }
}

/// What happened to a stream's frames: the one set of counters of the segmenter and of a
/// performer's pipeline (whose `counters` events and `/metrics` samples are these, under the
/// serialised names; `repeated` is the segmenter's alone and is not sent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputCounts {
    /// Frames that reached the pipeline.
    pub received: u64,
    /// Frames dropped before the pipeline because its queue was full.
    pub dropped: u64,
    /// Frames of the wrong length (channels) for the skeleton: dropped.
    #[serde(rename = "wrong_channels")]
    pub wrong_length: u64,
    /// Frames whose number is before the last one seen (late; with the segmenter alone, also
    /// duplicated): dropped.
    pub out_of_order: u64,
    /// Frames numbered the same as the last one taken (counted by the pipeline): dropped.
    pub duplicated: u64,
    /// Gaps too long to bridge: each ended the open segment and restarted the stage.
    pub gaps: u64,
    /// Frames numbered (or timed) far before or after the newest, each of which started a new
    /// stream: the open segment settled, the pipeline started over (`pipeline::stream`).
    pub restarts: u64,
    /// Frames put in by interpolation where frame numbers (or dropped frames) left a short gap.
    pub bridged: u64,
    /// Frames with a NaN or infinite value: dropped (a gap, bridged like a missing frame).
    pub non_finite: u64,
    /// Frames with a value beyond its physical bound (`transforms::bounds`): dropped as
    /// `non_finite` ones are.
    pub out_of_range: u64,
    /// Observations the decoder could not score (a non-finite or overflowing feature or
    /// score): each settled the open segment and restarted the stage, so it never stays stuck.
    pub decoder_resets: u64,
    /// Frames identical to the one before (a frozen source): kept (their velocity is 0).
    #[serde(skip)]
    pub repeated: u64,
}

impl InputCounts {
    /// Whether a frame with `verdict` is dropped; counts it if so.
    pub fn refuses(&mut self, verdict: Verdict) -> bool {
        match verdict {
            Verdict::Fine => return false,
            Verdict::NonFinite => self.non_finite += 1,
            Verdict::OutOfRange => self.out_of_range += 1,
        }
        true
    }
}

impl std::ops::AddAssign for InputCounts {
    /// Adds every counter (a pipeline's own and its segmenter's).
    fn add_assign(&mut self, other: InputCounts) {
        self.received += other.received;
        self.dropped += other.dropped;
        self.wrong_length += other.wrong_length;
        self.out_of_order += other.out_of_order;
        self.duplicated += other.duplicated;
        self.gaps += other.gaps;
        self.restarts += other.restarts;
        self.bridged += other.bridged;
        self.non_finite += other.non_finite;
        self.out_of_range += other.out_of_range;
        self.decoder_resets += other.decoder_resets;
        self.repeated += other.repeated;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_changes_the_three_penalties_and_nothing_else() {
        let d = SegmenterConfig::default();
        let s = d.scaled(0.25);
        assert_eq!(
            (s.enter_log_prob, s.exit_log_prob, s.switch_log_prob),
            (
                d.enter_log_prob / 4.0,
                d.exit_log_prob / 4.0,
                d.switch_log_prob / 4.0
            )
        );
        assert_eq!(s.scaled(4.0), d);
    }
}
