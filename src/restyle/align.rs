//! Temporal alignment (METHOD.md §3, thesis ch. 5): stretching and compressing a motion to a
//! length, and piecewise time warping cut at critical features.
//!
//! - **To a length** ([`warp_to_length`]): output frame `k` of `m` sits at source position
//!   `k (n − 1) / (m − 1)`. Stretching fills the positions between source frames by
//!   interpolation (positions linearly, rotations by slerp, as the resampler does), so the
//!   inserted frames are evenly spread; compressing takes the nearest source frame, so evenly
//!   spread frames are dropped. A motion warped to its own length is unchanged. The thesis's
//!   smoothing low-pass afterwards is [`smooth`] (zero-phase Butterworth).
//! - **Critical features**: the net angular velocity `Φ_i = Σ_k |v_i^k|` over every rotation
//!   channel (eq. 5.3–5.4; degrees per second, angles unwrapped); its minimum (the thesis's
//!   choice), its maximum, or several minima (the thesis's next step), away from the ends.
//! - **Piecewise** ([`piecewise`]): the motion is cut at its features and each piece is warped
//!   to its target length, so the features land on the target frames.

use crate::frame::Motion;
use crate::skeleton::Skeleton;
use crate::transforms::filter::{self, FilterConfig, FilterError};
use crate::transforms::resample::Interpolator;

/// Which frames cut a motion into pieces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Critical {
    /// No cut: the whole motion is warped evenly.
    None,
    /// The frame of least net angular velocity (the thesis's choice).
    Minimum,
    /// The frame of most net angular velocity.
    Maximum,
    /// The `n` frames of least net angular velocity that are local minima at least a tenth of
    /// the motion apart.
    Minima(usize),
}

/// `motion` warped evenly to `frames` frames (at least 1).
pub fn warp_to_length(skeleton: &Skeleton, motion: &Motion, frames: usize) -> Motion {
    let n = motion.len();
    let channels = motion.channels();
    let frames = frames.max(1);
    if n == 0 || frames == n {
        return motion.clone();
    }
    let interpolator = Interpolator::new(skeleton);
    let mut values = Vec::with_capacity(frames * channels);
    let mut out = vec![0.0; channels];
    for k in 0..frames {
        let position = if frames == 1 {
            0.0
        } else {
            k as f64 * (n - 1) as f64 / (frames - 1) as f64
        };
        if frames < n {
            values.extend_from_slice(motion.frame((position.round() as usize).min(n - 1)));
            continue;
        }
        let i = (position.floor() as usize).min(n - 1);
        let t = position - i as f64;
        if t < 1e-9 || i + 1 >= n {
            values.extend_from_slice(motion.frame(i));
        } else {
            interpolator.interpolate(motion.frame(i), motion.frame(i + 1), t, &mut out);
            values.extend_from_slice(&out);
        }
    }
    Motion::new(motion.frame_time(), channels, values).expect("same channels, whole frames")
}

/// The thesis's smoothing after warping: a zero-phase low-pass over every channel.
pub fn smooth(skeleton: &Skeleton, motion: &Motion, cutoff_hz: f64) -> Result<Motion, FilterError> {
    filter::zero_phase(
        &FilterConfig::Butterworth {
            order: 2,
            cutoff_hz,
        },
        skeleton,
        motion,
    )
}

/// Φ per frame: the sum over rotation channels of |angular velocity| (deg/s), the first frame
/// taking the second's value.
pub fn net_angular_velocity(skeleton: &Skeleton, motion: &Motion) -> Vec<f64> {
    let rotations: Vec<usize> = skeleton
        .joints()
        .iter()
        .flat_map(|j| j.rotation_channels().into_iter().map(|(_, c)| c))
        .collect();
    let fps = motion.fps();
    let mut phi = vec![0.0; motion.len()];
    for (i, p) in phi.iter_mut().enumerate().skip(1) {
        let (a, b) = (motion.frame(i - 1), motion.frame(i));
        *p = rotations
            .iter()
            .map(|&c| {
                let d = (b[c] - a[c] + 180.0).rem_euclid(360.0) - 180.0;
                d.abs() * fps
            })
            .sum();
    }
    if phi.len() > 1 {
        phi[0] = phi[1];
    }
    phi
}

/// The cut frames of `phi` for `critical`, in time order, within the central 80% of the
/// motion (a cut at an end would leave an empty piece).
pub fn cuts(phi: &[f64], critical: Critical) -> Vec<usize> {
    let n = phi.len();
    if n < 10 {
        return Vec::new();
    }
    let (lo, hi) = (n / 10, n - n / 10);
    let range = lo..hi;
    let best = |cmp: &dyn Fn(f64, f64) -> bool| {
        range
            .clone()
            .fold(lo, |b, i| if cmp(phi[i], phi[b]) { i } else { b })
    };
    match critical {
        Critical::None => Vec::new(),
        Critical::Minimum => vec![best(&|a, b| a < b)],
        Critical::Maximum => vec![best(&|a, b| a > b)],
        Critical::Minima(k) => {
            let mut minima: Vec<usize> = range
                .clone()
                .filter(|&i| i > 0 && i + 1 < n && phi[i] <= phi[i - 1] && phi[i] <= phi[i + 1])
                .collect();
            minima.sort_by(|a, b| phi[*a].total_cmp(&phi[*b]));
            let gap = (n / 10).max(1);
            let mut chosen: Vec<usize> = Vec::new();
            for m in minima {
                if chosen.len() == k {
                    break;
                }
                if chosen.iter().all(|c| c.abs_diff(m) >= gap) {
                    chosen.push(m);
                }
            }
            chosen.sort();
            chosen
        }
    }
}

/// `motion` cut at `cuts` (frame indices, increasing) into pieces `[0, c₁], [c₁, c₂], …,
/// [c_last, n − 1]`, each warped so that it spans the matching length of `targets` (one per
/// piece, in frames between its first and last frame); the pieces share their cut frames. The
/// result has `Σ targets + 1` frames, and source frame `cᵢ` lands on frame `Σ_{j ≤ i} targets_j`.
pub fn piecewise(
    skeleton: &Skeleton,
    motion: &Motion,
    cuts: &[usize],
    targets: &[usize],
) -> Motion {
    let n = motion.len();
    assert_eq!(cuts.len() + 1, targets.len(), "one target per piece");
    if n < 2 {
        return motion.clone();
    }
    let mut bounds = vec![0];
    bounds.extend(cuts.iter().map(|&c| c.min(n.saturating_sub(1))));
    bounds.push(n.saturating_sub(1));
    let channels = motion.channels();
    let mut values: Vec<f64> = Vec::new();
    for (p, w) in bounds.windows(2).enumerate() {
        let piece: Vec<f64> = motion.values()[w[0] * channels..(w[1] + 1) * channels].to_vec();
        let piece = Motion::new(motion.frame_time(), channels, piece).expect("whole frames");
        let warped = warp_to_length(skeleton, &piece, targets[p] + 1);
        // Each piece after the first starts on the previous one's last frame.
        let skip = if p == 0 { 0 } else { channels };
        values.extend_from_slice(&warped.values()[skip..]);
    }
    Motion::new(motion.frame_time(), channels, values).expect("whole frames")
}

/// Piece lengths (frames between cuts) of a motion of `n` frames cut at `cuts`.
pub fn piece_lengths(n: usize, cuts: &[usize]) -> Vec<usize> {
    let mut bounds = vec![0];
    bounds.extend(cuts);
    bounds.push(n.saturating_sub(1));
    bounds.windows(2).map(|w| w[1] - w[0]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clip::Clip;

    fn walk() -> Clip {
        Clip::read(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"),
        )
        .unwrap()
    }

    #[test]
    fn a_motion_warped_to_its_own_length_is_unchanged() {
        let clip = walk();
        let same = warp_to_length(&clip.skeleton, &clip.motion, clip.motion.len());
        assert_eq!(same.values(), clip.motion.values());
        let cut = cuts(
            &net_angular_velocity(&clip.skeleton, &clip.motion),
            Critical::Minimum,
        );
        let lengths = piece_lengths(clip.motion.len(), &cut);
        let again = piecewise(&clip.skeleton, &clip.motion, &cut, &lengths);
        assert_eq!(again.values(), clip.motion.values());
    }

    #[test]
    fn stretching_inserts_interpolated_frames_and_compressing_drops_frames() {
        let clip = walk();
        let n = clip.motion.len();
        let long = warp_to_length(&clip.skeleton, &clip.motion, 2 * n - 1);
        assert_eq!(long.len(), 2 * n - 1);
        // Every other frame is a source frame; the ones between lie between their neighbours.
        for k in 0..n {
            assert_eq!(long.frame(2 * k), clip.motion.frame(k));
        }
        let c = clip.skeleton.joints()[0].first_channel; // hips x position
        for k in 0..n - 1 {
            let (a, b, mid) = (
                clip.motion.frame(k)[c],
                clip.motion.frame(k + 1)[c],
                long.frame(2 * k + 1)[c],
            );
            assert!((mid - (a + b) / 2.0).abs() < 1e-9);
        }
        let short = warp_to_length(&clip.skeleton, &clip.motion, n / 2);
        assert_eq!(short.len(), n / 2);
        for k in 0..short.len() {
            assert!(clip.motion.frames().any(|f| f == short.frame(k)));
        }
    }

    #[test]
    fn features_land_on_the_target_frames() {
        let clip = walk();
        let phi = net_angular_velocity(&clip.skeleton, &clip.motion);
        let cut = cuts(&phi, Critical::Minima(3));
        assert_eq!(cut.len(), 3);
        let targets = [100, 150, 120, 90];
        let warped = piecewise(&clip.skeleton, &clip.motion, &cut, &targets);
        assert_eq!(warped.len(), targets.iter().sum::<usize>() + 1);
        let mut at = 0;
        for (i, &c) in cut.iter().enumerate() {
            at += targets[i];
            assert_eq!(warped.frame(at), clip.motion.frame(c), "cut {i}");
        }
        assert_eq!(
            warped.frame(warped.len() - 1),
            clip.motion.frame(clip.motion.len() - 1)
        );
        let one = cuts(&phi, Critical::Minimum)[0];
        assert!(phi[one] <= phi[cut[0]] && phi[one] <= phi[cut[2]]);
    }
}

/// Gait cycles: the frames where the left foot comes down, in time order. Consecutive
/// contacts bound one cycle. Empty when the skeleton has no mapped left foot.
///
/// A contact is the first frame at which the foot's height (smoothed over three frames) is
/// down in the lowest third of its range, after it was up in the highest third (so a foot that
/// rests, or rocks heel to toe, gives one contact per step), at least 0.35 s after the last.
/// The foot comes down fast, so this instant is sharp to the frame, where the lowest point of a
/// flat stance is not: on the shipped walk the cycles it gives are 33–35 frames long where the
/// lowest points gave 29–38.
pub fn foot_contacts(
    skeleton: &Skeleton,
    motion: &Motion,
    map: &crate::skeleton::canonical::CanonicalMap,
) -> Vec<usize> {
    let Some(foot) = map.get(crate::skeleton::canonical::CanonicalJoint::LeftFoot) else {
        return Vec::new();
    };
    let up = map.up.axis().index();
    let fk = crate::skeleton::kinematics::ForwardKinematics::new(skeleton);
    let raw: Vec<f64> = motion
        .frames()
        .map(|f| fk.solve_joint(f, foot).1[up])
        .collect();
    contacts_of_height(&raw, motion.fps())
}

/// [`foot_contacts`] from a foot height per frame.
pub fn contacts_of_height(raw: &[f64], fps: f64) -> Vec<usize> {
    let n = raw.len();
    if n < 5 {
        return Vec::new();
    }
    let h: Vec<f64> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            (raw[a] + raw[i] + raw[b]) / 3.0
        })
        .collect();
    let (lo, hi) = h
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let mut stepper = ContactRule::new(fps);
    (0..n)
        .filter(|&i| stepper.step(i as u64, h[i], lo, hi))
        .collect()
}

/// The contact rule of [`foot_contacts`], one smoothed height at a time (shared with the live
/// stage's tracker, which gives it the range of the last seconds instead of the whole take's).
#[derive(Debug, Clone)]
pub(crate) struct ContactRule {
    gap: u64,
    armed: Option<bool>,
    last: Option<u64>,
}

impl ContactRule {
    pub(crate) fn new(fps: f64) -> ContactRule {
        ContactRule {
            gap: (0.35 * fps).round() as u64,
            armed: None,
            last: None,
        }
    }

    /// Whether frame `at`, at smoothed height `h` in the range `lo..hi`, is a contact.
    pub(crate) fn step(&mut self, at: u64, h: f64, lo: f64, hi: f64) -> bool {
        let (down, up) = (lo + (hi - lo) / 3.0, lo + 2.0 * (hi - lo) / 3.0);
        // A take that starts with the foot on the ground has its first contact later.
        let armed = self.armed.get_or_insert(h > down);
        if h >= up {
            *armed = true;
        }
        let due = self.last.is_none_or(|l| at - l >= self.gap);
        if *armed && h <= down && due {
            *armed = false;
            self.last = Some(at);
            return true;
        }
        false
    }

    /// Forgets the stream.
    pub(crate) fn reset(&mut self) {
        self.armed = None;
        self.last = None;
    }
}

/// The gait phase (0..1) of every frame from its contacts: linear within each cycle, and
/// continued at the mean cycle length before the first and after the last contact. `None`
/// with fewer than two contacts.
pub fn phases(n: usize, contacts: &[usize]) -> Option<Vec<f64>> {
    if contacts.len() < 2 {
        return None;
    }
    let mean = (contacts[contacts.len() - 1] - contacts[0]) as f64 / (contacts.len() - 1) as f64;
    let mut out = vec![0.0; n];
    for (t, p) in out.iter_mut().enumerate() {
        let phase = match contacts.windows(2).find(|w| t >= w[0] && t < w[1]) {
            Some(w) => (t - w[0]) as f64 / (w[1] - w[0]) as f64,
            None if t < contacts[0] => 1.0 - (contacts[0] - t) as f64 / mean,
            None => (t - contacts[contacts.len() - 1]) as f64 / mean,
        };
        *p = phase.rem_euclid(1.0);
    }
    Some(out)
}

#[cfg(test)]
mod cycle_tests {
    use super::*;

    #[test]
    fn contacts_of_a_bouncing_foot_are_its_low_points() {
        // A foot down every 30 frames at 30 fps (1 s cycles).
        let h: Vec<f64> = (0..150)
            .map(|i| (1.0 - (i as f64 * std::f64::consts::TAU / 30.0).cos()) * 10.0)
            .collect();
        let c = contacts_of_height(&h, 30.0);
        // Down through a third of the range: cos = 1/3 a little before each low point.
        assert_eq!(c, vec![25, 55, 85, 115, 145]);
        let p = phases(150, &c).unwrap();
        assert_eq!(p[25], 0.0);
        assert!((p[40] - 0.5).abs() < 1e-12);
        assert!((p[10] - 0.5).abs() < 1e-12);
        // A foot resting on the ground between steps, with a wobble, still gives one contact
        // per step.
        let mut h = vec![10.0; 20];
        h.extend([
            5.0, 0.0, 0.5, 0.0, 0.4, 0.0, 0.0, 0.0, 5.0, 10.0, 10.0, 5.0, 0.0, 0.3, 0.0,
        ]);
        h.extend(vec![0.0; 10]);
        assert_eq!(contacts_of_height(&h, 30.0), vec![21, 32]);
    }
}
