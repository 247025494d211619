//! The sinks a config chose, started once: a closed list of [`Sink`]s, built from settings
//! checked before (addresses already parsed), one thread that writes every event to all of
//! them ([`super::lines::write_lines`]), and the recorder thread when recording is on
//! ([`super::recording`]).

use std::io::Write;
use std::net::SocketAddr;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use crossbeam_channel::{Sender, bounded};
use serde_json::Value;

use super::config::{MqttConfig, WebSocketConfig};
use super::lines::{Targets, write_lines};
use super::recording::Recordings;
use super::ws::{Hub, Metrics, Requests};
use super::{mqtt, osc_out};
use crate::pipeline::event::Event;

/// Events waiting for the sink thread before performers wait for it.
pub const EVENT_QUEUE: usize = 4096;

/// One place events go.
pub enum Sink {
    /// One JSON line per event (standard output or a file).
    Lines(Box<dyn Write + Send>),
    /// An OSC message per event to each target.
    Osc(Vec<SocketAddr>),
    /// A publish per event.
    Mqtt(MqttConfig),
    /// The recorder thread, which writes the recordings that performers' taps feed
    /// ([`super::recording`]).
    Record,
    /// WebSocket subscribers, the HTTP endpoints and the monitor page, for a model's `classes`
    /// (`restyle`: the monitor offers style requests).
    WebSocket {
        /// Its settings.
        config: WebSocketConfig,
        /// The model's classes, for the monitor.
        classes: Value,
        /// Whether style requests are taken.
        restyle: bool,
    },
}

/// The running sinks.
pub struct Started {
    /// Where performers send their events.
    pub events: Sender<Event>,
    /// The sink thread; gives the number of events written once every sender is gone.
    pub thread: JoinHandle<std::io::Result<u64>>,
    /// The WebSocket hub, if there is one.
    pub hub: Option<Arc<Hub>>,
    /// Counters the HTTP endpoints report.
    pub metrics: Arc<Metrics>,
    /// The recorder thread, if recording is on.
    pub recordings: Option<Recordings>,
}

/// Starts `sinks`; WebSocket style requests go to `controls`.
pub fn start(sinks: Vec<Sink>, controls: Arc<dyn Requests>) -> Result<Started, String> {
    let mut metrics = Metrics::default();
    let mut targets = Targets::default();
    let mut hub_config = None;
    let mut recordings = None;
    for sink in sinks {
        match sink {
            Sink::Record => {
                recordings = Some(
                    Recordings::start()
                        .map_err(|e| format!("cannot start the recorder thread: {e}"))?,
                )
            }
            Sink::Lines(out) => targets.lines = Some(out),
            Sink::Osc(to) => {
                let out = osc_out::OscOut::new(to).map_err(|e| format!("output.osc: {e}"))?;
                targets.osc = Some(out);
            }
            Sink::Mqtt(config) => {
                let stats = Arc::new(mqtt::MqttStats::default());
                targets.mqtt = Some(mqtt::MqttOut::start(&config, stats.clone())?);
                metrics.mqtt = Some(stats);
            }
            Sink::WebSocket {
                config,
                classes,
                restyle,
            } => hub_config = Some((config, classes, restyle)),
        }
    }
    let metrics = Arc::new(metrics);
    let hub = hub_config.map(|(config, classes, restyle)| {
        Arc::new(
            Hub::new(
                config.queue,
                config.max_subscribers,
                classes,
                metrics.clone(),
            )
            .with_send_timeout(Duration::from_secs_f64(config.send_timeout_s))
            .with_max_request(config.max_request)
            .with_controls(controls)
            .with_restyle(restyle),
        )
    });
    targets.hub = hub.clone();
    let (events, rx) = bounded::<Event>(EVENT_QUEUE);
    let sink_metrics = metrics.clone();
    let thread = std::thread::Builder::new()
        .name("motif-sink".into())
        .spawn(move || write_lines(rx, targets, sink_metrics))
        .map_err(|e| format!("cannot start the sink thread: {e}"))?;
    Ok(Started {
        events,
        thread,
        hub,
        metrics,
        recordings,
    })
}
