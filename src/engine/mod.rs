//! The live engine, wiring only: sources → per-performer pipelines → sinks.
//!
//! ```text
//!  UDP sockets ──(crate::sources::udp: recv)──► Engine (Router): decode, route by performer
//!                                                         │ a ring (ringbuf) each, and a wake
//!                          ┌──────────────────────────────┴─────────────┐
//!                   worker thread: its performers'        worker thread: ...
//!                   Pipelines (crate::pipeline),          (a fixed pool: one per core
//!                   one at a time; restyled frames         unless limits.workers says)
//!                   out and recordings written here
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
//! `source` event gives the datagram and rejection counts, and the sink is flushed.

pub mod config;
pub mod controls;
mod error;
pub mod markers;
pub mod pool;
pub mod run;
mod worker;

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::codec::osc::{self, FrameMessage, Rejection};
use crate::pipeline::Pipeline;
use crate::pipeline::event::{Event, SourceReport};
use crate::pipeline::input::Input;
use crate::recognizer::Recognizer;
use crate::segment::SegmenterConfig;
use crate::sinks::{lines, mqtt, osc_out, record, restyled, ws};
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMaps;
use crate::sources::vicon;
use config::{EngineConfig, Rate};
use crossbeam_channel::{Sender, bounded};
pub use error::EngineError;
use error::load_files;
use ringbuf::traits::{Producer, Split};

/// A performer's queue and how to wake its worker.
struct Handle {
    frames: ringbuf::HeapProd<Input>,
    /// Whether it takes `/motif/markers` (else `/motif/frame`).
    markers: bool,
    waker: pool::Waker,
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
}

/// The engine: routes frames to performer pipelines and their events to the sink.
pub struct Engine {
    config: EngineConfig,
    segmenter: SegmenterConfig,
    models: HashMap<PathBuf, Arc<Recognizer>>,
    skeletons: HashMap<PathBuf, Skeleton>,
    performers: HashMap<String, Handle>,
    /// The threads that run the performers.
    pool: Option<pool::Pool>,
    events: Option<Sender<Event>>,
    sink: Option<JoinHandle<std::io::Result<u64>>>,
    clock: Instant,
    report: Report,
    /// Counters shared with the HTTP endpoints.
    metrics: Arc<ws::Metrics>,
    /// The WebSocket subscribers, when configured.
    hub: Option<Arc<ws::Hub>>,
    /// The Vicon source's mapper, scratch frame and whether its performer takes markers.
    vicon: Option<(vicon::ViconMapper, Vec<f64>, bool)>,
    /// Where style requests go.
    controls: Arc<controls::Controls>,
}

impl Engine {
    /// An engine for `config` writing JSON lines to `out`. Loads every model and skeleton the
    /// config names and builds the declared performers' pipelines now, so a bad file fails at
    /// start-up, not at the first frame.
    pub fn new(config: EngineConfig, out: Box<dyn Write + Send>) -> Result<Engine, EngineError> {
        let (models, skeletons) = load_files(&config)?;
        let (tx, rx) = bounded::<Event>(4096);
        // Checked by the config's validation; a config built in code gets the same error.
        let targets = config
            .output
            .osc
            .iter()
            .enumerate()
            .map(|(i, t)| {
                t.parse::<std::net::SocketAddr>()
                    .map_err(|e| EngineError::Sink(format!("output.osc[{i}] = {t:?}: {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let osc_out = if targets.is_empty() {
            None
        } else {
            Some(
                osc_out::OscOut::new(targets)
                    .map_err(|e| EngineError::Sink(format!("output.osc: {e}")))?,
            )
        };
        let mqtt_stats = config
            .mqtt
            .as_ref()
            .map(|_| Arc::new(mqtt::MqttStats::default()));
        let mqtt_out = match (&config.mqtt, &mqtt_stats) {
            (Some(m), Some(stats)) => {
                Some(mqtt::MqttOut::start(m, stats.clone()).map_err(EngineError::Sink)?)
            }
            _ => None,
        };
        let metrics = Arc::new(ws::Metrics {
            mqtt: mqtt_stats,
            ..ws::Metrics::default()
        });
        let controls = Arc::new(controls::Controls::default());
        let hub = config.websocket.as_ref().map(|w| {
            Arc::new(
                ws::Hub::new(
                    w.queue,
                    w.max_subscribers,
                    ws::classes(&models[&config.defaults.model]),
                    metrics.clone(),
                )
                .with_send_timeout(Duration::from_secs_f64(w.send_timeout_s))
                .with_controls(controls.clone())
                .with_restyle(config.restyle.is_some()),
            )
        });
        let sink_hub = hub.clone();
        let sink_metrics = metrics.clone();
        let sink = std::thread::Builder::new()
            .name("motif-sink".into())
            .spawn(move || lines::write_lines(rx, out, osc_out, mqtt_out, sink_hub, sink_metrics))
            .map_err(|e| EngineError::Sink(format!("cannot start the sink thread: {e}")))?;
        let segmenter = SegmenterConfig {
            likelihood_every: config.output.likelihoods_every,
            ..config.segmenter
        };
        let pool = pool::Pool::new(config.limits.workers)
            .map_err(|e| EngineError::Sink(format!("cannot start the worker threads: {e}")))?;
        let mut engine = Engine {
            config,
            segmenter,
            models,
            skeletons,
            performers: HashMap::new(),
            pool: Some(pool),
            events: Some(tx),
            sink: Some(sink),
            clock: Instant::now(),
            report: Report::default(),
            metrics,
            hub,
            vicon: None,
            controls,
        };
        if let Some(v) = engine.config.vicon.clone() {
            let (skeleton, maps, is_markers) = engine.body(&v.performer)?;
            let mapper = vicon::ViconMapper::new(&skeleton, &v.objects, v.units_per_mm, &maps)
                .map_err(|message| EngineError::Pipeline {
                    performer: v.performer.clone(),
                    message,
                })?;
            engine.vicon = Some((mapper, Vec::new(), is_markers));
        }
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

    /// A performer's skeleton, how its joints are found, and whether it sends marker positions
    /// (a `markers` list in its entry) rather than joint channels.
    fn body(&self, name: &str) -> Result<(Skeleton, CanonicalMaps, bool), EngineError> {
        let entry = self.config.performer(name);
        let failed = |message: String| EngineError::Pipeline {
            performer: name.to_string(),
            message,
        };
        match entry.and_then(|p| p.markers.as_ref()) {
            Some(m) => {
                let up = entry.map(|p| p.up).unwrap_or_default();
                let maps = markers::maps(m, up).map_err(|e| failed(e.to_string()))?;
                let skeleton = markers::skeleton(m).map_err(failed)?;
                Ok((skeleton, maps, true))
            }
            None => {
                let path = entry
                    .and_then(|p| p.skeleton.as_ref())
                    .unwrap_or(&self.config.defaults.skeleton);
                Ok((
                    self.skeletons[path].clone(),
                    CanonicalMaps::builtin(),
                    false,
                ))
            }
        }
    }

    fn add_performer(&mut self, name: &str) -> Result<(), EngineError> {
        let entry = self.config.performer(name).cloned();
        let d = &self.config.defaults;
        let model_path = entry
            .as_ref()
            .and_then(|p| p.model.clone())
            .unwrap_or(d.model.clone());
        let rate: Rate = entry.as_ref().and_then(|p| p.fps).unwrap_or(d.fps);
        let model = self.models[&model_path].clone();
        let failed = |message: String| EngineError::Pipeline {
            performer: name.to_string(),
            message,
        };
        let (skeleton, maps, is_markers) = self.body(name)?;
        let segmenter = SegmenterConfig {
            likelihood_every: entry
                .as_ref()
                .and_then(|p| p.likelihoods_every)
                .unwrap_or(self.segmenter.likelihood_every),
            ..self.segmenter
        };
        let mut pipeline = Pipeline::new(name, model, skeleton.clone(), rate, segmenter, maps)
            .map_err(|e| failed(e.to_string()))?;
        let mut restyled = None;
        if let Some(r) = &self.config.restyle {
            let dir = self.config.record.as_ref().map(|r| r.dir.clone());
            restyled = Some(restyled::RestyledOut::new(r, name, &skeleton, dir).map_err(&failed)?);
            pipeline = pipeline.with_restyle(r.clone());
        }
        if let Some(w) = &self.config.websocket {
            pipeline = pipeline.with_poses(w.pose_fps, self.metrics.pose_subscribers.clone());
        }
        let (producer, consumer) = ringbuf::HeapRb::<Input>::new(self.config.limits.queue).split();
        let (control_tx, control_rx) = bounded(controls::CONTROL_QUEUE);
        let events = self
            .events
            .clone()
            .ok_or_else(|| failed("the engine is stopping".into()))?;
        let shared = Arc::new(pool::Shared::default());
        let recorder = match &self.config.record {
            Some(r) => Some(record::Recorder::new(&r.dir, name, &skeleton).map_err(|e| {
                EngineError::Record {
                    performer: name.to_string(),
                    message: e.to_string(),
                }
            })?),
            None => None,
        };
        let task = worker::Task {
            performer: name.to_string(),
            pipeline,
            frames: consumer,
            controls: control_rx,
            events,
            outputs: Vec::new(),
            recorder,
            restyled,
            shared: shared.clone(),
            metrics: self.metrics.clone(),
            clock: self.clock,
            report_every_s: self.config.limits.report_every_s,
            model_fps: self.models[&model_path].preprocess.fps,
            last_report: Instant::now(),
            taken: 0,
            stale: false,
        };
        let pool = self
            .pool
            .as_mut()
            .ok_or_else(|| failed("the engine is stopping".into()))?;
        let waker = pool.add(task, shared);
        self.controls.register(name, control_tx, waker.clone());
        self.performers.insert(
            name.to_string(),
            Handle {
                frames: producer,
                markers: is_markers,
                waker,
            },
        );
        Ok(())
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

    /// Takes one frame message: routes it to its performer (created on its first frame).
    pub fn push(&mut self, frame: FrameMessage) {
        if !self.performers.contains_key(&frame.performer) {
            if self.performers.len() >= self.config.limits.max_performers {
                self.count_rejection("too_many_performers");
                return;
            }
            if let Err(e) = self.add_performer(&frame.performer) {
                tracing::error!("{e}");
                self.count_rejection("performer_failed");
                return;
            }
        }
        let input = Input {
            number: frame.number,
            values: frame.values,
            capture_time: frame.capture_time,
            arrival: self.now(),
        };
        let Some(handle) = self.performers.get_mut(&frame.performer) else {
            return;
        };
        if handle.markers != frame.markers {
            self.reject(Rejection::WrongKind);
            return;
        }
        match handle.frames.try_push(input) {
            Ok(()) => {
                handle.waker.wake();
                self.report.frames += 1;
                self.metrics
                    .frames
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            Err(_) => {
                handle
                    .waker
                    .shared()
                    .dropped
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        }
    }

    /// Takes one datagram from the OSC socket.
    pub fn datagram(&mut self, bytes: &[u8]) {
        self.report.datagrams += 1;
        self.metrics
            .datagrams
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let decoded = osc::decode(bytes, self.config.limits.max_datagram);
        for r in decoded.rejected {
            self.reject(r);
        }
        for f in decoded.frames {
            self.push(f);
        }
        for s in decoded.styles {
            if let Err(e) = self.controls.send(s) {
                tracing::warn!("style request: {e}");
                self.count_rejection(match e {
                    controls::ControlError::UnknownPerformer(_) => "style_unknown_performer",
                    controls::ControlError::Busy(_) => "style_queue_full",
                });
            }
        }
    }

    /// Takes one datagram from the Vicon socket: a frame for the Vicon performer.
    pub fn vicon_datagram(&mut self, bytes: &[u8]) {
        self.report.datagrams += 1;
        self.metrics
            .datagrams
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let Some((mapper, mut frame, is_markers)) = self.vicon.take() else {
            return;
        };
        match crate::codec::vicon::decode(bytes) {
            Err(e) => self.count_rejection(e.name()),
            Ok(packet) => {
                if mapper.frame(&packet, &mut frame) == 0 {
                    self.count_rejection("vicon_no_mapped_object");
                } else {
                    let performer = self
                        .config
                        .vicon
                        .as_ref()
                        .map_or("vicon".to_string(), |v| v.performer.clone());
                    self.push(FrameMessage {
                        performer,
                        number: u64::from(packet.frame_number),
                        values: frame.clone(),
                        capture_time: None,
                        markers: is_markers,
                    });
                }
            }
        }
        self.vicon = Some((mapper, frame, is_markers));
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
        if let Some(events) = self.events.take() {
            let r = &self.report;
            let _ = events.send(Event::Source(SourceReport {
                datagrams: r.datagrams,
                frames: r.frames,
                rejected: r.rejected.clone(),
                source_errors: r.source_errors,
            }));
        }
        if let Some(sink) = self.sink.take() {
            self.report.events = sink.join().unwrap_or(Ok(0))?;
        }
        Ok(self.report.clone())
    }
}
