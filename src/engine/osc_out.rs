//! OSC out: events as OSC messages to configured `host:port` targets (what Unreal's OSC plugin,
//! Unity's OscJack / extOSC and Godot's godOSC read). `docs/PROTOCOL.md` lists the messages:
//!
//! - `/motif/segment s performer, s action, s style, f confidence, i start_frame, i end_frame,
//!   f familiarity, f style_familiarity` (style `""` when the action has no style models; a
//!   familiarity OSC cannot leave out, `null` in the JSON event, is sent as −1);
//! - `/motif/onset s performer, s action, i start_frame, i frame`;
//! - `/motif/likelihoods s performer` then `s class, f value` pairs.
//!
//! Sending is a non-blocking UDP send per target: a target that is down or slow costs nothing
//! and loses only its own datagrams (counted).

use std::net::{SocketAddr, UdpSocket};

use rosc::{OscMessage, OscPacket, OscType};
use serde_json::Value;

/// The OSC message for an event, if it has one (`counters` and `source` do not).
pub fn message(event: &Value) -> Option<OscMessage> {
    let text = |key: &str| OscType::String(event[key].as_str().unwrap_or("").to_string());
    let int =
        |key: &str| OscType::Int(event[key].as_u64().unwrap_or(0).min(i32::MAX as u64) as i32);
    let float = |key: &str| OscType::Float(event[key].as_f64().unwrap_or(0.0) as f32);
    let share = |key: &str| OscType::Float(event[key].as_f64().map_or(-1.0, |f| f as f32));
    let (addr, args) = match event["event"].as_str()? {
        "segment" => (
            "/motif/segment",
            vec![
                text("performer"),
                text("action"),
                text("style"),
                float("confidence"),
                int("start_frame"),
                int("end_frame"),
                share("familiarity"),
                share("style_familiarity"),
            ],
        ),
        kind @ ("onset" | "cancel") => (
            if kind == "onset" {
                "/motif/onset"
            } else {
                "/motif/cancel"
            },
            vec![
                text("performer"),
                text("action"),
                int("start_frame"),
                int("frame"),
            ],
        ),
        "likelihoods" => {
            let mut args = vec![text("performer")];
            for (class, value) in event["likelihoods"].as_object()? {
                args.push(OscType::String(class.clone()));
                args.push(OscType::Float(value.as_f64().unwrap_or(0.0) as f32));
            }
            ("/motif/likelihoods", args)
        }
        _ => return None,
    };
    Some(OscMessage {
        addr: addr.to_string(),
        args,
    })
}

/// The OSC-out sink.
pub struct OscOut {
    socket: UdpSocket,
    targets: Vec<SocketAddr>,
    /// Datagrams that could not be sent.
    pub failed: u64,
    /// Datagrams sent.
    pub sent: u64,
}

impl OscOut {
    /// A sink sending to `targets` from an ephemeral local port.
    pub fn new(targets: Vec<SocketAddr>) -> std::io::Result<OscOut> {
        let loopback = targets.iter().all(|t| t.ip().is_loopback());
        let socket = UdpSocket::bind(if loopback { "127.0.0.1:0" } else { "0.0.0.0:0" })?;
        socket.set_nonblocking(true)?;
        Ok(OscOut {
            socket,
            targets,
            failed: 0,
            sent: 0,
        })
    }

    /// Sends `event` to every target (if it is one OSC carries).
    pub fn send(&mut self, event: &Value) {
        let Some(m) = message(event) else {
            return;
        };
        let Ok(bytes) = rosc::encoder::encode(&OscPacket::Message(m)) else {
            self.failed += self.targets.len() as u64;
            return;
        };
        for t in &self.targets {
            match self.socket.send_to(&bytes, t) {
                Ok(_) => self.sent += 1,
                Err(_) => self.failed += 1,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_become_the_documented_messages() {
        let segment = serde_json::json!({"event": "segment", "performer": "a", "action": "walk",
            "style": "masculine", "confidence": 0.75, "start_frame": 4, "end_frame": 860,
            "familiarity": 0.5, "style_familiarity": null});
        let m = message(&segment).unwrap();
        assert_eq!(m.addr, "/motif/segment");
        assert_eq!(
            m.args,
            vec![
                OscType::String("a".into()),
                OscType::String("walk".into()),
                OscType::String("masculine".into()),
                OscType::Float(0.75),
                OscType::Int(4),
                OscType::Int(860),
                OscType::Float(0.5),
                OscType::Float(-1.0)
            ]
        );
        let l = serde_json::json!({"event": "likelihoods", "performer": "a",
            "likelihoods": {"background": 0.25, "walk": 0.75}});
        let m = message(&l).unwrap();
        assert_eq!(m.args.len(), 5);
        assert_eq!(m.args[3], OscType::String("walk".into()));
        assert!(message(&serde_json::json!({"event": "counters"})).is_none());
    }
}
