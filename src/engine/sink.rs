//! The sink thread: every event to the JSON lines, OSC out, MQTT and the WebSocket hub.

use std::io::Write;
use std::sync::Arc;

use crossbeam_channel::Receiver;
use serde_json::Value;

use super::{mqtt, osc_out, ws};

/// Writes each event as one line, flushing after each so subscribers see it at once, sends it
/// to the OSC targets (non-blocking: a dead target costs nothing), hands it to the MQTT client
/// and queues it for the WebSocket subscribers (neither ever waits; see [`super::mqtt`], [`super::ws`]).
pub(super) fn write_lines(
    rx: Receiver<Value>,
    mut out: Box<dyn Write + Send>,
    mut osc: Option<osc_out::OscOut>,
    mut mqtt: Option<mqtt::MqttOut>,
    hub: Option<Arc<ws::Hub>>,
    metrics: Arc<ws::Metrics>,
) -> std::io::Result<u64> {
    let mut n = 0;
    for v in rx.iter() {
        if v["event"] == "pose" {
            // For the monitor only (see super::pose).
            if let Some(h) = &hub {
                h.publish(&v);
            }
            continue;
        }
        let text = v.to_string();
        writeln!(out, "{text}")?;
        out.flush()?;
        if let Some(o) = &mut osc {
            o.send(&v);
        }
        if let Some(m) = &mut mqtt {
            m.send(&v, &text);
        }
        if let Some(h) = &hub {
            h.publish(&v);
        }
        if v["event"] == "counters"
            && let (Some(p), Ok(c)) = (
                v["performer"].as_str(),
                serde_json::from_value::<crate::segment::InputCounts>(v.clone()),
            )
            && let Ok(mut map) = metrics.performers.lock()
        {
            map.insert(p.to_string(), c);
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
