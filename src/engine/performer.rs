//! One performer's pipeline: frames at the sender's rate in, JSON events out.
//!
//! Synchronous (one worker of the pool runs it at a time, [`super::pool`]): rate estimation
//! (for `auto`, [`super::input`]), gap handling at the input rate, the stream resampler to the
//! model's rate, and the segmentation stage. Event frame numbers and times are the sender's: a model frame `f` is
//! input frame `round(f · fps_in / fps_model)`.

use std::sync::Arc;

use serde_json::Value;

use std::path::PathBuf;

use super::config::Rate;
use super::events::{FrameMap, event_json};
pub use super::input::Input;
use super::input::{AUTO_SECONDS, estimate};
use super::latency::Latencies;
use super::metrics::Metrics;
use super::pose::PoseStream;
use super::restyle::{self, LiveRestyleConfig, Stage};
use crate::codec::osc::StyleCommand;
use crate::recognizer::Recognizer;
use crate::segment::{SegmentError, Segmenter, SegmenterConfig};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::gap::GapBridge;
use crate::transforms::resample::{ResampleError, StreamResampler};

/// What happened to a performer's frames: the segmenter's counters type, with the pipeline's
/// own (received, dropped, duplicated) beside them.
pub type PerformerCounts = crate::segment::InputCounts;

/// Why a performer's pipeline cannot be built.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The segmenter cannot run this model on this skeleton.
    #[error(transparent)]
    Segment(#[from] SegmentError),
    /// The rate cannot be resampled.
    #[error(transparent)]
    Resample(#[from] ResampleError),
}

/// The part that runs once the rate is known.
struct Running {
    fps_in: f64,
    /// Live re-stylisation, when configured.
    stage: Option<Stage>,
    resampler: Option<StreamResampler>,
    segmenter: Segmenter,
    last: Option<u64>,
    previous: Vec<f64>,
    /// Fills short gaps in the frame numbers at the input rate.
    bridge: GapBridge,
    /// Model frame number of the resampler's next output.
    out_next: u64,
    /// The resampler's content delay in input frames: a model frame's content is this much
    /// older than its number says, so input frame numbers in events are moved back by it.
    delay_in: f64,
    /// Poses for the monitor, when the engine serves them.
    poses: Option<PoseStream>,
}

/// One performer's pipeline.
pub struct Pipeline {
    name: String,
    recognizer: Arc<Recognizer>,
    skeleton: Skeleton,
    maps: CanonicalMaps,
    rate: Rate,
    config: SegmenterConfig,
    pending: Vec<Input>,
    running: Option<Running>,
    counts: PerformerCounts,
    /// From each frame's arrival to the end of its processing.
    latencies: Latencies,
    /// `[restyle]` and the recording folder, when re-stylisation is on.
    restyle: Option<(LiveRestyleConfig, Option<PathBuf>)>,
    /// The latest style request taken before the rate was known.
    style: Option<StyleCommand>,
    /// Poses a second for the monitor, and the counters that say whether anyone wants them.
    poses: Option<(f64, Arc<Metrics>)>,
}

impl Pipeline {
    /// A pipeline for `name` with this model, skeleton (resolved by `maps`) and rate.
    pub fn new(
        name: &str,
        recognizer: Arc<Recognizer>,
        skeleton: Skeleton,
        rate: Rate,
        config: SegmenterConfig,
        maps: CanonicalMaps,
    ) -> Result<Pipeline, PipelineError> {
        // Fail now, not at the first frame, if the model cannot run on this skeleton.
        Segmenter::new(&recognizer, &skeleton, &maps, config)?;
        Ok(Pipeline {
            name: name.to_string(),
            recognizer,
            skeleton,
            maps,
            rate,
            config,
            pending: Vec::new(),
            running: None,
            counts: PerformerCounts::default(),
            latencies: Latencies::default(),
            restyle: None,
            style: None,
            poses: None,
        })
    }

    /// Turns live re-stylisation on (`record_dir`: where the input is recorded, if it is).
    pub fn with_restyle(mut self, config: LiveRestyleConfig, record_dir: Option<PathBuf>) -> Self {
        if let (Some(from), Some(to)) = (&config.from, &config.to) {
            self.style = Some(StyleCommand {
                performer: self.name.clone(),
                from: from.clone(),
                to: to.clone(),
                weight: config.weight,
            });
        }
        self.restyle = Some((config, record_dir));
        self
    }

    /// Sends `pose` events at about `fps` while `metrics` counts a subscriber for them.
    pub fn with_poses(mut self, fps: f64, metrics: Arc<Metrics>) -> Self {
        if fps > 0.0 {
            self.poses = Some((fps, metrics));
        }
        self
    }

    /// Takes a style request; answers it with a `style` or `style_refused` event.
    pub fn command(&mut self, command: StyleCommand, emit: &mut dyn FnMut(Value)) {
        let stage = self.running.as_mut().and_then(|r| r.stage.as_mut());
        let answer = match (stage, &self.restyle) {
            (Some(stage), _) => stage.command(&self.recognizer, &command),
            (None, None) => restyle::answer(
                &self.name,
                &command,
                Err("live re-stylisation is off (the config has no [restyle])".into()),
            ),
            (None, Some(_)) => {
                // Checked now, applied once the rate is known.
                let found = restyle::deltas_for(&self.recognizer, &command.from, &command.to);
                let answer = restyle::answer(&self.name, &command, found.map(|_| ()));
                if answer["event"] == "style" {
                    self.style = Some(command);
                }
                answer
            }
        };
        emit(answer);
    }

    /// The counters so far (`dropped` is kept by the caller).
    pub fn counts(&self) -> PerformerCounts {
        let mut c = self.counts;
        if let Some(r) = &self.running {
            // The pipeline counts what it drops before the segmenter (and, when it resamples,
            // bridges and non-finite frames); the segmenter what it drops and bridges itself.
            c += r.segmenter.input_counts();
        }
        c
    }

    /// Notes how long a frame took from arrival to the end of its processing.
    pub fn note_latency(&mut self, seconds: f64) {
        self.latencies.note(seconds);
    }

    /// p50, p99 and max of the latencies noted, in microseconds.
    pub fn latency_us(&self) -> Option<[u64; 3]> {
        self.latencies.p50_p99_max()
    }

    /// The input rate, once known.
    pub fn fps_in(&self) -> Option<f64> {
        self.running.as_ref().map(|r| r.fps_in)
    }

    fn start(&mut self, fps_in: f64) -> Result<(), PipelineError> {
        let model_fps = self.recognizer.preprocess.fps;
        let resampler = if (fps_in - model_fps).abs() > 1e-9 {
            Some(StreamResampler::new(&self.skeleton, fps_in, model_fps)?)
        } else {
            None
        };
        let delay_in = resampler
            .as_ref()
            .map_or(0.0, StreamResampler::content_delay_frames);
        let segmenter = Segmenter::new(&self.recognizer, &self.skeleton, &self.maps, self.config)?;
        let channels = self.skeleton.channel_count();
        let stage = match &self.restyle {
            Some((config, dir)) => {
                let made = self
                    .maps
                    .resolve(&self.skeleton)
                    .map_err(|e| e.to_string())
                    .and_then(|map| {
                        Stage::new(
                            config,
                            &self.name,
                            &self.skeleton,
                            &map,
                            fps_in,
                            dir.as_deref(),
                        )
                    });
                match made {
                    Ok(mut stage) => {
                        if let Some(command) = self.style.take() {
                            let answer = stage.command(&self.recognizer, &command);
                            if answer["event"] != "style" {
                                tracing::warn!(performer = %self.name, "{}", answer["reason"]);
                            }
                        }
                        Some(stage)
                    }
                    Err(e) => {
                        tracing::error!(performer = %self.name, "no live re-stylisation: {e}");
                        None
                    }
                }
            }
            None => None,
        };
        self.running = Some(Running {
            fps_in,
            stage,
            resampler,
            segmenter,
            last: None,
            previous: vec![0.0; channels],
            bridge: GapBridge::new(&self.skeleton),
            out_next: 0,
            delay_in,
            poses: self.poses.as_ref().map(|(fps, metrics)| {
                PoseStream::new(&self.skeleton, fps_in, *fps, metrics.clone())
            }),
        });
        Ok(())
    }

    /// Takes one frame; calls `emit` with each event.
    pub fn push(&mut self, input: Input, emit: &mut dyn FnMut(Value)) {
        self.counts.received += 1;
        if input.values.len() != self.skeleton.channel_count() {
            self.counts.wrong_length += 1;
            return;
        }
        if self.running.is_none() {
            self.pending.push(input);
            let ready = match self.rate {
                Rate::Fixed(f) => Some(f),
                Rate::Auto => {
                    let (a, b) = (&self.pending[0], &self.pending[self.pending.len() - 1]);
                    let span = match (a.capture_time, b.capture_time) {
                        (Some(x), Some(y)) => y - x,
                        _ => b.arrival - a.arrival,
                    };
                    (span >= AUTO_SECONDS || self.pending.len() >= 4 * 240)
                        .then(|| estimate(&self.pending))
                        .flatten()
                }
            };
            if let Some(fps) = ready {
                self.begin(fps, emit);
            }
            return;
        }
        self.process(input, emit);
    }

    fn begin(&mut self, fps: f64, emit: &mut dyn FnMut(Value)) {
        if let Err(e) = self.start(fps) {
            tracing::error!(performer = %self.name, "cannot start at {fps} fps: {e}");
            self.pending.clear();
            return;
        }
        tracing::info!(performer = %self.name, fps, "performer started");
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_by_key(|f| f.number);
        for f in pending {
            self.process(f, emit);
        }
    }

    fn process(&mut self, input: Input, emit: &mut dyn FnMut(Value)) {
        let name = self.name.as_str();
        let Some(run) = self.running.as_mut() else {
            return;
        };
        match run.last {
            Some(last) if input.number == last => {
                self.counts.duplicated += 1;
                return;
            }
            Some(last) if input.number < last => {
                self.counts.out_of_order += 1;
                return;
            }
            _ => {}
        }
        if let Some(stage) = &mut run.stage {
            if run.last.is_some_and(|l| {
                (input.number - l - 1) as f64 > self.config.bridge_gap_s * run.fps_in
            }) {
                stage.reset();
            }
            stage.frame(&input, run.segmenter.current_action());
        }
        if let Some(poses) = &mut run.poses {
            // As the other events: the stream's frame over its rate.
            let time = input.number as f64 / run.fps_in;
            let restyled = run.stage.as_ref().map(|s| s.output());
            if let Some(pose) = poses.frame(name, input.number, time, &input.values, restyled) {
                emit(pose);
            }
        }
        let model_fps = self.recognizer.preprocess.fps;
        let fps_in = run.fps_in;
        let frames = FrameMap {
            ratio: fps_in / model_fps,
            delay: run.delay_in,
        };
        let mut out = |s: &Segmenter, e: crate::segment::Event| {
            let mut v = event_json(s, &e, &frames, fps_in);
            if let Value::Object(map) = &mut v {
                map.insert("performer".into(), name.into());
            }
            emit(v);
        };
        let Running {
            resampler,
            segmenter,
            last,
            previous,
            bridge,
            out_next,
            ..
        } = run;
        let Some(resampler) = resampler else {
            // Same rate: the segmenter handles numbering, gaps and bad values itself.
            segmenter.process_numbered(input.number, &input.values, &mut out);
            *last = Some(input.number);
            return;
        };
        if input.values.iter().any(|v| !v.is_finite()) {
            self.counts.non_finite += 1;
            return;
        }
        let ratio = model_fps / fps_in;
        match *last {
            None => *out_next = (input.number as f64 * ratio).round() as u64,
            Some(l) => {
                let gap = input.number - l - 1;
                if gap as f64 > self.config.bridge_gap_s * fps_in {
                    self.counts.gaps += 1;
                    segmenter.flush(&mut out);
                    segmenter.reset();
                    resampler.reset();
                    *out_next = (input.number as f64 * ratio).round() as u64;
                } else {
                    bridge.start(previous);
                    let bridged = &mut self.counts.bridged;
                    bridge.fill(&input.values, gap, |_, missing| {
                        *bridged += 1;
                        resampler.process(missing, |frame| {
                            segmenter.process_numbered(*out_next, frame, &mut out);
                            *out_next += 1;
                        });
                    });
                }
            }
        }
        resampler.process(&input.values, |frame| {
            segmenter.process_numbered(*out_next, frame, &mut out);
            *out_next += 1;
        });
        previous.copy_from_slice(&input.values);
        *last = Some(input.number);
    }

    /// Ends the stream: frames still waiting for a rate are run (at the rate they suggest, or
    /// the model's), an open segment is emitted, and a `counters` event closes the performer.
    pub fn finish(&mut self, dropped: u64, emit: &mut dyn FnMut(Value)) {
        if self.running.is_none() && !self.pending.is_empty() {
            let fps = match self.rate {
                Rate::Fixed(f) => f,
                Rate::Auto => estimate(&self.pending).unwrap_or(self.recognizer.preprocess.fps),
            };
            self.begin(fps, emit);
        }
        let name = self.name.clone();
        if let Some(run) = self.running.as_mut() {
            let model_fps = self.recognizer.preprocess.fps;
            let fps_in = run.fps_in;
            if let Some(stage) = &mut run.stage {
                stage.finish(fps_in);
            }
            let frames = FrameMap {
                ratio: fps_in / model_fps,
                delay: run.delay_in,
            };
            run.segmenter.flush(|s, e| {
                let mut v = event_json(s, &e, &frames, fps_in);
                if let Value::Object(map) = &mut v {
                    map.insert("performer".into(), name.as_str().into());
                }
                emit(v);
            });
        }
        let mut counts = self.counts();
        counts.dropped = dropped;
        let mut v = serde_json::json!({
            "event": "counters", "performer": name, "fps": self.fps_in(),
        });
        if let (Value::Object(map), Ok(Value::Object(c))) = (&mut v, serde_json::to_value(counts)) {
            map.extend(c);
            if let Some([p50, p99, max]) = self.latency_us() {
                map.insert(
                    "latency_us".into(),
                    serde_json::json!({"p50": p50, "p99": p99, "max": max}),
                );
            }
        }
        emit(v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-finite frames are counted at any input rate: at the model's (the segmenter drops
    /// them) and at another (the pipeline drops them before resampling; its count used to be
    /// overwritten by the segmenter's, which never saw them).
    #[test]
    fn non_finite_frames_are_counted_at_every_input_rate() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let model = Arc::new(Recognizer::load(&root.join("models/default.motif")).unwrap());
        let clip =
            crate::clip::Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
                .unwrap();
        for fps in [30.0, 120.0] {
            let mut pipeline = Pipeline::new(
                "p",
                model.clone(),
                clip.skeleton.clone(),
                Rate::Fixed(fps),
                SegmenterConfig::default(),
                CanonicalMaps::builtin(),
            )
            .unwrap();
            let mut sent_nan = 0;
            for (i, frame) in clip.motion.frames().take(200).enumerate() {
                let mut values = frame.to_vec();
                if i % 20 == 7 {
                    values[5] = f64::NAN;
                    sent_nan += 1;
                }
                let input = Input {
                    number: i as u64,
                    values,
                    capture_time: None,
                    arrival: i as f64 / fps,
                };
                pipeline.push(input, &mut |_| {});
            }
            let c = pipeline.counts();
            assert_eq!(
                (c.received, c.non_finite),
                (200, sent_nan),
                "{fps} fps: {c:?}"
            );
        }
    }
}
