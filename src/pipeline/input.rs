//! A frame as a performer's pipeline receives it, and the input rate read from a run of them
//! (`fps = "auto"`).

use serde::{Deserialize, Serialize};

/// A performer's frame rate: estimated from the first second of frames, or given.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Rate {
    /// From frame numbers and capture times (OSC timetags) or arrival times, snapped to
    /// [`SNAP_RATES`].
    #[default]
    Auto,
    /// This many frames per second.
    Fixed(f64),
}

impl Serialize for Rate {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Rate::Auto => s.serialize_str("auto"),
            Rate::Fixed(f) => s.serialize_f64(*f),
        }
    }
}

impl<'de> Deserialize<'de> for Rate {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Rate, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Text(String),
            Number(f64),
        }
        match Raw::deserialize(d)? {
            Raw::Text(t) if t == "auto" => Ok(Rate::Auto),
            Raw::Text(t) => Err(serde::de::Error::custom(format!(
                "rate {t:?} is neither \"auto\" nor a number of frames per second"
            ))),
            Raw::Number(f) => Ok(Rate::Fixed(f)),
        }
    }
}

/// The rates `auto` snaps to.
pub const SNAP_RATES: [f64; 6] = [30.0, 60.0, 90.0, 100.0, 120.0, 240.0];

/// A frame for a performer.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// The sender's frame number.
    pub number: u64,
    /// Channel values in the skeleton's order.
    pub values: Vec<f64>,
    /// Capture time (seconds) if the sender gave one.
    pub capture_time: Option<f64>,
    /// Arrival time (seconds on the engine's clock).
    pub arrival: f64,
}

/// Seconds of frames `auto` looks at before deciding the rate.
pub const AUTO_SECONDS: f64 = 1.0;

/// The nearest of [`SNAP_RATES`] to `fps` (by ratio).
pub fn snap_rate(fps: f64) -> f64 {
    SNAP_RATES
        .into_iter()
        .min_by(|a, b| (fps / a).ln().abs().total_cmp(&(fps / b).ln().abs()))
        .unwrap_or(120.0)
}

/// The rate of `frames` from their numbers and capture times (or arrival times), snapped:
/// the median of the rates between each frame (in number order) and the frame half the run
/// after it, so a few stale or misnumbered frames among them change nothing (the first and
/// last frames alone gave no rate when a stale frame numbered 5,000 came first, and the
/// engine fell back to the model's rate).
pub fn estimate(frames: &[Input]) -> Option<f64> {
    let captured = frames.iter().all(|f| f.capture_time.is_some());
    let mut points: Vec<(u64, f64)> = frames
        .iter()
        .map(|f| {
            (
                f.number,
                f.capture_time.filter(|_| captured).unwrap_or(f.arrival),
            )
        })
        .collect();
    points.sort_by_key(|p| p.0);
    points.dedup_by_key(|p| p.0);
    let half = points.len() / 2;
    let mut rates: Vec<f64> = points
        .iter()
        .zip(&points[half..])
        .filter_map(|(a, b)| {
            let span = b.1 - a.1;
            (span > 0.0).then(|| (b.0 - a.0) as f64 / span)
        })
        .collect();
    if rates.is_empty() {
        return None;
    }
    let middle = rates.len() / 2;
    let (_, median, _) = rates.select_nth_unstable_by(middle, f64::total_cmp);
    Some(snap_rate(*median))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_snap_to_the_nearest_common_one() {
        assert_eq!(snap_rate(119.2), 120.0);
        assert_eq!(snap_rate(29.97), 30.0);
        assert_eq!(snap_rate(93.0), 90.0);
        assert_eq!(snap_rate(101.0), 100.0);
        assert_eq!(snap_rate(500.0), 240.0);
        let frames: Vec<Input> = (0..61)
            .map(|i| Input {
                number: 1000 + i,
                values: vec![],
                capture_time: Some(i as f64 / 59.94),
                arrival: 0.0,
            })
            .collect();
        assert_eq!(estimate(&frames), Some(60.0));
    }

    /// A stale frame before a second of 120 fps frames, and a misnumbered one among them,
    /// leave the rate alone (the first and last frames alone gave none).
    #[test]
    fn a_few_stray_frames_do_not_move_the_estimate() {
        let frame = |number: u64, t: f64| Input {
            number,
            values: vec![],
            capture_time: None,
            arrival: t,
        };
        let mut frames: Vec<Input> = (0..121).map(|i| frame(i, i as f64 / 120.0)).collect();
        frames.insert(60, frame(7_000, 0.5));
        frames.insert(0, frame(5_000, 0.0));
        assert_eq!(estimate(&frames), Some(120.0));
        assert_eq!(estimate(&frames[..1]), None, "one frame has no rate");
    }
}
