//! A performer's thread: frames and style requests in, events out (see [`super`]).

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};
use serde_json::Value;

use super::input::Input;
use super::metrics::Metrics;
use super::performer::Pipeline;
use super::record::Recorder;
use crate::codec::osc::StyleCommand;

/// Everything a performer's thread owns.
pub(super) struct Worker {
    pub performer: String,
    pub pipeline: Pipeline,
    pub frames: Receiver<Input>,
    pub controls: Receiver<StyleCommand>,
    pub events: Sender<Value>,
    pub recorder: Option<Recorder>,
    /// Frames dropped at the full queue (counted by the router).
    pub dropped: Arc<AtomicU64>,
    pub metrics: Arc<Metrics>,
    pub clock: Instant,
    pub report_every_s: f64,
    pub model_fps: f64,
}

impl Worker {
    /// Runs until the frame queue closes; then ends the pipeline and the recording.
    pub fn run(self) {
        let Worker {
            performer,
            mut pipeline,
            frames: rx,
            controls: mut control_rx,
            events,
            mut recorder,
            dropped: counter,
            metrics,
            clock,
            report_every_s: every,
            model_fps,
        } = self;

        let mut emit = |v: Value| {
            if v["event"] == "pose" {
                // A pose (for the monitor's figure) never makes the performer wait: with the
                // sink behind, it is dropped.
                let _ = events.try_send(v);
            } else {
                // Blocks when the sink is behind: events are never dropped.
                let _ = events.send(v);
            }
        };
        let mut last_report = Instant::now();
        let mut taken = 0u64;
        let mut stale = false;
        let refresh = |pipeline: &Pipeline| {
            if let Ok(mut map) = metrics.performers.lock() {
                let mut c = pipeline.counts();
                c.dropped = counter.load(Ordering::Relaxed);
                map.insert(performer.clone(), c);
            }
        };
        loop {
            let input = crossbeam_channel::select! {
                recv(rx) -> input => match input {
                    Ok(input) => input,
                    Err(_) => break,
                },
                recv(control_rx) -> command => {
                    match command {
                        Ok(command) => pipeline.command(command, &mut emit),
                        // No one can send requests any more.
                        Err(_) => control_rx = crossbeam_channel::never(),
                    }
                    continue;
                }
                default(Duration::from_millis(250)) => {
                    // Idle: bring /metrics up to date with the last frames.
                    if stale {
                        refresh(&pipeline);
                        stale = false;
                    }
                    continue;
                }
            };
            taken += 1;
            if let Some(r) = &mut recorder
                && let Err(e) = r.push(&input)
            {
                tracing::error!(performer = %performer, "recording stopped: {e}");
                recorder = None;
            }
            let arrival = input.arrival;
            pipeline.push(input, &mut emit);
            pipeline.note_latency(clock.elapsed().as_secs_f64() - arrival);
            // The live counters for /metrics, about once a second at 120 fps, and
            // when the stream goes quiet.
            stale = true;
            if taken % 128 == 1 {
                refresh(&pipeline);
                stale = false;
            }
            if every > 0.0 && last_report.elapsed().as_secs_f64() >= every {
                last_report = Instant::now();
                let c = pipeline.counts();
                tracing::info!(performer = %performer, ?c, "counters");
            }
        }
        let dropped = counter.load(Ordering::Relaxed);
        pipeline.finish(dropped, &mut emit);
        if let Some(r) = recorder {
            match r.finish(pipeline.fps_in().unwrap_or(model_fps)) {
                Ok(path) => {
                    tracing::info!(performer = %performer, "recorded {}", path.display())
                }
                Err(e) => tracing::error!(performer = %performer, "recording: {e}"),
            }
        }
    }
}
