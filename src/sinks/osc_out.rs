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

use crate::pipeline::event::Event;

/// The OSC message for an event, if it has one (`counters`, `pose`, `style` and `source` do
/// not). A number JSON would write as `null` (not finite) is sent as 0, a familiarity as −1.
pub fn message(event: &Event) -> Option<OscMessage> {
    let text = |t: Option<&str>| OscType::String(t.unwrap_or("").to_string());
    let int = |n: u64| OscType::Int(n.min(i32::MAX as u64) as i32);
    let finite = |x: f64| Some(x).filter(|x| x.is_finite());
    let float = |x: f64| OscType::Float(finite(x).unwrap_or(0.0) as f32);
    let share = |x: Option<f64>| OscType::Float(x.and_then(finite).map_or(-1.0, |f| f as f32));
    let (addr, args) = match event {
        Event::Segment(e) => {
            let styles = &e.classes.styles[e.action];
            (
                "/motif/segment",
                vec![
                    text(e.performer.as_deref()),
                    text(Some(&e.classes.actions[e.action])),
                    text(e.style.map(|i| &*styles[i])),
                    float(e.confidence),
                    int(e.start_frame),
                    int(e.end_frame),
                    share(e.familiarity),
                    share(e.style_familiarity),
                ],
            )
        }
        Event::Onset(e) | Event::Cancel(e) => (
            if matches!(event, Event::Onset(_)) {
                "/motif/onset"
            } else {
                "/motif/cancel"
            },
            vec![
                text(e.performer.as_deref()),
                text(Some(&e.action)),
                int(e.start_frame),
                int(e.frame),
            ],
        ),
        Event::Likelihoods(e) => {
            let mut args = vec![text(e.performer.as_deref())];
            for (class, value) in e.classes.actions.iter().zip(e.values.iter()) {
                args.push(OscType::String(class.to_string()));
                args.push(float(*value));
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
    pub fn send(&mut self, event: &Event) {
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
    use std::sync::Arc;

    #[test]
    fn events_become_the_documented_messages() {
        use crate::pipeline::event::{Classes, Likelihoods, Segment};
        let name = |n: &str| -> Arc<str> { Arc::from(n) };
        let classes = Arc::new(Classes {
            actions: vec![name("background"), name("walk")],
            styles: vec![vec![], vec![name("feminine"), name("masculine")]],
        });
        let segment = Event::Segment(Segment {
            performer: Some(name("a")),
            classes: classes.clone(),
            action: 1,
            style: Some(1),
            start_frame: 4,
            end_frame: 860,
            start_time: 0.0,
            end_time: 7.0,
            confidence: 0.75,
            style_confidence: None,
            familiarity: Some(0.5),
            style_familiarity: None,
            action_scores: Arc::new(vec![-3.0]),
            style_scores: Arc::new(vec![-4.0, -3.5]),
            decided_frame: 900,
            latency_s: 0.3,
        });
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
        let l = Event::Likelihoods(Likelihoods {
            performer: Some(name("a")),
            classes,
            frame: 0,
            time: 0.0,
            leader: 1,
            phase: 0.0,
            values: Arc::new(vec![0.25, 0.75]),
        });
        let m = message(&l).unwrap();
        assert_eq!(m.args.len(), 5);
        assert_eq!(m.args[3], OscType::String("walk".into()));
        assert_eq!(m.args[4], OscType::Float(0.75));
        let source = Event::Source(Default::default());
        assert!(message(&source).is_none());
    }
}
