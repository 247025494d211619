//! What a performer's pipeline reports, as typed values (`docs/PROTOCOL.md` gives their JSON).
//!
//! An [`Event`] carries what its sinks need and nothing they would have to look up: names are
//! shared `Arc<str>`s of the model's [`Classes`], and numbers that come in a list (likelihoods,
//! scores, joint positions) sit in recycled buffers ([`super::recycle::Buffers`]), so building
//! one allocates nothing once the pipeline has warmed up. Each sink turns events into its own
//! wire format; [`Event`]'s `Serialize` is the JSON one, key for key what the engine has always
//! written.

use std::sync::Arc;

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};

use crate::segment::{InputCounts, Segmenter};

/// The model's class names, shared by every event of a pipeline.
#[derive(Debug, Clone, PartialEq)]
pub struct Classes {
    /// Index 0 the background, then the actions (the segmenter's order).
    pub actions: Vec<Arc<str>>,
    /// Each action's style names (none for the background).
    pub styles: Vec<Vec<Arc<str>>>,
}

impl Classes {
    /// The names `segmenter` reports under.
    pub fn of(segmenter: &Segmenter) -> Classes {
        let count = segmenter.likelihoods().len();
        Classes {
            actions: (0..count)
                .map(|a| Arc::from(segmenter.action_name(a)))
                .collect(),
            styles: (0..count)
                .map(|a| {
                    (0..segmenter.style_scores(a).len())
                        .map(|s| Arc::from(segmenter.style_name(a, s)))
                        .collect()
                })
                .collect(),
        }
    }
}

/// A list of numbers in an event (see [`super::recycle::Buffers`]).
pub type Values = Arc<Vec<f64>>;

/// An onset or its cancellation.
#[derive(Debug, Clone, PartialEq)]
pub struct Onset {
    /// The performer (none offline).
    pub performer: Option<Arc<str>>,
    /// The action that seems under way.
    pub action: Arc<str>,
    /// Its estimated first frame (the input's numbering).
    pub start_frame: u64,
    /// The input frame that had arrived when the event was sent.
    pub frame: u64,
    /// `frame` in seconds.
    pub time: f64,
}

/// Which model leads now, and every model's normalised likelihood.
#[derive(Debug, Clone, PartialEq)]
pub struct Likelihoods {
    /// The performer (none offline).
    pub performer: Option<Arc<str>>,
    /// The names of `values` (the background first).
    pub classes: Arc<Classes>,
    /// The input frame whose motion was scored.
    pub frame: u64,
    /// `frame` in seconds.
    pub time: f64,
    /// The leading model's index in `classes.actions`.
    pub leader: usize,
    /// How far into the leading action the performer seems to be, 0..1.
    pub phase: f64,
    /// One per model, in `classes.actions` order.
    pub values: Values,
}

/// A decided segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The performer (none offline).
    pub performer: Option<Arc<str>>,
    /// The names of `action`, `style` and the scores.
    pub classes: Arc<Classes>,
    /// Index in `classes.actions`.
    pub action: usize,
    /// Index in `classes.styles[action]`.
    pub style: Option<usize>,
    /// First and last input frame of the motion (inclusive).
    pub start_frame: u64,
    /// See `start_frame`.
    pub end_frame: u64,
    /// `start_frame` and `end_frame` in seconds.
    pub start_time: f64,
    /// See `start_time`.
    pub end_time: f64,
    /// The segmenter's [`crate::segment::Segment`] measures.
    pub confidence: f64,
    /// See `confidence`.
    pub style_confidence: Option<f64>,
    /// See `confidence`.
    pub familiarity: Option<f64>,
    /// See `confidence`.
    pub style_familiarity: Option<f64>,
    /// Per-frame log-likelihood of each action (`classes.actions[1..]`).
    pub action_scores: Values,
    /// Per-frame log-likelihood of each of the action's styles.
    pub style_scores: Values,
    /// The input frame that had arrived when the segment was decided.
    pub decided_frame: u64,
    /// Seconds from the segment's end to its decision.
    pub latency_s: f64,
}

/// Global joint positions for the monitor's figure (see [`super::pose`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The performer.
    pub performer: Arc<str>,
    /// The input frame.
    pub frame: u64,
    /// Its time in seconds, to the millisecond.
    pub time: f64,
    /// Each point's parent, -1 for a root.
    pub parents: Arc<[i64]>,
    /// x, y, z of each point, to 0.1.
    pub joints: Values,
    /// The same for the restyled frame, when re-stylisation is on.
    pub restyled: Option<Values>,
}

/// A style request and its answer.
#[derive(Debug, Clone, PartialEq)]
pub struct StyleAnswer {
    /// The performer asked.
    pub performer: Arc<str>,
    /// The style pair asked for.
    pub from: String,
    /// See `from`.
    pub to: String,
    /// The weight asked for.
    pub weight: f64,
    /// Why it was refused (`None`: applied).
    pub refused: Option<String>,
}

/// A performer's last word: what happened to its frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Counters {
    /// The performer.
    pub performer: Arc<str>,
    /// The input rate, once known.
    pub fps: Option<f64>,
    /// The frames' fate.
    pub counts: InputCounts,
    /// p50, p99 and max of the frames' latencies (µs), when any were noted.
    pub latency_us: Option<[u64; 3]>,
}

/// What the engine's sources saw, at the end.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SourceReport {
    /// Datagrams received.
    pub datagrams: u64,
    /// Frames routed to a performer.
    pub frames: u64,
    /// Rejected datagrams or messages, by reason.
    pub rejected: std::collections::BTreeMap<&'static str, u64>,
    /// Receive errors of the source sockets.
    pub source_errors: u64,
    /// Performers retired after `limits.performer_idle_s` without a frame.
    pub retired: u64,
    /// Skeletons taken over the wire (`/motif/skeleton`) that changed a performer's.
    pub skeletons: u64,
}

/// One event.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// An action seems under way.
    Onset(Onset),
    /// An onset that will not become a segment.
    Cancel(Onset),
    /// Every `likelihoods_every` model frames.
    Likelihoods(Likelihoods),
    /// A decided segment.
    Segment(Segment),
    /// A pose for the monitor.
    Pose(Pose),
    /// The answer to a style request (applied or refused).
    Style(StyleAnswer),
    /// A performer's counters at its end.
    Counters(Counters),
    /// The sources' counters at the engine's end.
    Source(SourceReport),
}

impl Event {
    /// Its `event` name: `onset`, `cancel`, `likelihoods`, `segment`, `pose`, `style`,
    /// `style_refused`, `counters` or `source`.
    pub fn kind(&self) -> &'static str {
        match self {
            Event::Onset(_) => "onset",
            Event::Cancel(_) => "cancel",
            Event::Likelihoods(_) => "likelihoods",
            Event::Segment(_) => "segment",
            Event::Pose(_) => "pose",
            Event::Style(a) if a.refused.is_some() => "style_refused",
            Event::Style(_) => "style",
            Event::Counters(_) => "counters",
            Event::Source(_) => "source",
        }
    }

    /// The performer it is about (none for `source`, or offline).
    pub fn performer(&self) -> Option<&str> {
        match self {
            Event::Onset(e) | Event::Cancel(e) => e.performer.as_deref(),
            Event::Likelihoods(e) => e.performer.as_deref(),
            Event::Segment(e) => e.performer.as_deref(),
            Event::Pose(e) => Some(&e.performer),
            Event::Style(e) => Some(&e.performer),
            Event::Counters(e) => Some(&e.performer),
            Event::Source(_) => None,
        }
    }

    /// Whether a sink may drop it rather than wait (poses and likelihoods come again soon).
    pub fn droppable(&self) -> bool {
        matches!(self, Event::Pose(_) | Event::Likelihoods(_))
    }
}

/// Names and values as one JSON object.
struct Named<'a, N>(N, &'a [f64]);

impl<'a, N: Iterator<Item = &'a Arc<str>> + Clone> Serialize for Named<'a, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.1.len()))?;
        for (name, value) in self.0.clone().zip(self.1) {
            map.serialize_entry(&**name, value)?;
        }
        map.end()
    }
}

/// Flat x, y, z triples as a list of three-element lists.
struct Points<'a>(&'a [f64]);

impl Serialize for Points<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.0.len() / 3))?;
        for p in self.0.chunks_exact(3) {
            seq.serialize_element(p)?;
        }
        seq.end()
    }
}

/// `counters` as JSON: the counts' own fields in the middle.
#[derive(Serialize)]
struct CountersJson<'a> {
    event: &'static str,
    performer: &'a str,
    fps: Option<f64>,
    #[serde(flatten)]
    counts: &'a InputCounts,
    #[serde(skip_serializing_if = "Option::is_none")]
    latency_us: Option<Latency>,
}

#[derive(Serialize)]
struct Latency {
    p50: u64,
    p99: u64,
    max: u64,
}

impl Serialize for Event {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Event::Counters(c) => CountersJson {
                event: "counters",
                performer: &c.performer,
                fps: c.fps,
                counts: &c.counts,
                latency_us: c
                    .latency_us
                    .map(|[p50, p99, max]| Latency { p50, p99, max }),
            }
            .serialize(s),
            _ => {
                let mut map = s.serialize_map(None)?;
                map.serialize_entry("event", self.kind())?;
                self.entries(&mut map)?;
                map.end()
            }
        }
    }
}

impl Event {
    /// Every key after `event`, in the order the engine has always written them.
    fn entries<M: SerializeMap>(&self, map: &mut M) -> Result<(), M::Error> {
        match self {
            Event::Onset(e) | Event::Cancel(e) => {
                map.serialize_entry("action", &*e.action)?;
                map.serialize_entry("start_frame", &e.start_frame)?;
                map.serialize_entry("frame", &e.frame)?;
                map.serialize_entry("time", &e.time)?;
                trailing_performer(map, &e.performer)
            }
            Event::Likelihoods(e) => {
                map.serialize_entry("frame", &e.frame)?;
                map.serialize_entry("time", &e.time)?;
                map.serialize_entry("leader", &*e.classes.actions[e.leader])?;
                map.serialize_entry("phase", &e.phase)?;
                let names = e.classes.actions.iter();
                map.serialize_entry("likelihoods", &Named(names, &e.values))?;
                trailing_performer(map, &e.performer)
            }
            Event::Segment(e) => segment_entries(map, e),
            Event::Pose(e) => {
                map.serialize_entry("performer", &*e.performer)?;
                map.serialize_entry("frame", &e.frame)?;
                map.serialize_entry("time", &e.time)?;
                map.serialize_entry("parents", &*e.parents)?;
                map.serialize_entry("joints", &Points(&e.joints))?;
                map.serialize_entry("restyled", &e.restyled.as_deref().map(|r| Points(r)))
            }
            Event::Style(e) => {
                map.serialize_entry("performer", &*e.performer)?;
                map.serialize_entry("from", &e.from)?;
                map.serialize_entry("to", &e.to)?;
                map.serialize_entry("weight", &e.weight)?;
                match &e.refused {
                    Some(reason) => map.serialize_entry("reason", reason),
                    None => Ok(()),
                }
            }
            Event::Source(e) => {
                map.serialize_entry("datagrams", &e.datagrams)?;
                map.serialize_entry("frames", &e.frames)?;
                map.serialize_entry("rejected", &e.rejected)?;
                map.serialize_entry("source_errors", &e.source_errors)?;
                map.serialize_entry("retired", &e.retired)?;
                map.serialize_entry("skeletons", &e.skeletons)
            }
            Event::Counters(_) => Ok(()),
        }
    }
}

fn trailing_performer<M: SerializeMap>(
    map: &mut M,
    performer: &Option<Arc<str>>,
) -> Result<(), M::Error> {
    match performer {
        Some(p) => map.serialize_entry("performer", &**p),
        None => Ok(()),
    }
}

fn segment_entries<M: SerializeMap>(map: &mut M, e: &Segment) -> Result<(), M::Error> {
    let classes = &e.classes;
    map.serialize_entry("action", &*classes.actions[e.action])?;
    let styles = &classes.styles[e.action];
    map.serialize_entry("style", &e.style.map(|i| &*styles[i]))?;
    map.serialize_entry("start_frame", &e.start_frame)?;
    map.serialize_entry("end_frame", &e.end_frame)?;
    map.serialize_entry("start_time", &e.start_time)?;
    map.serialize_entry("end_time", &e.end_time)?;
    map.serialize_entry("confidence", &e.confidence)?;
    map.serialize_entry("style_confidence", &e.style_confidence)?;
    map.serialize_entry("familiarity", &e.familiarity)?;
    map.serialize_entry("style_familiarity", &e.style_familiarity)?;
    let actions = classes.actions[1..].iter();
    map.serialize_entry("action_scores", &Named(actions, &e.action_scores))?;
    map.serialize_entry("style_scores", &Named(styles.iter(), &e.style_scores))?;
    map.serialize_entry("decided_frame", &e.decided_frame)?;
    map.serialize_entry("latency_s", &e.latency_s)?;
    trailing_performer(map, &e.performer)
}
