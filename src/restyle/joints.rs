//! Joint and channel helpers shared by the re-stylisation methods: a joint's rotation order
//! and rotation, the root's horizontal channels, and Γ's low-pass filter.

use nalgebra::UnitQuaternion;

use crate::skeleton::canonical::CanonicalMap;
use crate::skeleton::euler::{quaternion, to_matrix};
use crate::skeleton::{ChannelKind, Skeleton};
use crate::transforms::filter::butterworth::Butterworth;

/// A joint's rotation axes in channel order (`"ZXY"`).
pub(crate) fn order_of(skeleton: &Skeleton, joint: usize) -> String {
    skeleton.joints()[joint]
        .rotation_order()
        .iter()
        .map(|a| a.letter())
        .collect()
}

/// A joint's local rotation in `frame`.
pub(crate) fn rotation(skeleton: &Skeleton, joint: usize, frame: &[f64]) -> UnitQuaternion<f64> {
    let j = &skeleton.joints()[joint];
    let (axes, channels): (Vec<_>, Vec<usize>) = j.rotation_channels().into_iter().unzip();
    let angles: Vec<f64> = channels.iter().map(|&c| frame[c]).collect();
    quaternion(&to_matrix(&axes, &angles))
}

/// Zero-phase Butterworth-2 low-pass of every column of `columns` (frames × `width`).
pub(crate) fn low_pass(columns: &mut [f64], width: usize, cutoff_hz: f64, fps: f64) {
    let Ok(filter) = Butterworth::new(2, cutoff_hz.min(0.45 * fps), fps) else {
        return;
    };
    let frames = columns.len() / width.max(1);
    if frames < 8 {
        return;
    }
    let mut column = vec![0.0; frames];
    for c in 0..width {
        for (t, v) in column.iter_mut().enumerate() {
            *v = columns[t * width + c];
        }
        for (t, v) in filter.filtfilt(&column).into_iter().enumerate() {
            columns[t * width + c] = v;
        }
    }
}

/// The hips' two horizontal position channels (the third axis is the map's up).
pub(crate) fn horizontal_channels(skeleton: &Skeleton, map: &CanonicalMap) -> Option<Vec<usize>> {
    let hips = map.get(crate::skeleton::canonical::CanonicalJoint::Hips)?;
    let up = map.up.axis();
    // The position channels may sit on the hips or on a dummy root above them.
    let mut joint = Some(hips);
    while let Some(j) = joint {
        let found: Vec<usize> = skeleton.joints()[j]
            .channels
            .iter()
            .enumerate()
            .filter_map(|(i, c)| match c {
                ChannelKind::Position(axis) if *axis != up => {
                    Some(skeleton.joints()[j].first_channel + i)
                }
                _ => None,
            })
            .collect();
        if found.len() == 2 {
            return Some(found);
        }
        joint = skeleton.joints()[j].parent;
    }
    None
}
