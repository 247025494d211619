//! Frames of channel values: the motion part of a clip.
//!
//! A frame is one row of `f64` values, one per channel of the skeleton, in the skeleton's
//! channel order (positions in the file's length unit, rotations in degrees). [`Motion`] stores
//! many frames contiguously, row after row, with the time between them.

/// A sequence of frames at a fixed rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    frame_time: f64,
    channels: usize,
    values: Vec<f64>,
}

/// Why values cannot form a [`Motion`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The frame time is zero, negative, NaN or infinite.
    #[error("frame time must be a positive finite number of seconds, got {0}")]
    FrameTime(f64),
    /// The number of values is not a whole number of frames.
    #[error("{values} values do not make whole frames of {channels} channels")]
    Ragged {
        /// Number of values given.
        values: usize,
        /// Channels per frame.
        channels: usize,
    },
    /// A value is NaN or infinite.
    #[error("value {index} (frame {frame}, channel {channel}) is not finite")]
    NonFinite {
        /// Index into the flat value list.
        index: usize,
        /// Frame of the value.
        frame: usize,
        /// Channel of the value.
        channel: usize,
    },
}

impl Motion {
    /// Frames from a flat row-major list of values. Checks the frame time, that the values make
    /// whole frames, and that every value is finite.
    pub fn new(frame_time: f64, channels: usize, values: Vec<f64>) -> Result<Motion, MotionError> {
        // Written so that NaN fails the check.
        if !(frame_time > 0.0 && frame_time.is_finite()) {
            return Err(MotionError::FrameTime(frame_time));
        }
        let ragged = if channels == 0 {
            !values.is_empty()
        } else {
            values.len() % channels != 0
        };
        if ragged {
            return Err(MotionError::Ragged {
                values: values.len(),
                channels,
            });
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(MotionError::NonFinite {
                index,
                frame: index / channels,
                channel: index % channels,
            });
        }
        Ok(Motion {
            frame_time,
            channels,
            values,
        })
    }

    /// No frames of `channels` channels, at 120 fps.
    pub fn empty(channels: usize) -> Motion {
        Motion {
            frame_time: 1.0 / 120.0,
            channels,
            values: Vec::new(),
        }
    }

    /// Seconds between frames.
    pub fn frame_time(&self) -> f64 {
        self.frame_time
    }

    /// Frames per second, `1 / frame_time`, unrounded.
    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time
    }

    /// Values per frame.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.channels).unwrap_or(0)
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Duration in seconds: frames × frame time.
    pub fn duration(&self) -> f64 {
        self.len() as f64 * self.frame_time
    }

    /// One frame's values.
    ///
    /// # Panics
    /// If `index >= self.len()`.
    pub fn frame(&self, index: usize) -> &[f64] {
        &self.values[index * self.channels..(index + 1) * self.channels]
    }

    /// The frames in order.
    pub fn frames(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        // `chunks_exact(0)` panics, and a zero-channel motion has no values anyway.
        self.values.chunks_exact(self.channels.max(1))
    }

    /// All values, row after row.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The same frames at another frame time (seconds, positive and finite; else unchanged):
    /// the motion played faster or slower.
    pub fn with_frame_time(&self, frame_time: f64) -> Motion {
        let frame_time = if frame_time > 0.0 && frame_time.is_finite() {
            frame_time
        } else {
            self.frame_time
        };
        Motion {
            frame_time,
            ..self.clone()
        }
    }

    /// Frames `first..last` (clamped to the motion) as a motion of their own.
    pub fn excerpt(&self, first: usize, last: usize) -> Motion {
        let last = last.min(self.len());
        let first = first.min(last);
        Motion {
            frame_time: self.frame_time,
            channels: self.channels,
            values: self.values[first * self.channels..last * self.channels].to_vec(),
        }
    }
}

/// The nominal frame rate a measured one stands for: `120.0048` (from `Frame Time: 0.008333`)
/// is 120, `59.9988` is 60, `29.97003` is 29.97 (NTSC). Rates within 2·10⁻⁴ (relative) of a
/// whole number, or of an NTSC rate `n·1000/1001`, snap to it; others are returned unchanged.
pub fn nominal_fps(fps: f64) -> f64 {
    const TOLERANCE: f64 = 2e-4;
    let whole = fps.round();
    if whole > 0.0 && ((fps - whole) / whole).abs() <= TOLERANCE {
        return whole;
    }
    let ntsc_base = (fps * 1001.0 / 1000.0).round();
    let ntsc = ntsc_base * 1000.0 / 1001.0;
    if ntsc_base > 0.0 && ((fps - ntsc) / ntsc).abs() <= TOLERANCE {
        return (ntsc * 1000.0).round() / 1000.0;
    }
    fps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_checks_frame_time_shape_and_finiteness() {
        let m = Motion::new(0.5, 2, vec![1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(
            (m.len(), m.duration(), m.frame(1)),
            (2, 1.0, &[3.0, 4.0][..])
        );
        assert_eq!(m.frames().count(), 2);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Motion::new(bad, 1, vec![]),
                Err(MotionError::FrameTime(_))
            ));
        }
        assert!(matches!(
            Motion::new(1.0, 2, vec![1.0]),
            Err(MotionError::Ragged { .. })
        ));
        assert!(matches!(
            Motion::new(1.0, 0, vec![1.0]),
            Err(MotionError::Ragged { .. })
        ));
        assert!(matches!(
            Motion::new(1.0, 2, vec![1.0, 2.0, f64::NAN, 0.0]),
            Err(MotionError::NonFinite {
                frame: 1,
                channel: 0,
                ..
            })
        ));
        let empty = Motion::new(1.0, 0, vec![]).unwrap();
        assert_eq!((empty.len(), empty.frames().count()), (0, 0));
    }

    #[test]
    fn nominal_rates_snap_and_others_do_not() {
        assert_eq!(nominal_fps(1.0 / 0.008333), 120.0);
        assert_eq!(nominal_fps(1.0 / 0.0083333), 120.0);
        assert_eq!(nominal_fps(1.0 / 0.016667), 60.0);
        assert_eq!(nominal_fps(1.0 / 0.0333333), 30.0);
        assert_eq!(nominal_fps(30000.0 / 1001.0), 29.97);
        assert_eq!(nominal_fps(1.0 / 0.01), 100.0);
        assert_eq!(nominal_fps(27.3), 27.3);
    }
}
