//! The sink thread: every event to the JSON lines, OSC out, MQTT and the WebSocket hub.

use std::io::Write;
use std::sync::Arc;

use crossbeam_channel::Receiver;

use super::{mqtt, osc_out, ws};
use crate::pipeline::event::Event;

/// The started sinks the thread writes to.
#[derive(Default)]
pub struct Targets {
    /// JSON lines (none: the events are only fanned out).
    pub lines: Option<Box<dyn Write + Send>>,
    /// OSC out.
    pub osc: Option<osc_out::OscOut>,
    /// MQTT out.
    pub mqtt: Option<mqtt::MqttOut>,
    /// WebSocket subscribers.
    pub hub: Option<Arc<ws::Hub>>,
}

/// Writes each event as one line, flushing after each so subscribers see it at once, sends it
/// to the OSC targets (non-blocking: a dead target costs nothing), hands it to the MQTT client
/// and queues it for the WebSocket subscribers (neither ever waits; see [`super::mqtt`], [`super::ws`]).
pub fn write_lines(
    rx: Receiver<Event>,
    targets: Targets,
    metrics: Arc<ws::Metrics>,
) -> std::io::Result<u64> {
    let Targets {
        lines,
        mut osc,
        mut mqtt,
        hub,
    } = targets;
    let mut out = lines.unwrap_or_else(|| Box::new(std::io::sink()));
    let mut n = 0;
    let mut line = Vec::new();
    for event in rx.iter() {
        line.clear();
        serde_json::to_writer(&mut line, &event)?;
        let text = std::str::from_utf8(&line).unwrap_or_default();
        if let Event::Pose(_) = event {
            // For the monitor only (see crate::pipeline::pose).
            if let Some(h) = &hub {
                h.publish(&event, text);
            }
            continue;
        }
        out.write_all(&line)?;
        out.write_all(b"\n")?;
        out.flush()?;
        if let Some(o) = &mut osc {
            o.send(&event);
        }
        if let Some(m) = &mut mqtt {
            m.send(&event, text);
        }
        if let Some(h) = &hub {
            h.publish(&event, text);
        }
        if let Event::Counters(c) = &event
            && let Ok(mut map) = metrics.performers.lock()
        {
            map.insert(c.performer.to_string(), c.counts);
        }
        metrics
            .events
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        n += 1;
    }
    if let Some(o) = &osc {
        tracing::info!(sent = o.sent, failed = o.failed, "OSC out");
    }
    if let Some(m) = mqtt {
        m.finish(std::time::Duration::from_secs(2));
    }
    Ok(n)
}
