//! Live re-stylisation in a performer's pipeline (`[restyle]` in the engine config).
//!
//! Each frame the performer sends is restyled as it is taken, at the sender's rate and before
//! the segmenter sees it ([`crate::restyle::live::LiveRestyler`]: Γ by gait phase, weight
//! ramps, fades at the start and end of an action), and sent on at once as `/motif/frame` OSC
//! with the sender's performer name and frame number to `restyle.target`, and recorded to
//! `{record.dir}/{performer}.restyled.bvh` when `restyle.record` is set. No frame waits for a
//! later one, so the stage adds no latency beyond its own computation. The Γ applied is the
//! one for the action the segmenter sees under way (after its `onset`); between actions the
//! last one stays, faded out by the cycle tracker when the steps stop.
//!
//! Style requests (`/motif/style s performer s from s to f weight` on the OSC socket, or
//! `{"command": "style", ...}` on the WebSocket) reach the performer's pipeline through
//! [`super::controls::Controls`]; each is answered by a `style` event (applied) or a
//! `style_refused` event (with the reason) from that performer.

use std::net::{SocketAddr, UdpSocket};

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::input::Input;
use super::record::{Recorder, file_stem};
use crate::codec::osc::StyleCommand;
use crate::recognizer::Recognizer;
use crate::restyle::additive::{Space, StyleDelta};
use crate::restyle::live::LiveRestyler;
use crate::skeleton::Skeleton;
use crate::skeleton::canonical::CanonicalMap;

/// `[restyle]`: live re-stylisation for every performer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiveRestyleConfig {
    /// Where restyled frames go as `/motif/frame` OSC (`host:port`; omit: not sent).
    #[serde(default)]
    pub target: Option<String>,
    /// Also record the restyled frames next to the input's recording (needs `[record]`).
    #[serde(default)]
    pub record: bool,
    /// How Γ is applied: `rotation` (quaternion offsets) or `euler` (the thesis's).
    #[serde(default = "rotation")]
    pub space: Space,
    /// Seconds over which weight and style changes ramp.
    #[serde(default = "ramp")]
    pub ramp_s: f64,
    /// The style pair at start (both or neither); requests change it at run time.
    #[serde(default)]
    pub from: Option<String>,
    /// See `from`.
    #[serde(default)]
    pub to: Option<String>,
    /// The weight at start.
    #[serde(default)]
    pub weight: f64,
}

fn rotation() -> Space {
    Space::Rotation
}
fn ramp() -> f64 {
    0.25
}

impl LiveRestyleConfig {
    /// What is wrong with it (`recording`: whether the config has `[record]`).
    pub fn problems(&self, recording: bool) -> Vec<String> {
        let mut problems = Vec::new();
        if let Some(t) = &self.target
            && t.parse::<SocketAddr>().is_err()
        {
            problems.push(format!(
                "restyle.target = {t:?} is not an address like 127.0.0.1:9100"
            ));
        }
        if self.record && !recording {
            problems.push("restyle.record needs a [record] section (its folder)".into());
        }
        if !(0.0..=10.0).contains(&self.ramp_s) {
            problems.push("restyle.ramp_s must be in [0, 10]".into());
        }
        if !self.weight.is_finite() {
            problems.push("restyle.weight must be a number".into());
        }
        if self.from.is_some() != self.to.is_some() {
            problems.push("restyle.from and restyle.to go together".into());
        }
        problems
    }
}

/// The Γ of every action of `model` for `from → to`, or why there is none.
pub fn deltas_for(model: &Recognizer, from: &str, to: &str) -> Result<Vec<StyleDelta>, String> {
    let found: Vec<StyleDelta> = model
        .restyle
        .iter()
        .filter(|d| d.from == from && d.to == to)
        .cloned()
        .collect();
    if found.is_empty() {
        let mut pairs: Vec<String> = model
            .restyle
            .iter()
            .map(|d| format!("{} → {}", d.from, d.to))
            .collect();
        pairs.sort();
        pairs.dedup();
        return Err(if pairs.is_empty() {
            "the model has no style differences (train it with [restyle])".into()
        } else {
            format!(
                "the model has no Γ for {from} → {to}; it has {}",
                pairs.join(", ")
            )
        });
    }
    Ok(found)
}

/// The stage in one performer's pipeline.
pub struct Stage {
    performer: String,
    restyler: LiveRestyler,
    out: Vec<f64>,
    socket: Option<(UdpSocket, SocketAddr)>,
    /// The datagram of the frame being sent, reused from frame to frame.
    datagram: Vec<u8>,
    recorder: Option<Recorder>,
    /// Frames sent, and sends that failed.
    sent: u64,
    failed: u64,
}

impl Stage {
    /// The stage for `performer` on `skeleton` (mapped by `map`) at the sender's `fps`;
    /// `record_dir` when restyled frames are recorded.
    pub fn new(
        config: &LiveRestyleConfig,
        performer: &str,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        fps: f64,
        record_dir: Option<&std::path::Path>,
    ) -> Result<Stage, String> {
        let restyler = LiveRestyler::new(skeleton, map, fps, config.space, config.ramp_s)
            .map_err(|e| e.to_string())?;
        let socket = match &config.target {
            Some(t) => {
                let target: SocketAddr = t.parse().map_err(|e| format!("restyle.target: {e}"))?;
                let bind = if target.is_ipv4() {
                    "127.0.0.1:0"
                } else {
                    "[::1]:0"
                };
                let socket = UdpSocket::bind(bind).map_err(|e| format!("restyle socket: {e}"))?;
                socket
                    .set_nonblocking(true)
                    .map_err(|e| format!("restyle socket: {e}"))?;
                Some((socket, target))
            }
            None => None,
        };
        let recorder = match record_dir {
            Some(dir) if config.record => Some(
                Recorder::named(dir, &format!("{}.restyled", file_stem(performer)), skeleton)
                    .map_err(|e| format!("recording the restyled frames: {e}"))?,
            ),
            _ => None,
        };
        Ok(Stage {
            performer: performer.to_string(),
            restyler,
            out: vec![0.0; skeleton.channel_count()],
            socket,
            datagram: Vec::new(),
            recorder,
            sent: 0,
            failed: 0,
        })
    }

    /// Applies a request; returns the event that answers it.
    pub fn command(&mut self, model: &Recognizer, command: &StyleCommand) -> Value {
        let applied = deltas_for(model, &command.from, &command.to).and_then(|deltas| {
            self.restyler
                .set_style(&deltas, command.weight)
                .map_err(|e| e.to_string())
        });
        answer(&self.performer, command, applied)
    }

    /// Restyles and sends one frame; `action` is the action under way, if known.
    pub fn frame(&mut self, input: &Input, action: Option<&str>) {
        if input.values.iter().any(|v| !v.is_finite()) {
            return;
        }
        self.restyler.observe_action(action);
        self.restyler.process(&input.values, &mut self.out);
        if let Some((socket, target)) = &self.socket {
            crate::codec::osc::encode_frame_into(
                &mut self.datagram,
                &self.performer,
                input.number,
                &self.out,
                input.capture_time,
            );
            match socket.send_to(&self.datagram, target) {
                Ok(_) => self.sent += 1,
                Err(e) => {
                    if self.failed == 0 {
                        tracing::warn!(performer = %self.performer, "restyled frames: {e}");
                    }
                    self.failed += 1;
                }
            }
        }
        if let Some(r) = &mut self.recorder {
            if let Err(e) = r.push_values(input, &self.out) {
                tracing::error!(performer = %self.performer, "restyled recording stopped: {e}");
                self.recorder = None;
            }
        }
    }

    /// The latest frame as restyled (all zeros before the first).
    pub fn output(&self) -> &[f64] {
        &self.out
    }

    /// Forgets the stream after a gap (Γ fades in again).
    pub fn reset(&mut self) {
        self.restyler.reset();
    }

    /// The restyler (for its weight and phase).
    pub fn restyler(&self) -> &LiveRestyler {
        &self.restyler
    }

    /// Restyled frames sent, and sends that failed.
    pub fn sent(&self) -> (u64, u64) {
        (self.sent, self.failed)
    }

    /// Writes the restyled recording at `fps`.
    pub fn finish(&mut self, fps: f64) {
        if let Some(r) = self.recorder.take() {
            match r.finish(fps) {
                Ok(path) => {
                    tracing::info!(performer = %self.performer, "recorded {}", path.display())
                }
                Err(e) => tracing::error!(performer = %self.performer, "restyled recording: {e}"),
            }
        }
    }
}

/// The `style` or `style_refused` event answering `command`.
pub fn answer(performer: &str, command: &StyleCommand, applied: Result<(), String>) -> Value {
    match applied {
        Ok(()) => json!({
            "event": "style", "performer": performer, "from": command.from,
            "to": command.to, "weight": command.weight,
        }),
        Err(reason) => json!({
            "event": "style_refused", "performer": performer, "from": command.from,
            "to": command.to, "weight": command.weight, "reason": reason,
        }),
    }
}
