//! The live engine, wiring only: sources → per-performer pipelines → sinks.
//!
//! ```text
//!  UDP sockets ──(crate::sources::udp: recv)──► Engine (Router): decode, route by performer
//!                                                         │ a ring (ringbuf) each, and a wake
//!                          ┌──────────────────────────────┴─────────────┐
//!                   worker thread: its performers'        worker thread: ...
//!                   Pipelines (crate::pipeline),          (a fixed pool: one per core
//!                   one at a time; restyled frames         unless limits.workers says)
//!                   sent (non-blocking UDP)
//!                          ├── frames to record ──► recorder thread (crate::sinks::recording)
//!                          └────────────── typed events ────────────────┘
//!                                               ▼ bounded queue
//!                     sink thread (crate::sinks::lines): JSON lines, then OSC, MQTT, WebSocket
//! ```
//!
//! Async only at the edge (the sockets, [`run::run`]); every stage in the middle is synchronous, and
//! each performer is held by one worker of a fixed pool ([`pool`]), so the thread count does not
//! grow with the performers. A full performer queue drops the new frame and counts it (the
//! network keeps going); the event queue blocks instead, so no event is ever lost (but poses,
//! which the monitor can miss). [`Engine::finish`] closes the queues: every queued frame is
//! still scored, open segments are emitted, each performer ends with a `counters` event, a
//! `source` event gives the datagram and rejection counts, every recording is written, and the
//! sink is flushed.

pub mod config;
pub mod controls;
mod error;
pub mod markers;
mod plan;
pub mod pool;
mod retire;
pub mod run;
mod skeletons;
mod vicon_in;
mod worker;

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Instant;

use crate::codec::osc::{self, FrameRef, Part, Rejection};
use crate::pipeline::Pipeline;
use crate::pipeline::event::{Event, SourceReport};
use crate::pipeline::input::Input;
use crate::segment::SegmenterConfig;
use crate::sinks::recording::Recordings;
use crate::sinks::{record, restyled, start, ws};
use crate::skeleton::canonical::CanonicalMaps;
use config::EngineConfig;
use crossbeam_channel::{Sender, bounded};
pub use error::EngineError;
use error::load_files;
use ringbuf::traits::{Consumer, Observer, Producer, Split};

/// A performer's queue and how to wake its worker.
struct Handle {
    frames: ringbuf::HeapProd<Input>,
    /// Buffers of frames the worker has taken, to carry the next ones (none allocated once
    /// the queue's worth are going round).
    spare: ringbuf::HeapCons<Vec<f64>>,
    /// Whether it takes `/motif/markers` (else `/motif/frame`).
    markers: bool,
    waker: pool::Waker,
    /// Whether the config names it (then it is never retired).
    declared: bool,
    /// When its last frame arrived (seconds on the engine's clock).
    last: f64,
}

/// What the engine saw, reported at the end.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Datagrams received.
    pub datagrams: u64,
    /// Frames routed to a performer.
    pub frames: u64,
    /// Rejected datagrams or messages, by reason.
    pub rejected: BTreeMap<&'static str, u64>,
    /// Events written.
    pub events: u64,
    /// Receive errors of the source sockets (each read again after it).
    pub source_errors: u64,
    /// Performers retired after `limits.performer_idle_s` without a frame.
    pub retired: u64,
    /// Skeletons taken over the wire that changed a performer's.
    pub skeletons: u64,
}

/// The engine: routes frames to performer pipelines and their events to the sink.
pub struct Engine {
    config: EngineConfig,
    /// What each performer runs, built from the config at start.
    plans: plan::Plans,
    /// By name (hashed with foldhash: every frame looks its performer up, and SipHash's
    /// defence against chosen keys is not needed once `limits.max_performers` bounds them).
    performers: HashMap<String, Handle, foldhash::fast::RandomState>,
    /// The threads that run the performers.
    pool: Option<pool::Pool>,
    events: Option<Sender<Event>>,
    sink: Option<JoinHandle<std::io::Result<u64>>>,
    /// The recorder thread, when `[record]` is set.
    recordings: Option<Recordings>,
    /// Where restyled frames are sent (`restyle.target`, parsed and bound once).
    restyle_target: Option<Arc<restyled::Target>>,
    clock: Instant,
    report: Report,
    /// Counters shared with the HTTP endpoints.
    metrics: Arc<ws::Metrics>,
    /// The WebSocket subscribers, when configured.
    hub: Option<Arc<ws::Hub>>,
    /// The Vicon source's mapper, performer and scratch frame.
    vicon: Option<vicon_in::ViconSource>,
    /// Skeletons performers sent over the wire ([`skeletons`]), by performer.
    wire_skeletons: HashMap<String, crate::skeleton::Skeleton>,
    /// Where style requests go.
    controls: Arc<controls::Controls>,
    /// The recordings' file stems given out so far.
    stems: record::Stems,
}

impl Engine {
    /// An engine for `config` writing JSON lines to `out`. Loads every model and skeleton the
    /// config names and builds the declared performers' pipelines now, so a bad file fails at
    /// start-up, not at the first frame.
    pub fn new(config: EngineConfig, out: Box<dyn Write + Send>) -> Result<Engine, EngineError> {
        let (models, skeletons) = load_files(&config)?;
        let controls = Arc::new(controls::Controls::default());
        let sinks = config
            .sinks(out, &models[&config.defaults.model])
            .map_err(EngineError::Sink)?;
        let started = start::start(sinks, controls.clone()).map_err(EngineError::Sink)?;
        let segmenter = SegmenterConfig {
            likelihood_every: config.output.likelihoods_every,
            ..config.segmenter
        };
        let maps = CanonicalMaps::builtin();
        let plans = plan::Plans::build(&config, &models, &skeletons, &maps, segmenter)?;
        let restyle_target = match &config.restyle {
            Some(r) => restyled::Target::of(r).map_err(EngineError::Sink)?,
            None => None,
        };
        let pool = pool::Pool::new(config.limits.workers)
            .map_err(|e| EngineError::Sink(format!("cannot start the worker threads: {e}")))?;
        let mut engine = Engine {
            config,
            plans,
            performers: HashMap::default(),
            pool: Some(pool),
            events: Some(started.events),
            sink: Some(started.thread),
            recordings: started.recordings,
            restyle_target,
            clock: Instant::now(),
            report: Report::default(),
            metrics: started.metrics,
            hub: started.hub,
            vicon: None,
            wire_skeletons: HashMap::new(),
            controls,
            stems: record::Stems::default(),
        };
        engine.vicon = vicon_in::ViconSource::of(&engine.config, &engine.plans)?;
        let declared: Vec<String> = engine
            .config
            .performers
            .iter()
            .map(|p| p.name.clone())
            .collect();
        for name in declared {
            engine.add_performer(&name)?;
        }
        Ok(engine)
    }

    /// Seconds since the engine started.
    pub fn now(&self) -> f64 {
        self.clock.elapsed().as_secs_f64()
    }

    fn add_performer(&mut self, name: &str) -> Result<(), EngineError> {
        let failed = |message: String| EngineError::Pipeline {
            performer: name.to_string(),
            message,
        };
        let mut plan = self.plans.of(name).clone();
        if let Some(s) = self.wire_skeletons.get(name) {
            plan.skeleton = s.clone();
        }
        let (skeleton, is_markers) = (plan.skeleton.clone(), plan.markers);
        let model_fps = plan.model.preprocess.fps;
        let mut pipeline = Pipeline::new(
            name,
            plan.model,
            plan.skeleton,
            plan.rate,
            plan.segmenter,
            plan.maps,
        )
        .map_err(|e| failed(e.to_string()))?
        .with_stream_limits(self.config.limits.stream())
        .with_value_limits(self.config.limits.values());
        let stem = self.config.record.is_some().then(|| self.stems.claim(name));
        let mut restyled = None;
        if let Some(r) = &self.config.restyle {
            let tap = match (&self.config.record, &mut self.recordings, &stem) {
                (Some(record), Some(recordings), Some(stem)) if r.record => {
                    Some(recordings.open_later(
                        name,
                        record.dir.clone(),
                        format!("{stem}.restyled"),
                        skeleton.clone(),
                    ))
                }
                _ => None,
            };
            restyled = Some(restyled::RestyledOut::new(
                name,
                self.restyle_target.clone(),
                tap,
            ));
            pipeline = pipeline.with_restyle(r.clone());
        }
        if let Some(w) = &self.config.websocket {
            pipeline = pipeline.with_poses(w.pose_fps, self.metrics.pose_subscribers.clone());
        }
        let queue = self.config.limits.queue;
        let (producer, consumer) = ringbuf::HeapRb::<Input>::new(queue).split();
        let (spare_in, spare_out) = ringbuf::HeapRb::<Vec<f64>>::new(queue).split();
        let (control_tx, control_rx) = bounded(controls::CONTROL_QUEUE);
        let events = self
            .events
            .clone()
            .ok_or_else(|| failed("the engine is stopping".into()))?;
        let shared = Arc::new(pool::Shared::default());
        let recorder = self.recorder(name, stem.as_deref(), &skeleton)?;
        let task = worker::Task {
            performer: name.to_string(),
            pipeline,
            frames: consumer,
            spare: spare_in,
            controls: control_rx,
            events,
            outputs: Vec::new(),
            recorder,
            restyled,
            shared: shared.clone(),
            metrics: self.metrics.clone(),
            clock: self.clock,
            report_every_s: self.config.limits.report_every_s,
            model_fps,
            last_report: Instant::now(),
            taken: 0,
            stale: false,
            silence_s: self.config.limits.silence_s,
            unsettled: None,
        };
        let pool = self
            .pool
            .as_mut()
            .ok_or_else(|| failed("the engine is stopping".into()))?;
        let waker = pool.add(task, shared);
        self.controls.register(name, control_tx, waker.clone());
        let declared = self.plans.declares(name);
        let last = self.now();
        self.performers.insert(
            name.to_string(),
            Handle {
                frames: producer,
                spare: spare_out,
                markers: is_markers,
                waker,
                declared,
                last,
            },
        );
        Ok(())
    }

    /// The recording of `name`'s frames into `{stem}.bvh`, when `[record]` is set.
    fn recorder(
        &mut self,
        name: &str,
        stem: Option<&str>,
        skeleton: &crate::skeleton::Skeleton,
    ) -> Result<Option<crate::sinks::recording::Tap>, EngineError> {
        let (Some(r), Some(recordings), Some(stem)) =
            (&self.config.record, &mut self.recordings, stem)
        else {
            return Ok(None);
        };
        let opened =
            record::Recorder::named(&r.dir, stem, skeleton).map_err(|e| EngineError::Record {
                performer: name.to_string(),
                message: e.to_string(),
            })?;
        Ok(Some(recordings.open(name, opened)))
    }

    fn reject(&mut self, r: Rejection) {
        self.count_rejection(r.name());
    }

    fn count_rejection(&mut self, reason: &'static str) {
        *self.report.rejected.entry(reason).or_default() += 1;
        if let Ok(mut m) = self.metrics.rejected.lock() {
            *m.entry(reason).or_default() += 1;
        }
    }

    /// The WebSocket hub, when the config has a `[websocket]` sink.
    pub fn hub(&self) -> Option<Arc<ws::Hub>> {
        self.hub.clone()
    }

    /// Takes one frame: routes it to its performer (created on its first frame).
    pub fn push(&mut self, frame: FrameRef<'_>) {
        if !self.performers.contains_key(frame.performer) {
            if !config::valid_name(frame.performer) {
                self.count_rejection("bad_performer_name");
                return;
            }
            if self.performers.len() >= self.config.limits.max_performers {
                self.count_rejection("too_many_performers");
                return;
            }
            if let Err(e) = self.add_performer(frame.performer) {
                tracing::error!("{e}");
                self.count_rejection("performer_failed");
                return;
            }
        }
        let arrival = self.now();
        let Some(handle) = self.performers.get_mut(frame.performer) else {
            return;
        };
        if handle.markers != frame.markers {
            self.reject(Rejection::WrongKind);
            return;
        }
        // A full queue drops the new frame (checked first, so its values are not copied).
        let pushed = !handle.frames.is_full() && {
            let mut values = handle.spare.try_pop().unwrap_or_default();
            frame.values_into(&mut values);
            let input = Input {
                number: frame.number,
                values,
                capture_time: frame.capture_time,
                arrival,
            };
            handle.frames.try_push(input).is_ok()
        };
        handle.last = arrival;
        if pushed {
            handle.waker.wake();
            self.report.frames += 1;
            self.metrics
                .frames
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        } else {
            handle
                .waker
                .shared()
                .dropped
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }

    /// Takes one datagram from the OSC socket.
    pub fn datagram(&mut self, bytes: &[u8]) {
        self.report.datagrams += 1;
        self.metrics
            .datagrams
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        osc::decode_with(bytes, self.config.limits.max_datagram, |part| match part {
            Part::Rejected(r) => self.reject(r),
            Part::Frame(f) => self.push(f),
            Part::Skeleton(s) => self.wire_skeleton(s),
            Part::Style(s) => {
                if let Err(e) = self.controls.send(s) {
                    tracing::warn!("style request: {e}");
                    self.count_rejection(match e {
                        controls::ControlError::UnknownPerformer(_) => "style_unknown_performer",
                        controls::ControlError::Busy(_) => "style_queue_full",
                    });
                }
            }
        });
    }

    /// Takes one datagram from the Vicon socket: a frame for the Vicon performer.
    pub fn vicon_datagram(&mut self, bytes: &[u8]) {
        self.report.datagrams += 1;
        self.metrics
            .datagrams
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some(mut source) = self.vicon.take() else {
            return;
        };
        match source.read(bytes) {
            Err(reason) => self.count_rejection(reason),
            Ok(frame) => self.push(frame),
        }
        self.vicon = Some(source);
    }

    /// Counts a receive error of the `socket` source (`"osc"` or `"vicon"`); logs the 1st,
    /// 2nd, 4th, 8th... so a storm of them does not flood the log.
    pub fn source_error(&mut self, socket: &str, error: &std::io::Error) {
        self.report.source_errors += 1;
        self.metrics
            .source_errors
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let n = self.report.source_errors;
        if n.is_power_of_two() {
            tracing::warn!("receiving on the {socket} socket: {error} ({n} errors so far)");
        }
    }

    /// The counters of sources and routing so far.
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// The counters the HTTP endpoints report, updated as the engine runs.
    pub fn metrics(&self) -> Arc<ws::Metrics> {
        self.metrics.clone()
    }

    /// Stops: every queued frame is scored, open segments are emitted, each performer writes
    /// its `counters` event, and the sink is flushed. Returns what the engine saw.
    pub fn finish(mut self) -> std::io::Result<Report> {
        let mut names: Vec<String> = self.performers.keys().cloned().collect();
        names.sort();
        for name in names {
            if let Some(h) = self.performers.remove(&name) {
                h.waker.close();
            }
        }
        if let Some(pool) = self.pool.take() {
            pool.stop();
        }
        // Every performer's recordings were finished with it.
        if let Some(recordings) = self.recordings.take() {
            recordings.finish();
        }
        if let Some(events) = self.events.take() {
            let r = &self.report;
            let _ = events.send(Event::Source(SourceReport {
                datagrams: r.datagrams,
                frames: r.frames,
                rejected: r.rejected.clone(),
                source_errors: r.source_errors,
                retired: r.retired,
                skeletons: r.skeletons,
            }));
        }
        if let Some(sink) = self.sink.take() {
            self.report.events = sink.join().unwrap_or(Ok(0))?;
        }
        Ok(self.report.clone())
    }
}
