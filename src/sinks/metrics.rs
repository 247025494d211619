//! The engine's counters, shared by the sources, the performers' pipelines and the sinks, and
//! what `GET /metrics` serves of them (Prometheus text format).

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// A label value as the Prometheus text format writes it: a backslash, `"` and a newline escaped
/// (names are checked at ingest, `engine::config::valid_name`, so no newline reaches here
/// from the network; this keeps the page parseable whatever a name holds).
pub fn label_value(value: &str) -> String {
    let mut out = String::with_capacity(value.len());
    for c in value.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            c => out.push(c),
        }
    }
    out
}

/// Counters the HTTP endpoints report, shared with the engine.
#[derive(Debug, Default)]
pub struct Metrics {
    /// Datagrams received.
    pub datagrams: AtomicU64,
    /// Frames routed to performers.
    pub frames: AtomicU64,
    /// Events written.
    pub events: AtomicU64,
    /// Receive errors of the source sockets.
    pub source_errors: AtomicU64,
    /// Subscribers that asked for `pose` events.
    pub pose_subscribers: Arc<std::sync::atomic::AtomicUsize>,
    /// Rejections by reason.
    pub rejected: Mutex<BTreeMap<&'static str, u64>>,
    /// The latest counters of each performer.
    pub performers: Mutex<BTreeMap<String, crate::segment::InputCounts>>,
    /// Likelihoods events dropped for slow subscribers.
    pub dropped_for_subscribers: AtomicU64,
    /// Subscribers closed for not reading.
    pub disconnected_slow: AtomicU64,
    /// Subscribers closed because their socket took nothing for the send timeout.
    pub stalled: AtomicU64,
    /// HTTP connections answered 503: `websocket.max_connections` were open.
    pub http_refused: AtomicU64,
    /// HTTP connections closed for not sending a request head within `websocket.header_timeout_s`.
    pub http_timeouts: AtomicU64,
    /// Failed accepts on the HTTP listener (out of file descriptors, most often).
    pub accept_errors: AtomicU64,
    /// The MQTT sink's counters, when it is configured.
    pub mqtt: Option<Arc<super::mqtt::MqttStats>>,
}

impl Metrics {
    /// The counters in Prometheus text exposition format.
    pub fn prometheus(&self, subscribers: usize) -> String {
        let mut out = String::new();
        let mut counter = |name: &str, help: &str, value: u64| {
            out += &format!("# HELP {name} {help}\n# TYPE {name} counter\n{name} {value}\n");
        };
        for (name, help, value) in [
            (
                "motif_datagrams_total",
                "Datagrams received.",
                &self.datagrams,
            ),
            (
                "motif_frames_total",
                "Frames routed to performers.",
                &self.frames,
            ),
            ("motif_events_total", "Events written.", &self.events),
            (
                "motif_source_errors_total",
                "Receive errors of the source sockets (each socket is read again after one).",
                &self.source_errors,
            ),
            (
                "motif_subscriber_dropped_likelihoods_total",
                "Likelihoods events dropped for slow subscribers.",
                &self.dropped_for_subscribers,
            ),
            (
                "motif_subscriber_disconnected_total",
                "Subscribers closed because they did not read.",
                &self.disconnected_slow,
            ),
            (
                "motif_subscriber_stalled_total",
                "Subscribers closed because their socket took nothing for the send timeout.",
                &self.stalled,
            ),
            (
                "motif_http_refused_total",
                "HTTP connections answered 503 because websocket.max_connections were open.",
                &self.http_refused,
            ),
            (
                "motif_http_header_timeouts_total",
                "HTTP connections closed for not sending a request head in time.",
                &self.http_timeouts,
            ),
            (
                "motif_http_accept_errors_total",
                "Failed accepts on the HTTP listener (out of file descriptors, most often).",
                &self.accept_errors,
            ),
        ] {
            counter(name, help, value.load(Ordering::Relaxed));
        }
        if let Some(m) = &self.mqtt {
            for (name, help, value) in [
                (
                    "published",
                    "Events handed to the MQTT client.",
                    &m.published,
                ),
                ("sent", "Publish packets written to the broker.", &m.sent),
                ("acked", "Publishes the broker acknowledged.", &m.acked),
                (
                    "dropped",
                    "Events dropped: the MQTT queue was full.",
                    &m.dropped,
                ),
                (
                    "connection_errors",
                    "MQTT connections that failed or were lost.",
                    &m.connection_errors,
                ),
            ] {
                counter(
                    &format!("motif_mqtt_{name}_total"),
                    help,
                    value.load(Ordering::Relaxed),
                );
            }
        }
        out += "# HELP motif_rejected_total Datagrams or messages rejected, by reason.\n";
        out += "# TYPE motif_rejected_total counter\n";
        if let Ok(r) = self.rejected.lock() {
            for (reason, n) in r.iter() {
                out += &format!("motif_rejected_total{{reason=\"{reason}\"}} {n}\n");
            }
        }
        out +=
            "# HELP motif_performer_frames_total Frames per performer, by what happened to them.\n";
        out += "# TYPE motif_performer_frames_total counter\n";
        if let Ok(p) = self.performers.lock() {
            for (name, c) in p.iter() {
                let name = label_value(name);
                for (what, n) in [
                    ("received", c.received),
                    ("dropped", c.dropped),
                    ("wrong_channels", c.wrong_length),
                    ("out_of_order", c.out_of_order),
                    ("duplicated", c.duplicated),
                    ("bridged", c.bridged),
                ] {
                    out += &format!(
                        "motif_performer_frames_total{{performer=\"{name}\",what=\"{what}\"}} {n}\n"
                    );
                }
            }
        }
        out += "# HELP motif_subscribers WebSocket subscribers connected.\n# TYPE motif_subscribers gauge\n";
        out += &format!("motif_subscribers {subscribers}\n");
        out
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn label_values_escape_what_the_text_format_asks() {
        assert_eq!(super::label_value("a\"b\\c\nd é"), r#"a\"b\\c\nd é"#);
    }
}
