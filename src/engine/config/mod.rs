//! The engine's configuration (`config/default.toml`, `config/examples/*.toml`).
//!
//! Relative paths in a config file are taken from the file's own folder, so a config works from
//! any current directory. Every listener binds to 127.0.0.1 unless the file names another
//! address. [`EngineConfig::load`] reads, checks and resolves a file, listing every problem at
//! once.

use crate::pipeline::stream::StreamLimits;
use crate::sinks::start::Sink;
use crate::transforms::bounds::ValueLimits;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};

pub use crate::pipeline::input::{Rate, SNAP_RATES};
use crate::sinks::config::address;
pub use crate::sinks::config::{
    EVENT_TYPES, MqttConfig, OutputConfig, RecordConfig, WebSocketConfig, host_port,
};

/// The OSC/UDP source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OscConfig {
    /// Address to listen on (`127.0.0.1:9100`; port 0 picks a free port).
    pub bind: String,
}

/// The Vicon Tracker UDP object stream source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViconConfig {
    /// Address to listen on (Tracker sends to port 51001).
    pub bind: String,
    /// The performer its frames belong to.
    #[serde(default = "vicon_performer")]
    pub performer: String,
    /// Tracker object name → joint of the performer's skeleton, by its name or its canonical
    /// name (`hips`, `left_foot`; for a marker performer, the marker). Omit: objects named like
    /// joints are those joints.
    #[serde(default)]
    pub objects: std::collections::BTreeMap<String, String>,
    /// Skeleton units per millimetre (0.1 for a skeleton in centimetres).
    #[serde(default = "per_mm")]
    pub units_per_mm: f64,
}

fn vicon_performer() -> String {
    "vicon".into()
}

fn per_mm() -> f64 {
    0.1
}

/// What every performer gets unless its own entry says otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Defaults {
    /// The model file.
    pub model: PathBuf,
    /// A BVH file whose hierarchy is the performers' skeleton (its motion is not used).
    pub skeleton: PathBuf,
    /// Frame rate of incoming frames.
    #[serde(default)]
    pub fps: Rate,
}

/// A declared performer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerformerConfig {
    /// The name senders use (`s performer` in OSC).
    pub name: String,
    /// Its model (default: `defaults.model`).
    #[serde(default)]
    pub model: Option<PathBuf>,
    /// Its skeleton (default: `defaults.skeleton`).
    #[serde(default)]
    pub skeleton: Option<PathBuf>,
    /// Its rate (default: `defaults.fps`).
    #[serde(default)]
    pub fps: Option<Rate>,
    /// A marker performer: the canonical joint of each marker of its `/motif/markers` frames, in
    /// order (its model must use position features, e.g. `models/markers.motif`; `skeleton` is
    /// then not used).
    #[serde(default)]
    pub markers: Option<Vec<crate::skeleton::canonical::CanonicalJoint>>,
    /// The world's up axis of its marker positions.
    #[serde(default)]
    pub up: crate::skeleton::canonical::UpAxis,
    /// Its `likelihoods` event rate in model frames (default: `output.likelihoods_every`).
    #[serde(default)]
    pub likelihoods_every: Option<u64>,
}

/// Safety limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Largest datagram taken, in bytes; longer ones are rejected.
    #[serde(default = "max_datagram")]
    pub max_datagram: usize,
    /// Most performers at once; frames for more are rejected.
    #[serde(default = "max_performers")]
    pub max_performers: usize,
    /// Frames queued per performer before new ones are dropped (and counted).
    #[serde(default = "queue")]
    pub queue: usize,
    /// Seconds between counter reports in the log (0: only at shutdown).
    #[serde(default = "report_every")]
    pub report_every_s: f64,
    /// Worker threads that run the performers' pipelines (0: one per core).
    #[serde(default)]
    pub workers: usize,
    /// A frame more than this many seconds before the newest of its performer's stream starts
    /// a new stream (the sender restarted its numbering); less late, it is a reordered frame.
    #[serde(default = "reorder_window")]
    pub reorder_window_s: f64,
    /// A frame more than this many seconds after the newest starts a new stream.
    #[serde(default = "max_jump")]
    pub max_jump_s: f64,
    /// A frame with a rotation beyond this many degrees is dropped (`out_of_range`).
    #[serde(default = "max_angle")]
    pub max_angle_deg: f64,
    /// A frame with a position beyond this (the skeleton's length unit) is dropped.
    #[serde(default = "max_position")]
    pub max_position: f64,
    /// Seconds without a frame after which a performer's open segment is settled (an onset
    /// cancelled); frames after that start a new stream.
    #[serde(default = "silence")]
    pub silence_s: f64,
    /// Seconds without a frame after which a performer not named in the config is retired
    /// (its last `counters` event written, its slot freed).
    #[serde(default = "performer_idle")]
    pub performer_idle_s: f64,
}

fn silence() -> f64 {
    0.5
}
fn performer_idle() -> f64 {
    30.0
}
/// The longest performer name taken, in bytes.
pub const MAX_NAME: usize = 64;

/// Whether `name` may name a performer: not empty, at most [`MAX_NAME`] bytes, and no control
/// characters (a newline in a name used to inject lines into `/metrics`). Frames for any
/// other name are rejected (`bad_performer_name`).
pub fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.len() <= MAX_NAME && !name.chars().any(char::is_control)
}

/// The most performers a config may allow: each holds about 1.7 MB once its minute of
/// observations has filled (256 performers: 435 MB resident, `docs/SOAK.md`), so 2,048 of
/// them would hold about 3.5 GB (derived from that figure, not measured at 2,048).
pub const MAX_PERFORMERS: usize = 2_048;

fn max_angle() -> f64 {
    ValueLimits::default().max_angle_deg
}
fn max_position() -> f64 {
    ValueLimits::default().max_position
}

fn reorder_window() -> f64 {
    StreamLimits::default().reorder_window_s
}
fn max_jump() -> f64 {
    StreamLimits::default().max_jump_s
}

fn max_datagram() -> usize {
    65_507
}
fn max_performers() -> usize {
    64
}
fn queue() -> usize {
    4096
}
fn report_every() -> f64 {
    10.0
}

impl Limits {
    /// What is wrong with the limits, with `declared` performers in the config.
    fn problems(&self, declared: usize) -> Vec<String> {
        let checks = [
            (
                (64..=65_507).contains(&self.max_datagram),
                "limits.max_datagram must be in [64, 65507]",
            ),
            (
                (1..=MAX_PERFORMERS).contains(&self.max_performers),
                "limits.max_performers must be in [1, 2048]",
            ),
            (
                (0.05..=3_600.0).contains(&self.silence_s),
                "limits.silence_s must be in [0.05, 3600] seconds",
            ),
            (
                (1.0..=86_400.0).contains(&self.performer_idle_s)
                    && self.performer_idle_s >= self.silence_s,
                "limits.performer_idle_s must be in [1, 86400] seconds and at least limits.silence_s",
            ),
            (
                (16..=1_000_000).contains(&self.queue),
                "limits.queue must be in [16, 1000000]",
            ),
            (
                self.report_every_s >= 0.0 && self.report_every_s.is_finite(),
                "limits.report_every_s must be 0 or more",
            ),
            (
                self.workers <= 256,
                "limits.workers must be in [0, 256] (0: one per core)",
            ),
            (
                declared <= self.max_performers,
                "more performers declared than limits.max_performers",
            ),
        ];
        checks
            .into_iter()
            .filter(|(ok, _)| !ok)
            .map(|(_, what)| what.to_string())
            .chain(self.stream().problems("limits."))
            .chain(self.values().problems("limits."))
            .collect()
    }

    /// The largest values a frame may have.
    pub fn values(&self) -> ValueLimits {
        ValueLimits {
            max_angle_deg: self.max_angle_deg,
            max_position: self.max_position,
        }
    }

    /// When a performer's frame starts a new stream.
    pub fn stream(&self) -> StreamLimits {
        StreamLimits {
            reorder_window_s: self.reorder_window_s,
            max_jump_s: self.max_jump_s,
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_datagram: max_datagram(),
            max_performers: max_performers(),
            queue: queue(),
            report_every_s: report_every(),
            reorder_window_s: reorder_window(),
            max_jump_s: max_jump(),
            max_angle_deg: max_angle(),
            max_position: max_position(),
            silence_s: silence(),
            performer_idle_s: performer_idle(),
            workers: 0,
        }
    }
}

/// A whole engine config file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineConfig {
    /// The OSC source.
    pub osc: OscConfig,
    /// The Vicon Tracker source (omit: none).
    #[serde(default)]
    pub vicon: Option<ViconConfig>,
    /// The WebSocket sink (omit: none).
    #[serde(default)]
    pub websocket: Option<WebSocketConfig>,
    /// The MQTT sink (omit: none).
    #[serde(default)]
    pub mqtt: Option<MqttConfig>,
    /// Defaults for every performer.
    pub defaults: Defaults,
    /// Declared performers.
    #[serde(default)]
    pub performers: Vec<PerformerConfig>,
    /// Event output.
    #[serde(default)]
    pub output: OutputConfig,
    /// Recording (omit: none).
    #[serde(default)]
    pub record: Option<RecordConfig>,
    /// Live re-stylisation (omit: none).
    #[serde(default)]
    pub restyle: Option<crate::pipeline::restyle::LiveRestyleConfig>,
    /// Limits.
    #[serde(default)]
    pub limits: Limits,
    /// The segmenter's settings for every performer (omit: the defaults; the `likelihoods`
    /// rate is `output.likelihoods_every`).
    #[serde(default)]
    pub segmenter: crate::segment::SegmenterConfig,
}

impl EngineConfig {
    /// Reads `path`, checks every value (listing every problem) and resolves relative paths
    /// against the file's folder.
    pub fn load(path: &Path) -> Result<EngineConfig, ConfigError> {
        let mut config: EngineConfig = config::read_toml(path)?;
        let base = path.parent().unwrap_or(Path::new("."));
        config.resolve(base);
        config.validate(&path.display().to_string())?;
        Ok(config)
    }

    /// The sinks this config chooses: JSON lines to `out`, then OSC out, MQTT and the
    /// WebSocket (its classes those of `model`, the default model), each one configured. A
    /// target that does not parse (only in a config that was not validated) is an error.
    pub fn sinks(
        &self,
        out: Box<dyn std::io::Write + Send>,
        model: &crate::recognizer::Recognizer,
    ) -> Result<Vec<Sink>, String> {
        let mut sinks = vec![Sink::Lines(out)];
        let targets = self
            .output
            .osc
            .iter()
            .enumerate()
            .map(|(i, t)| {
                t.parse::<std::net::SocketAddr>()
                    .map_err(|e| format!("output.osc[{i}] = {t:?}: {e}"))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if !targets.is_empty() {
            sinks.push(Sink::Osc(targets));
        }
        if let Some(m) = &self.mqtt {
            sinks.push(Sink::Mqtt(m.clone()));
        }
        if self.record.is_some() {
            sinks.push(Sink::Record);
        }
        if let Some(w) = &self.websocket {
            sinks.push(Sink::WebSocket {
                config: w.clone(),
                classes: crate::sinks::ws::classes(model),
                restyle: self.restyle.is_some(),
            });
        }
        Ok(sinks)
    }

    /// Makes relative paths relative to `base`.
    pub fn resolve(&mut self, base: &Path) {
        let fix = |p: &mut PathBuf| {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        };
        fix(&mut self.defaults.model);
        fix(&mut self.defaults.skeleton);
        for p in &mut self.performers {
            if let Some(m) = &mut p.model {
                fix(m);
            }
            if let Some(s) = &mut p.skeleton {
                fix(s);
            }
        }
        if let Some(r) = &mut self.record {
            fix(&mut r.dir);
        }
        if self.output.jsonl != "-" {
            let mut p = PathBuf::from(&self.output.jsonl);
            fix(&mut p);
            self.output.jsonl = p.display().to_string();
        }
    }

    /// Every problem in the config, or `Ok`.
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let mut problems = Vec::new();
        address("osc.bind", &self.osc.bind, &mut problems);
        if let Some(w) = &self.websocket {
            problems.extend(w.problems());
        }
        if let Some(m) = &self.mqtt {
            problems.extend(m.problems());
        }
        for (i, target) in self.output.osc.iter().enumerate() {
            address(&format!("output.osc[{i}]"), target, &mut problems);
        }
        if let Some(v) = &self.vicon {
            address("vicon.bind", &v.bind, &mut problems);
            if v.performer.trim().is_empty() {
                problems.push("vicon.performer is empty".into());
            }
            if !(v.units_per_mm > 0.0 && v.units_per_mm.is_finite()) {
                problems.push("vicon.units_per_mm must be positive".into());
            }
        }
        if let Some(r) = &self.restyle {
            problems.extend(r.problems(self.record.is_some()));
        }
        self.file_and_performer_problems(&mut problems);
        problems.extend(self.limits.problems(self.performers.len()));
        let segmenter = &self.segmenter;
        problems.extend(
            segmenter
                .problems()
                .iter()
                .map(|p| format!("segmenter.{p}")),
        );
        if segmenter.likelihood_every != 0 {
            problems
                .push("segmenter.likelihood_every: set output.likelihoods_every instead".into());
        }
        config::problems_to_result(origin, problems)
    }

    /// The defaults' and the declared performers' problems: files, rates, names, markers.
    fn file_and_performer_problems(&self, problems: &mut Vec<String>) {
        let mut check = |ok: bool, what: String| {
            if !ok {
                problems.push(what);
            }
        };
        let file =
            |key: &str, p: &Path| (p.is_file(), format!("{key}: {} is not a file", p.display()));
        let (ok, what) = file("defaults.model", &self.defaults.model);
        check(ok, what);
        let (ok, what) = file("defaults.skeleton", &self.defaults.skeleton);
        check(ok, what);
        let rate_ok = |r: &Rate| match r {
            Rate::Auto => true,
            Rate::Fixed(f) => *f > 0.0 && f.is_finite() && *f <= 10_000.0,
        };
        check(
            rate_ok(&self.defaults.fps),
            "defaults.fps must be \"auto\" or a rate in (0, 10000]".into(),
        );
        let mut names = BTreeSet::new();
        for (i, p) in self.performers.iter().enumerate() {
            let key = format!("performers[{i}]");
            check(!p.name.trim().is_empty(), format!("{key}.name is empty"));
            check(
                p.name.is_empty() || valid_name(&p.name),
                format!("{key}.name is longer than {MAX_NAME} bytes or has a control character"),
            );
            check(
                names.insert(p.name.clone()),
                format!("{key}.name {:?} is declared twice", p.name),
            );
            if let Some(m) = &p.model {
                let (ok, what) = file(&format!("{key}.model"), m);
                check(ok, what);
            }
            if let Some(s) = &p.skeleton {
                let (ok, what) = file(&format!("{key}.skeleton"), s);
                check(ok, what);
            }
            if let Some(m) = &p.markers {
                for problem in super::markers::problems(m) {
                    check(false, format!("{key}.{problem}"));
                }
            }
            if let Some(r) = &p.fps {
                check(
                    rate_ok(r),
                    format!("{key}.fps must be \"auto\" or a rate in (0, 10000]"),
                );
            }
        }
    }
}
