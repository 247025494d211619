//! motif: real-time segmentation, classification and re-stylisation of human motion capture.
//!
//! # Architecture
//! A live stream flows through a pipeline of stages:
//! - **sources** turn bytes from a socket into frames (OSC/UDP, Vicon UDP), through the
//!   **codecs** (no I/O);
//! - a performer's **pipeline** is synchronous and allocation-free per frame: rate → gaps →
//!   re-stylisation → resampling → filter → features → HMM scoring → segmentation, giving
//!   typed events;
//! - **sinks** send events and frames out (JSON lines, WebSocket, OSC, MQTT, BVH recordings);
//! - the **engine** wires them: routing, a worker pool, shutdown.
//!
//! Beside the live pipeline, offline **training** (Baum-Welch, RPROP) and **evaluation** read
//! labelled clips from disk and produce model files and the thesis's tables.
//!
//! # Layers
//! Dependencies point down this list: a module imports from its own layer or the ones below,
//! never from above, and no two files import each other, directly or round a circle
//! (`tests/layers.rs` reads every `use` of `src/` and fails on either).
//!
//! 0. `config`, `frame`, `skeleton`, `codec`, `model`: the ground. TOML loading and its
//!    error type; frames of channel values; joints, channels, forward kinematics, Euler
//!    conversion, canonical joints; the wire formats with no I/O (BVH text ⇄ skeleton + motion,
//!    motif's OSC messages, Vicon Tracker packets); log-space HMMs, nearest-neighbour references
//!    and the neural forest.
//! 1. `clip`, `dataset`, `transforms`: a skeleton + motion read from a `.bvh(.gz)` file;
//!    label schemes, folder loading and the selection of a model's clips; per-frame stages
//!    (low-pass filters, resampling, gap bridging, features, quantisation), synchronous and
//!    allocation-free per frame.
//! 2. `recognizer`, `restyle`: preprocessing + the action → style HMM hierarchy + background
//!    model and the versioned model file; the additive style model (offline and live), time
//!    alignment and the ANN transfer.
//! 3. `segment`: the online segmentation stage (composite-model Viterbi over background and
//!    actions) and the exhaustive oracle.
//! 4. `pipeline`, `train`, `eval`, `summary`: one performer's live pipeline (rate, gaps,
//!    re-stylisation, poses, resampling, segmentation) as a synchronous `process(frame, &mut
//!    outputs)` giving typed events, without I/O; fitting a recogniser from a config and
//!    labelled clips; classification tables, test streams and the segmentation and
//!    re-stylisation protocols; what `motif inspect` reports about a clip.
//! 5. `sources`, `sinks`: the OSC/UDP and Vicon receive loop (handing datagrams to a
//!    `Router`) and the Vicon objects' mapping; the JSON-lines, OSC, MQTT and WebSocket sinks
//!    (with `/health`, `/metrics`, `/status` and the monitor page) and the recorders, each
//!    writing typed events in its own format, with their settings.
//! 6. `engine`: wiring only: the config, routing frames to performers' pipelines on a worker
//!    pool, style requests, and `engine::run(engine, sockets, shutdown)`.
//! 7. `report`: evaluation reports (HTML and Markdown with SVG plots) and `motif plot`.
//!
//! The command line (`src/main.rs`, `src/cli/`) sits on top of all of them.

#![warn(missing_docs)]

pub mod clip;
pub mod codec;
pub mod config;
pub mod dataset;
pub mod engine;
pub mod eval;
pub mod frame;
pub mod model;
pub mod pipeline;
pub mod recognizer;
pub mod report;
pub mod restyle;
pub mod segment;
pub mod sinks;
pub mod skeleton;
pub mod sources;
pub mod summary;
pub mod train;
pub mod transforms;
