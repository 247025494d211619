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

/// The rate of `frames` from their numbers and capture times (or arrival times), snapped.
pub fn estimate(frames: &[Input]) -> Option<f64> {
    let (first, last) = (frames.first()?, frames.last()?);
    let time = |f: &Input| {
        if frames.iter().all(|f| f.capture_time.is_some()) {
            f.capture_time.unwrap_or(f.arrival)
        } else {
            f.arrival
        }
    };
    let span = time(last) - time(first);
    let count = last.number.checked_sub(first.number)? as f64;
    (span > 0.0 && count > 0.0).then(|| snap_rate(count / span))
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
}
