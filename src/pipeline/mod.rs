//! One performer's pipeline: frames at the sender's rate in, typed [`Output`]s out.
//!
//! Synchronous and free of I/O (one worker of the engine's pool runs it at a time): rate
//! estimation (for `auto`, [`input`]), gap handling at the input rate, live re-stylisation
//! ([`restyle`]), poses for the monitor ([`pose`]), the stream resampler to the model's rate,
//! and the segmentation stage. [`Pipeline::process`] takes one frame and appends what it gives
//! to a `Vec<Output>` the caller reuses; once warm it allocates nothing (`tests/no_alloc.rs`).
//! Event frame numbers and times are the sender's: a model frame `f` is input frame
//! `round(f · fps_in / fps_model)`.

pub mod event;
pub mod input;
pub mod latency;
pub mod naming;
mod output;
pub mod pose;
pub mod recycle;
pub mod restyle;
mod running;
pub mod stream;

use std::sync::Arc;
use std::sync::atomic::AtomicUsize;

use crate::codec::osc::StyleCommand;
use crate::recognizer::Recognizer;
use crate::restyle::additive::check_live_weight;
use crate::segment::{InputCounts, Segmenter, SegmenterConfig};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;
use crate::transforms::bounds::{Bounds, ValueLimits};
use event::{Counters, Event};
use input::{AUTO_SECONDS, Input, Rate, estimate};
pub use output::{Output, PipelineError, Restyled};
use restyle::LiveRestyleConfig;
use running::Running;
use stream::{Newest, StreamLimits};

/// One performer's pipeline.
pub struct Pipeline {
    name: Arc<str>,
    recognizer: Arc<Recognizer>,
    skeleton: Skeleton,
    maps: CanonicalMaps,
    rate: Rate,
    config: SegmenterConfig,
    pending: Vec<Input>,
    running: Option<Running>,
    /// The input rate of the stream before this one, once one has ended.
    last_fps: Option<f64>,
    /// When a frame starts a new stream, and the newest frame of this one.
    limits: StreamLimits,
    newest: Newest,
    /// The largest magnitudes a frame's values may have, and each channel's.
    value_limits: ValueLimits,
    bounds: Bounds,
    /// Counters of the streams that ended, and this pipeline's own.
    counts: InputCounts,
    /// From each frame's arrival to the end of its processing.
    latencies: latency::Latencies,
    /// `[restyle]`, when re-stylisation is on.
    restyle: Option<LiveRestyleConfig>,
    /// The latest style request applied (or taken before the rate was known): applied again
    /// when a stream starts.
    style: Option<StyleCommand>,
    /// Poses a second for the monitor, and how many subscribers want them.
    poses: Option<(f64, Arc<AtomicUsize>)>,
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
        Segmenter::check(&recognizer, &skeleton, &maps)?;
        let bounds = Bounds::new(&skeleton, ValueLimits::default());
        Ok(Pipeline {
            name: Arc::from(name),
            recognizer,
            skeleton,
            maps,
            rate,
            config,
            pending: Vec::new(),
            running: None,
            last_fps: None,
            limits: StreamLimits::default(),
            newest: Newest::default(),
            value_limits: ValueLimits::default(),
            bounds,
            counts: InputCounts::default(),
            latencies: Default::default(),
            restyle: None,
            style: None,
            poses: None,
        })
    }

    /// Turns live re-stylisation on.
    pub fn with_restyle(mut self, config: LiveRestyleConfig) -> Self {
        if let (Some(from), Some(to)) = (&config.from, &config.to) {
            self.style = Some(StyleCommand {
                performer: self.name.to_string(),
                from: from.clone(),
                to: to.clone(),
                weight: config.weight,
            });
        }
        self.restyle = Some(config);
        self
    }

    /// Uses these limits to tell a new stream from reordered or missing frames.
    pub fn with_stream_limits(mut self, limits: StreamLimits) -> Self {
        self.limits = limits;
        self
    }

    /// Drops (and counts) frames with a value beyond `limits`.
    pub fn with_value_limits(mut self, limits: ValueLimits) -> Self {
        self.value_limits = limits;
        self.bounds.set(limits);
        self
    }

    /// Gives `pose` events at about `fps` while `wanted` counts a subscriber for them.
    pub fn with_poses(mut self, fps: f64, wanted: Arc<AtomicUsize>) -> Self {
        if fps > 0.0 {
            self.poses = Some((fps, wanted));
        }
        self
    }

    /// Takes a style request; answers it with a `style` or `style_refused` event.
    pub fn command(&mut self, command: StyleCommand, out: &mut Vec<Output>) {
        let stage = self.running.as_mut().and_then(|r| r.stage.as_mut());
        let answer = match (stage, &self.restyle) {
            (Some(stage), _) => {
                let answer = stage.command(&self.recognizer, &command);
                if matches!(&answer, Event::Style(a) if a.refused.is_none()) {
                    self.style = Some(command);
                }
                answer
            }
            (None, None) => restyle::answer(
                &self.name,
                &command,
                Err("live re-stylisation is off (the config has no [restyle])".into()),
            ),
            (None, Some(_)) => {
                // Checked now, applied once the rate is known.
                let found = restyle::deltas_for(&self.recognizer, &command.from, &command.to)
                    .and_then(|_| check_live_weight(command.weight).map_err(|e| e.to_string()));
                let applied = found.is_ok();
                let answer = restyle::answer(&self.name, &command, found);
                if applied {
                    self.style = Some(command);
                }
                answer
            }
        };
        out.push(Output::Event(answer));
    }

    /// The counters so far (`dropped` is kept by the caller).
    pub fn counts(&self) -> InputCounts {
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

    /// The input rate, once known (the last stream's while a new one's is being estimated).
    pub fn fps_in(&self) -> Option<f64> {
        self.running.as_ref().map(|r| r.fps_in).or(self.last_fps)
    }

    /// Takes one frame; appends what it gives to `out`.
    pub fn process(&mut self, input: &Input, out: &mut Vec<Output>) {
        self.counts.received += 1;
        if input.values.len() != self.skeleton.channel_count() {
            self.counts.wrong_length += 1;
            return;
        }
        // Before any stage sees it (a gap, bridged like a missing frame).
        if self.counts.refuses(self.bounds.check(&input.values)) {
            return;
        }
        // Until the rate is known, numbers are counted at the fastest rate `auto` takes (the
        // widest window in frames).
        let fps = match (self.fps_in(), self.rate) {
            (Some(f), _) | (None, Rate::Fixed(f)) => f,
            (None, Rate::Auto) => input::SNAP_RATES[input::SNAP_RATES.len() - 1],
        };
        if self
            .newest
            .jumps(&self.limits, fps, input.number, input.capture_time)
        {
            tracing::info!(performer = %self.name, number = input.number, "frame numbering jumped: a new stream");
            self.counts.restarts += 1;
            self.settle(out);
        }
        self.newest.note(input.number, input.capture_time);
        if let Some(run) = &mut self.running {
            run.frame(input, &mut self.counts, out);
            return;
        }
        self.pending.push(input.clone());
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
            self.begin(fps, out);
        }
    }

    fn begin(&mut self, fps: f64, out: &mut Vec<Output>) {
        match self.start(fps) {
            Ok(run) => self.running = Some(run),
            Err(e) => {
                tracing::error!(performer = %self.name, "cannot start at {fps} fps: {e}");
                self.pending.clear();
                return;
            }
        }
        tracing::info!(performer = %self.name, fps, "performer started");
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_by_key(|f| f.number);
        if let Some(run) = &mut self.running {
            for f in &pending {
                run.frame(f, &mut self.counts, out);
            }
        }
    }

    fn start(&mut self, fps_in: f64) -> Result<Running, PipelineError> {
        let stage = self.restyle.as_ref().and_then(|config| {
            let made = self
                .maps
                .resolve(&self.skeleton)
                .map_err(|e| e.to_string())
                .and_then(|map| {
                    restyle::Stage::new(config, &self.name, &self.skeleton, &map, fps_in)
                });
            match made {
                Ok(mut stage) => {
                    if let Some(command) = &self.style
                        && let Event::Style(a) = stage.command(&self.recognizer, command)
                        && let Some(reason) = a.refused
                    {
                        tracing::warn!(performer = %self.name, "{reason}");
                    }
                    Some(stage)
                }
                Err(e) => {
                    tracing::error!(performer = %self.name, "no live re-stylisation: {e}");
                    None
                }
            }
        });
        let restyled = self
            .restyle
            .as_ref()
            .is_some_and(|c| c.target.is_some() || c.record);
        let poses = self.poses.as_ref().map(|(fps, wanted)| {
            pose::PoseStream::new(&self.skeleton, fps_in, *fps, wanted.clone())
        });
        let segmenter = Segmenter::new(&self.recognizer, &self.skeleton, &self.maps, self.config)?
            .with_value_limits(self.value_limits);
        Running::new(
            &self.name,
            &self.skeleton,
            segmenter,
            self.recognizer.preprocess.fps,
            fps_in,
            self.config.bridge_gap_s,
            running::Extras {
                stage,
                restyled,
                poses,
            },
        )
    }

    /// Ends the stream: frames still waiting for a rate are run (at the rate they suggest, or
    /// the model's), an open segment is emitted, and a `counters` event closes the performer
    /// (`dropped`: the frames its queue dropped).
    pub fn finish(&mut self, dropped: u64, out: &mut Vec<Output>) {
        self.settle(out);
        let mut counts = self.counts();
        counts.dropped = dropped;
        out.push(Output::Event(Event::Counters(Counters {
            performer: self.name.clone(),
            fps: self.fps_in(),
            counts,
            latency_us: self.latency_us(),
        })));
    }

    /// Ends the current stream (frames still waiting for a rate are run at the rate they
    /// suggest, or the model's; the open segment is emitted, an open onset cancelled); the next
    /// frame starts a new one, its rate estimated anew under `auto`. Counters are kept. Called
    /// on a jump in the numbering, at the end, and by the engine when a performer falls
    /// silent (`limits.silence_s`).
    pub fn settle(&mut self, out: &mut Vec<Output>) {
        if self.running.is_none() && !self.pending.is_empty() {
            let fps = match self.rate {
                Rate::Fixed(f) => f,
                Rate::Auto => estimate(&self.pending).unwrap_or(self.recognizer.preprocess.fps),
            };
            self.begin(fps, out);
        }
        if let Some(mut run) = self.running.take() {
            run.flush(out);
            self.counts += run.segmenter.input_counts();
            self.last_fps = Some(run.fps_in);
        }
        self.newest.clear();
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
                pipeline.process(&input, &mut Vec::new());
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
