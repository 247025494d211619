//! BVH replay as a source: a clip's frames sent at their due times, as a capture system at
//! that rate would send them (`motif replay`, `motif demo`).

use std::path::Path;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use crate::clip::Clip;
use crate::frame::{Motion, nominal_fps};
use crate::transforms::resample;

/// Why a file cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read.
    #[error(transparent)]
    Read(#[from] crate::clip::ClipError),
    /// The rate asked for is not one.
    #[error("--fps {0} must be a positive rate")]
    Rate(f64),
    /// The speed asked for is not one.
    #[error("--speed {0} must be positive")]
    Speed(f64),
    /// The clip cannot be brought to that rate.
    #[error("{file}: {error}")]
    Resample {
        /// The file.
        file: String,
        /// Why.
        error: resample::ResampleError,
    },
}

/// The frames of `file` at `fps` (or the file's own rate), and that rate.
pub fn motion_at(file: &Path, fps: Option<f64>) -> Result<(Motion, f64), ReplayError> {
    let clip = Clip::read(file)?;
    let rate = fps.unwrap_or_else(|| nominal_fps(clip.motion.fps()));
    if !(rate > 0.0 && rate.is_finite()) {
        return Err(ReplayError::Rate(rate));
    }
    let motion = resample::resample(&clip.skeleton, &clip.motion, rate).map_err(|error| {
        ReplayError::Resample {
            file: file.display().to_string(),
            error,
        }
    })?;
    Ok((motion, rate))
}

/// How a replay is paced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace {
    fps: f64,
    speed: f64,
    repeat: bool,
}

impl Pace {
    /// Frames at `fps`, played `speed` times faster than real time (frames keep their capture
    /// times), and (`repeat`) again from the start, numbering on, until `send` fails.
    pub fn new(fps: f64, speed: f64, repeat: bool) -> Result<Pace, ReplayError> {
        if !(fps > 0.0 && fps.is_finite()) {
            return Err(ReplayError::Rate(fps));
        }
        Pace::check_speed(speed)?;
        Ok(Pace { fps, speed, repeat })
    }

    /// Whether `speed` is one a replay can run at (positive and finite), before anything is
    /// read.
    pub fn check_speed(speed: f64) -> Result<(), ReplayError> {
        if speed > 0.0 && speed.is_finite() {
            Ok(())
        } else {
            Err(ReplayError::Speed(speed))
        }
    }
}

/// Sends one frame: (number, channel values, capture time in Unix seconds).
pub type Send<'a, E> = dyn FnMut(u64, &[f64], f64) -> Result<(), E> + 'a;

/// Plays `motion` in real time (over `speed`): `send(number, frame, capture_time in Unix
/// seconds)` at each frame's due time, scheduled from the start (not by fixed sleeps, so delays
/// do not add up), until the end (or, repeating, until `send` fails). Returns (frames sent,
/// frames sent more than 2 ms late).
pub fn run<E>(motion: &Motion, pace: Pace, send: &mut Send<'_, E>) -> Result<(u64, u64), E> {
    let start = Instant::now();
    let unix = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let (mut number, mut late) = (0u64, 0u64);
    loop {
        for frame in motion.frames() {
            let t = number as f64 / pace.fps;
            // Finite and not negative: the pace was checked.
            let offset = Duration::try_from_secs_f64(t / pace.speed).unwrap_or_default();
            let due = start.checked_add(offset).unwrap_or(start);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            } else if now - due > Duration::from_millis(2) {
                late += 1;
            }
            send(number, frame, unix + t)?;
            number += 1;
        }
        if !pace.repeat {
            return Ok((number, late));
        }
    }
}
