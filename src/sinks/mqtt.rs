//! The MQTT sink (rumqttc): each event is published to a broker as its JSON text under
//! `{topic_prefix}/{performer}/{event}` (`{topic_prefix}/engine/source` for the source's
//! counters), so that many machines of an installation subscribe through a broker they already
//! run instead of connecting to the engine.
//!
//! `segment`, `onset` and `cancel` go at the configured QoS (default 1: the broker acknowledges each);
//! `likelihoods`, `counters` and `source` at QoS 0. The sink thread hands each event to the
//! client's bounded queue (`mqtt.queue`) without waiting; a connection thread drives the
//! network, reconnecting once a second while the broker is away. While it is away events wait
//! in the queue; when the queue is full new events are dropped and counted
//! (`motif_mqtt_dropped_total`), so a dead broker never slows scoring or the other sinks.
//! Published, sent, acknowledged and dropped events are counted on `/metrics` and logged at
//! shutdown, when the sink waits up to two seconds for outstanding acknowledgements.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rumqttc::{Client, ClientError, Event, MqttOptions, Outgoing, Packet, QoS};

use super::config::{MqttConfig, host_port};
use crate::pipeline::event::Event as MotifEvent;

/// The MQTT sink's counters.
#[derive(Debug, Default)]
pub struct MqttStats {
    /// Events handed to the client.
    pub published: AtomicU64,
    /// Of those, at QoS 1 or 2.
    pub published_acked_qos: AtomicU64,
    /// Publish packets written to the broker.
    pub sent: AtomicU64,
    /// Acknowledgements (PUBACK or PUBCOMP) received.
    pub acked: AtomicU64,
    /// Events dropped because the queue was full.
    pub dropped: AtomicU64,
    /// Connection attempts or connections that failed.
    pub connection_errors: AtomicU64,
    /// Whether the broker is connected now.
    pub connected: AtomicBool,
}

/// The topic for an event of `kind` about `performer`: `{prefix}/{performer}/{kind}`
/// (`engine` for none). MQTT's level separator and wildcards in a performer's name become `_`.
pub fn topic(prefix: &str, kind: &str, performer: Option<&str>) -> String {
    let performer: String = match performer {
        Some(p) if !p.is_empty() => p
            .chars()
            .map(|c| if matches!(c, '/' | '+' | '#') { '_' } else { c })
            .collect(),
        _ => "engine".into(),
    };
    format!("{prefix}/{performer}/{kind}")
}

fn qos(level: u8) -> QoS {
    match level {
        0 => QoS::AtMostOnce,
        1 => QoS::AtLeastOnce,
        _ => QoS::ExactlyOnce,
    }
}

/// The running sink.
pub struct MqttOut {
    client: Client,
    connection: Option<JoinHandle<()>>,
    stopping: Arc<AtomicBool>,
    config: MqttConfig,
    /// The counters (also on `/metrics`).
    pub stats: Arc<MqttStats>,
}

impl MqttOut {
    /// Starts the connection thread for `config` (already validated). The broker need not be
    /// up yet: the thread keeps trying.
    pub fn start(config: &MqttConfig, stats: Arc<MqttStats>) -> Result<MqttOut, String> {
        let (host, port) = host_port(&config.broker)
            .ok_or_else(|| format!("mqtt.broker = {:?} is not host:port", config.broker))?;
        let mut options = MqttOptions::new(&config.client_id, host, port);
        options
            .set_keep_alive(Duration::from_secs(config.keep_alive_s))
            .set_clean_session(true)
            .set_max_packet_size(1 << 20, 1 << 20);
        let (client, mut connection) = Client::new(options, config.queue);
        let stopping = Arc::new(AtomicBool::new(false));
        let (thread_stats, thread_stopping) = (stats.clone(), stopping.clone());
        let broker = config.broker.clone();
        let handle = std::thread::Builder::new()
            .name("motif-mqtt".into())
            .spawn(move || {
                let stats = thread_stats;
                for event in connection.iter() {
                    match event {
                        Ok(Event::Incoming(Packet::ConnAck(_))) => {
                            stats.connected.store(true, Ordering::Relaxed);
                            tracing::info!(%broker, "MQTT connected");
                        }
                        Ok(Event::Incoming(Packet::PubAck(_) | Packet::PubComp(_))) => {
                            stats.acked.fetch_add(1, Ordering::Relaxed);
                        }
                        Ok(Event::Outgoing(Outgoing::Publish(_))) => {
                            stats.sent.fetch_add(1, Ordering::Relaxed);
                        }
                        Ok(Event::Outgoing(Outgoing::Disconnect)) => break,
                        Ok(_) => {}
                        Err(e) => {
                            if thread_stopping.load(Ordering::Relaxed) {
                                break;
                            }
                            stats.connection_errors.fetch_add(1, Ordering::Relaxed);
                            if stats.connected.swap(false, Ordering::Relaxed) {
                                tracing::warn!(%broker, error = %e, "MQTT connection lost; retrying every second");
                            } else {
                                tracing::debug!(%broker, error = %e, "MQTT connection failed");
                            }
                            std::thread::sleep(Duration::from_secs(1));
                        }
                    }
                }
                stats.connected.store(false, Ordering::Relaxed);
            })
            .map_err(|e| format!("cannot start the MQTT thread: {e}"))?;
        Ok(MqttOut {
            client,
            connection: Some(handle),
            stopping,
            config: config.clone(),
            stats,
        })
    }

    /// Publishes `event` if its type is configured, never waiting.
    pub fn send(&mut self, event: &MotifEvent, text: &str) {
        let kind = event.kind();
        if !self.config.types.iter().any(|t| t == kind) {
            return;
        }
        let topic = topic(&self.config.topic_prefix, kind, event.performer());
        let level = if matches!(kind, "segment" | "onset" | "cancel") {
            self.config.qos
        } else {
            0
        };
        match self
            .client
            .try_publish(topic, qos(level), false, text.as_bytes())
        {
            Ok(()) => {
                self.stats.published.fetch_add(1, Ordering::Relaxed);
                if level > 0 {
                    self.stats
                        .published_acked_qos
                        .fetch_add(1, Ordering::Relaxed);
                }
            }
            Err(ClientError::TryRequest(_) | ClientError::Request(_)) => {
                self.stats.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// Waits up to `wait` for every event to be sent and acknowledged (while connected), then
    /// disconnects and logs the counters.
    pub fn finish(mut self, wait: Duration) {
        let s = &self.stats;
        let until = Instant::now() + wait;
        while Instant::now() < until
            && s.connected.load(Ordering::Relaxed)
            && (s.sent.load(Ordering::Relaxed) < s.published.load(Ordering::Relaxed)
                || s.acked.load(Ordering::Relaxed) < s.published_acked_qos.load(Ordering::Relaxed))
        {
            std::thread::sleep(Duration::from_millis(10));
        }
        self.stopping.store(true, Ordering::Relaxed);
        if self.client.try_disconnect().is_err() {
            tracing::warn!("MQTT: the queue is full; closing without a DISCONNECT");
        }
        drop(self.client);
        if let Some(h) = self.connection.take() {
            let _ = h.join();
        }
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        tracing::info!(
            published = load(&s.published),
            sent = load(&s.sent),
            acked = load(&s.acked),
            dropped = load(&s.dropped),
            connection_errors = load(&s.connection_errors),
            "MQTT out"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_follow_the_performer_and_type() {
        assert_eq!(topic("motif", "segment", Some("a")), "motif/a/segment");
        assert_eq!(
            topic("motif", "onset", Some("st/age+#1")),
            "motif/st_age__1/onset"
        );
        assert_eq!(topic("x", "source", None), "x/engine/source");
    }
}
