//! Live re-stylisation in a performer's pipeline (`[restyle]` in the engine config).
//!
//! Each frame the performer sends is restyled as it is taken, at the sender's rate and before
//! the segmenter sees it ([`crate::restyle::live::LiveRestyler`]: Γ by gait phase, weight
//! ramps, fades at the start and end of an action), and comes out of the pipeline at once as a
//! [`super::Restyled`] frame, which the engine sends as `/motif/frame` OSC with the sender's
//! performer name and frame number to `restyle.target`, and records to
//! `{record.dir}/{performer}.restyled.bvh` when `restyle.record` is set. No frame waits for a
//! later one, so the stage adds no latency beyond its own computation. The Γ applied is the
//! one for the action the segmenter sees under way (after its `onset`); between actions the
//! last one stays, faded out by the cycle tracker when the steps stop.
//!
//! Style requests (`/motif/style s performer s from s to f weight` on the OSC socket, or
//! `{"command": "style", ...}` on the WebSocket) reach the performer's pipeline through
//! [`super::controls::Controls`]; each is answered by a `style` event (applied) or a
//! `style_refused` event (with the reason) from that performer.

use std::net::SocketAddr;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::event::{Event, StyleAnswer};
use crate::codec::osc::StyleCommand;
use crate::recognizer::Recognizer;
use crate::restyle::additive::{LIVE_WEIGHTS, Space, StyleDelta};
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
        if !LIVE_WEIGHTS.contains(&self.weight) {
            problems.push(format!(
                "restyle.weight must be in [{}, {}]",
                LIVE_WEIGHTS.start(),
                LIVE_WEIGHTS.end()
            ));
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
    performer: Arc<str>,
    restyler: LiveRestyler,
    out: Vec<f64>,
}

impl Stage {
    /// The stage for `performer` on `skeleton` (mapped by `map`) at the sender's `fps`.
    pub fn new(
        config: &LiveRestyleConfig,
        performer: &Arc<str>,
        skeleton: &Skeleton,
        map: &CanonicalMap,
        fps: f64,
    ) -> Result<Stage, String> {
        let restyler = LiveRestyler::new(skeleton, map, fps, config.space, config.ramp_s)
            .map_err(|e| e.to_string())?;
        Ok(Stage {
            performer: performer.clone(),
            restyler,
            out: vec![0.0; skeleton.channel_count()],
        })
    }

    /// Applies a request; returns the event that answers it.
    pub fn command(&mut self, model: &Recognizer, command: &StyleCommand) -> Event {
        let applied = deltas_for(model, &command.from, &command.to).and_then(|deltas| {
            self.restyler
                .set_style(&deltas, command.weight)
                .map_err(|e| e.to_string())
        });
        answer(&self.performer, command, applied)
    }

    /// Restyles one frame (see [`Self::output`]); `action` is the action under way, if known.
    /// Says whether it did (a frame with a non-finite value is not restyled).
    pub fn frame(&mut self, values: &[f64], action: Option<&str>) -> bool {
        if values.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.restyler.observe_action(action);
        self.restyler.process(values, &mut self.out);
        true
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
}

/// The `style` event answering `command`: applied, or refused with the reason.
pub fn answer(performer: &Arc<str>, command: &StyleCommand, applied: Result<(), String>) -> Event {
    Event::Style(StyleAnswer {
        performer: performer.clone(),
        from: command.from.clone(),
        to: command.to.clone(),
        weight: command.weight,
        refused: applied.err(),
    })
}
