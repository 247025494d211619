//! motif: real-time segmentation, classification and re-stylisation of human motion capture.
//!
//! # Architecture
//! A live stream flows through a pipeline of stages:
//! - **sources** turn bytes from a socket or a file into frames (OSC/UDP, Vicon UDP, BVH replay);
//! - **transforms** are synchronous, allocation-free per frame: filter → features → HMM scoring
//!   → segmentation → re-stylisation;
//! - **sinks** send events and frames out (WebSocket, OSC, JSON lines, BVH).
//!
//! Beside the live pipeline, offline **training** (Baum-Welch, RPROP) and **evaluation** read
//! labelled clips from disk and produce model files and the thesis's tables.
//!
//! # Modules today
//! - [`codec`]: BVH text ⇄ [`skeleton::Skeleton`] + [`frame::Motion`], no I/O.
//! - [`skeleton`]: joints and channels, forward kinematics, Euler conversion, canonical joints.
//! - [`frame`]: frames of channel values at a fixed rate.
//! - [`clip`]: a skeleton + motion read from a `.bvh` or `.bvh.gz` file.
//! - [`dataset`]: label schemes (file name → action, style, take) and folder loading.
//! - [`transforms`]: per-frame stages: low-pass filters (Butterworth, One Euro; causal and
//!   zero-phase), resampling, features (thesis, rotvec, position), quantisation.
//! - [`model`]: log-space HMMs (forward, backward, Viterbi, incremental forward, Baum-Welch).
//! - [`recognizer`]: preprocessing + action → style HMM hierarchy + background model; the
//!   versioned model file.
//! - [`train`]: training a recogniser from a config and labelled clips.
//! - [`segment`]: the online segmentation stage (composite-model Viterbi over background and
//!   actions) and the exhaustive oracle.
//! - [`eval`]: classification tables and test streams.
//! - [`summary`]: what `motif inspect` reports about a clip.
//! - [`config`]: loading and validating TOML configuration.
//! - [`engine`]: the live engine: OSC/UDP source, per-performer pipelines on their own threads,
//!   JSON-lines, WebSocket, OSC and MQTT sinks, the monitor page; the OSC and Vicon wire formats.
//! - [`report`]: evaluation reports (HTML and Markdown with SVG plots) and `motif plot`.
//!
//! Dependencies point down: `report` → `engine` (its event JSON), `eval`; `engine` → `segment`, `eval` → `train`, `segment` → `recognizer` → `model`,
//! `transforms`, `clip` → `codec` → `skeleton`, `frame`; `dataset` and `summary` sit beside
//! `clip`; a model knows no transforms, a transform no files or sockets; `config` (TOML
//! loading) is at the bottom.

#![warn(missing_docs)]

pub mod clip;
pub mod codec;
pub mod config;
pub mod dataset;
pub mod engine;
pub mod eval;
pub mod frame;
pub mod model;
pub mod recognizer;
pub mod report;
pub mod restyle;
pub mod segment;
pub mod skeleton;
pub mod summary;
pub mod train;
pub mod transforms;
