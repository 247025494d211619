//! A performer on a worker: its frames and style requests in, its events out (see
//! [`super::pool`] for how workers take performers' work).

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use crossbeam_channel::{Receiver, Sender};
use ringbuf::traits::{Consumer, Observer, Producer};
use ringbuf::{HeapCons, HeapProd};

use crate::codec::osc::StyleCommand;
use crate::pipeline::event::Event;
use crate::pipeline::input::Input;
use crate::pipeline::{Output, Pipeline};
use crate::sinks::metrics::Metrics;
use crate::sinks::record::Stamp;
use crate::sinks::recording::Tap;
use crate::sinks::restyled::RestyledOut;

/// What the source and the worker share for one performer.
#[derive(Debug, Default)]
pub struct Shared {
    /// Frames dropped at the full ring.
    pub dropped: AtomicU64,
}

/// Everything that runs one performer.
pub(super) struct Task {
    pub performer: String,
    pub pipeline: Pipeline,
    pub frames: HeapCons<Input>,
    /// Where each frame's buffer goes back to the source once taken, to carry a later frame.
    pub spare: HeapProd<Vec<f64>>,
    pub controls: Receiver<StyleCommand>,
    pub events: Sender<Event>,
    /// What the pipeline gave for the frame being taken (reused).
    pub outputs: Vec<Output>,
    /// What the performer sent, to the recorder thread, when recording is on.
    pub recorder: Option<Tap>,
    /// Where restyled frames go, when re-stylisation is on.
    pub restyled: Option<RestyledOut>,
    /// The frames dropped at the full ring (counted by the router).
    pub shared: Arc<Shared>,
    pub metrics: Arc<Metrics>,
    pub clock: Instant,
    pub report_every_s: f64,
    pub model_fps: f64,
    pub last_report: Instant,
    /// Frames taken so far.
    pub taken: u64,
    /// Frames taken since `/metrics` was last brought up to date.
    pub stale: bool,
    /// Seconds without a frame after which the open segment is settled.
    pub silence_s: f64,
    /// The last frame's arrival (seconds on `clock`), while its stream is not yet settled.
    pub unsettled: Option<f64>,
}

/// Sends what the pipeline gave: restyled frames to their target and recording, events to the
/// sink. A pose (for the monitor's figure) never makes the performer wait, and is dropped with
/// the sink behind; every other event waits, so none is lost.
fn deliver(outputs: &mut Vec<Output>, events: &Sender<Event>, restyled: &mut Option<RestyledOut>) {
    for output in outputs.drain(..) {
        match output {
            Output::Event(e @ Event::Pose(_)) => {
                let _ = events.try_send(e);
            }
            Output::Event(e) => {
                let _ = events.send(e);
            }
            Output::Restyled(frame) => {
                if let Some(r) = restyled {
                    r.send(&frame);
                }
            }
        }
    }
}

impl Task {
    /// Takes the style requests waiting, then up to `most` frames; says whether frames are
    /// still waiting.
    pub(super) fn run(&mut self, most: usize) -> bool {
        while let Ok(command) = self.controls.try_recv() {
            self.pipeline.command(command, &mut self.outputs);
            deliver(&mut self.outputs, &self.events, &mut self.restyled);
        }
        for _ in 0..most {
            let Some(input) = self.frames.try_pop() else {
                return false;
            };
            self.frame(input);
        }
        !self.frames.is_empty()
    }

    fn frame(&mut self, input: Input) {
        self.taken += 1;
        if let Some(r) = &mut self.recorder {
            r.push(Stamp::from(&input), &input.values);
        }
        let arrival = input.arrival;
        self.unsettled = Some(arrival);
        self.pipeline.process(&input, &mut self.outputs);
        // Full only if the source has stopped taking them back; then the buffer is freed.
        let _ = self.spare.try_push(input.values);
        deliver(&mut self.outputs, &self.events, &mut self.restyled);
        self.pipeline
            .note_latency(self.clock.elapsed().as_secs_f64() - arrival);
        // The live counters for /metrics, about once a second at 120 fps, and when the
        // stream goes quiet (`idle`).
        self.stale = true;
        if self.taken % 128 == 1 {
            self.refresh();
        }
        if self.report_every_s > 0.0
            && self.last_report.elapsed().as_secs_f64() >= self.report_every_s
        {
            self.last_report = Instant::now();
            let c = self.pipeline.counts();
            tracing::info!(performer = %self.performer, ?c, "counters");
        }
    }

    fn refresh(&mut self) {
        self.stale = false;
        if let Ok(mut map) = self.metrics.performers.lock() {
            let mut c = self.pipeline.counts();
            c.dropped = self.shared.dropped.load(Ordering::Relaxed);
            // The name is copied once, when the performer first appears.
            match map.get_mut(&self.performer) {
                Some(entry) => *entry = c,
                None => {
                    map.insert(self.performer.clone(), c);
                }
            }
        }
    }

    /// Between frames: settles the stream once its performer has been silent for
    /// `silence_s` (a game waiting for the walk's end hears it then, not at shutdown), and
    /// brings `/metrics` up to date with the last frames, if any came since it last was.
    pub(super) fn idle(&mut self) {
        if let Some(last) = self.unsettled
            && self.frames.is_empty()
            && self.clock.elapsed().as_secs_f64() - last >= self.silence_s
        {
            self.unsettled = None;
            self.pipeline.settle(&mut self.outputs);
            deliver(&mut self.outputs, &self.events, &mut self.restyled);
            self.stale = true;
        }
        if self.stale {
            self.refresh();
        }
    }

    /// Ends the pipeline (open segment, `counters`) and the recording.
    pub(super) fn finish(mut self: Box<Self>) {
        let dropped = self.shared.dropped.load(Ordering::Relaxed);
        self.pipeline.finish(dropped, &mut self.outputs);
        deliver(&mut self.outputs, &self.events, &mut self.restyled);
        let fps = self.pipeline.fps_in().unwrap_or(self.model_fps);
        if let Some(r) = &mut self.restyled {
            r.finish(fps);
        }
        if let Some(r) = self.recorder.take() {
            r.finish(fps);
        }
    }
}
