//! The sinks' settings: JSON lines and OSC targets (`[output]`), the WebSocket and HTTP
//! endpoints (`[websocket]`), MQTT (`[mqtt]`) and the recorder (`[record]`).

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// The WebSocket sink and HTTP endpoints (`/events`, `/health`, `/metrics`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WebSocketConfig {
    /// Address to listen on (port 0 picks a free port).
    pub bind: String,
    /// Events queued per subscriber before its oldest `likelihoods` are dropped (and, with none
    /// left to drop, it is disconnected).
    #[serde(default = "ws_queue")]
    pub queue: usize,
    /// Most subscribers at once; more are refused (HTTP 503).
    #[serde(default = "ws_max")]
    pub max_subscribers: usize,
    /// Seconds a subscriber's socket may take nothing before it is closed.
    #[serde(default = "ws_send_timeout")]
    pub send_timeout_s: f64,
    /// Each connection's kernel send buffer, in bytes (Linux doubles it).
    #[serde(default = "ws_send_buffer")]
    pub send_buffer: usize,
    /// `pose` events a second per performer for subscribers that ask for them (the monitor
    /// page's figure); 0 sends none.
    #[serde(default = "ws_pose_fps")]
    pub pose_fps: f64,
    /// The longest request a subscriber may send, in bytes; a longer one closes its
    /// connection (WebSocket close code 1009).
    #[serde(default = "ws_max_request")]
    pub max_request: usize,
    /// Seconds a connection may take to send its request head (and, kept alive, the next
    /// one) before it is closed.
    #[serde(default = "ws_header_timeout")]
    pub header_timeout_s: f64,
    /// Most HTTP connections open at once; one more is answered 503 (subscribers count
    /// under `max_subscribers` once upgraded).
    #[serde(default = "ws_max_connections")]
    pub max_connections: usize,
}

impl WebSocketConfig {
    /// The defaults, listening on `bind`.
    pub fn at(bind: &str) -> WebSocketConfig {
        WebSocketConfig {
            bind: bind.to_string(),
            queue: ws_queue(),
            max_subscribers: ws_max(),
            send_timeout_s: ws_send_timeout(),
            send_buffer: ws_send_buffer(),
            pose_fps: ws_pose_fps(),
            max_request: ws_max_request(),
            header_timeout_s: ws_header_timeout(),
            max_connections: ws_max_connections(),
        }
    }
}

fn ws_header_timeout() -> f64 {
    10.0
}

fn ws_max_connections() -> usize {
    256
}

fn ws_max_request() -> usize {
    64 * 1024
}

fn ws_pose_fps() -> f64 {
    30.0
}

fn ws_send_buffer() -> usize {
    256 * 1024
}

fn ws_send_timeout() -> f64 {
    5.0
}

fn ws_queue() -> usize {
    1024
}

fn ws_max() -> usize {
    128
}

/// The MQTT sink: events published to a broker under `{topic_prefix}/{performer}/{event}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MqttConfig {
    /// The broker, `host:port` (a name or an address).
    pub broker: String,
    /// The client id the engine connects with.
    #[serde(default = "mqtt_client_id")]
    pub client_id: String,
    /// The first topic level.
    #[serde(default = "mqtt_prefix")]
    pub topic_prefix: String,
    /// Quality of service for `segment`, `onset` and `cancel` (0, 1 or 2); the other events go
    /// at 0.
    #[serde(default = "mqtt_qos")]
    pub qos: u8,
    /// Event types published (`segment`, `onset`, `cancel`, `likelihoods`, `counters`,
    /// `source`).
    #[serde(default = "mqtt_types")]
    pub types: Vec<String>,
    /// Events waiting for the broker before new ones are dropped (and counted).
    #[serde(default = "mqtt_queue")]
    pub queue: usize,
    /// Seconds between keep-alive pings.
    #[serde(default = "mqtt_keep_alive")]
    pub keep_alive_s: u64,
}

fn mqtt_client_id() -> String {
    "motif".into()
}

fn mqtt_prefix() -> String {
    "motif".into()
}

fn mqtt_qos() -> u8 {
    1
}

fn mqtt_types() -> Vec<String> {
    ["segment", "onset", "cancel", "counters", "source"]
        .map(String::from)
        .to_vec()
}

fn mqtt_queue() -> usize {
    4096
}

fn mqtt_keep_alive() -> u64 {
    10
}

/// The event types the engine emits (and sinks may select).
pub const EVENT_TYPES: [&str; 6] = [
    "segment",
    "onset",
    "cancel",
    "likelihoods",
    "counters",
    "source",
];

/// `host:port` split, if it is one.
pub fn host_port(text: &str) -> Option<(&str, u16)> {
    let (host, port) = text.rsplit_once(':')?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    let port = port.parse().ok()?;
    (!host.is_empty() && !host.contains(char::is_whitespace)).then_some((host, port))
}

/// Where events go.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// JSON lines: `-` for standard output, or a file path.
    #[serde(default = "stdout")]
    pub jsonl: String,
    /// Also emit a `likelihoods` event every this many model frames (0: never).
    #[serde(default)]
    pub likelihoods_every: u64,
    /// OSC targets (`host:port`) that get `segment`, `onset`, `cancel` and `likelihoods` as OSC
    /// messages.
    #[serde(default)]
    pub osc: Vec<String>,
}

fn stdout() -> String {
    "-".into()
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            jsonl: stdout(),
            likelihoods_every: 0,
            osc: Vec::new(),
        }
    }
}

/// Recording every frame received (`motif record` sets it too).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordConfig {
    /// The folder: one `{performer}.bvh` and `{performer}.frames.csv` each.
    pub dir: PathBuf,
}

/// Adds a problem when `text` (the value of `key`) is not an address like 127.0.0.1:9100.
pub fn address(key: &str, text: &str, problems: &mut Vec<String>) {
    if text.parse::<std::net::SocketAddr>().is_err() {
        problems.push(format!(
            "{key} = {text:?} is not an address like 127.0.0.1:9100"
        ));
    }
}

impl WebSocketConfig {
    /// What is wrong with `[websocket]`.
    pub fn problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        address("websocket.bind", &self.bind, &mut problems);
        if !(1..=1_000_000).contains(&self.queue) {
            problems.push("websocket.queue must be in [1, 1000000]".into());
        }
        if !(1..=100_000).contains(&self.max_subscribers) {
            problems.push("websocket.max_subscribers must be in [1, 100000]".into());
        }
        if !(4096..=64 << 20).contains(&self.send_buffer) {
            problems.push("websocket.send_buffer must be in [4096, 67108864]".into());
        }
        if !(256..=16 << 20).contains(&self.max_request) {
            problems.push("websocket.max_request must be in [256, 16777216] bytes".into());
        }
        if !(0.1..=3600.0).contains(&self.header_timeout_s) {
            problems.push("websocket.header_timeout_s must be in [0.1, 3600]".into());
        }
        if !(1..=100_000).contains(&self.max_connections) {
            problems.push("websocket.max_connections must be in [1, 100000]".into());
        }
        if !(0.01..=3600.0).contains(&self.send_timeout_s) {
            problems.push("websocket.send_timeout_s must be in [0.01, 3600]".into());
        }
        problems
    }
}

impl MqttConfig {
    /// What is wrong with `[mqtt]`.
    pub fn problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        if host_port(&self.broker).is_none() {
            problems.push(format!(
                "mqtt.broker = {:?} is not host:port like 127.0.0.1:1883",
                self.broker
            ));
        }
        if self.client_id.is_empty() || self.client_id.len() > 23 {
            problems.push("mqtt.client_id must be 1 to 23 characters".into());
        }
        if self.topic_prefix.is_empty() || self.topic_prefix.contains(['+', '#']) {
            problems.push("mqtt.topic_prefix must be non-empty, without + or #".into());
        }
        if self.qos > 2 {
            problems.push("mqtt.qos must be 0, 1 or 2".into());
        }
        for t in &self.types {
            if !EVENT_TYPES.contains(&t.as_str()) {
                problems.push(format!(
                    "mqtt.types: {t:?} is not one of {}",
                    EVENT_TYPES.join(", ")
                ));
            }
        }
        if !(1..=1_000_000).contains(&self.queue) {
            problems.push("mqtt.queue must be in [1, 1000000]".into());
        }
        if !(1..=3600).contains(&self.keep_alive_s) {
            problems.push("mqtt.keep_alive_s must be in [1, 3600]".into());
        }
        problems
    }
}
