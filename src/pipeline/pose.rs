//! Poses for the monitor page: a few times a second, the global position of every joint and
//! end site of the frame received (and of the restyled frame, when re-stylisation is on), as a
//! `pose` event.
//!
//! ```json
//! {"event":"pose","performer":"demo","frame":480,"time":4.0,"parents":[-1,0,1],
//!  "joints":[[0.0,93.1,0.0],[0.0,101.2,0.4],[0.1,110.9,0.9]],"restyled":null}
//! ```
//!
//! `joints` holds the skeleton's joints in file order, then its end sites; `parents[i]` is the
//! index of point `i`'s parent, -1 for a root. Positions are in the skeleton's unit (Bandai:
//! cm), Y up as in BVH, rounded to 0.1. Poses go to WebSocket subscribers that ask for them
//! (`types=pose`) and nowhere else: they are not written to the JSON lines, OSC or MQTT, are
//! dropped rather than make a performer wait for a busy sink, and are the first events dropped
//! for a slow subscriber. While no subscriber asks for them none
//! are computed; each one costs a forward-kinematics solve (about a microsecond on the shipped
//! skeleton), and its JSON is written by the sink.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::event::{Event, Pose};
use super::recycle::Buffers;
use crate::skeleton::Skeleton;
use crate::skeleton::kinematics::{ForwardKinematics, Pose as Positions};

/// One performer's pose stream.
pub struct PoseStream {
    fk: ForwardKinematics,
    pose: Positions,
    parents: Arc<[i64]>,
    /// Frames between poses.
    every: u64,
    /// The frame number from which the next pose is due.
    next: Option<u64>,
    /// How many subscribers want poses.
    wanted: Arc<AtomicUsize>,
    buffers: Buffers,
}

impl PoseStream {
    /// Poses at about `pose_fps` of a stream at `fps_in`, while `wanted` counts a subscriber
    /// that wants them.
    pub fn new(skeleton: &Skeleton, fps_in: f64, pose_fps: f64, wanted: Arc<AtomicUsize>) -> Self {
        let fk = ForwardKinematics::new(skeleton);
        let mut parents: Vec<i64> = skeleton
            .joints()
            .iter()
            .map(|j| j.parent.map_or(-1, |p| p as i64))
            .collect();
        parents.extend(fk.end_site_joints().iter().map(|&j| j as i64));
        PoseStream {
            pose: fk.new_pose(),
            fk,
            parents: parents.into(),
            every: (fps_in / pose_fps).round().max(1.0) as u64,
            next: None,
            wanted,
            buffers: Buffers::default(),
        }
    }

    /// The `pose` event for frame `number`, when one is due and wanted.
    pub fn frame(
        &mut self,
        performer: &Arc<str>,
        number: u64,
        time: f64,
        values: &[f64],
        restyled: Option<&[f64]>,
    ) -> Option<Event> {
        if self.next.is_some_and(|n| number < n) || self.wanted.load(Ordering::Relaxed) == 0 {
            return None;
        }
        if values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.next = Some(number + self.every);
        let joints = self.points(values);
        let restyled = restyled.map(|r| self.points(r));
        Some(Event::Pose(Pose {
            performer: performer.clone(),
            frame: number,
            time: (time * 1000.0).round() / 1000.0,
            parents: self.parents.clone(),
            joints,
            restyled,
        }))
    }

    fn points(&mut self, frame: &[f64]) -> Arc<Vec<f64>> {
        self.fk.solve(frame, &mut self.pose);
        let round = |x: f64| (x * 10.0).round() / 10.0;
        let points = self.pose.positions.iter().chain(&self.pose.end_sites);
        self.buffers
            .fill(points.flat_map(|p| [round(p.x), round(p.y), round(p.z)]))
    }

    /// Starts again after a gap: the next frame gives a pose.
    pub fn reset(&mut self) {
        self.next = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clip::Clip;

    fn walk() -> Clip {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz");
        Clip::read(path).unwrap()
    }

    #[test]
    fn poses_come_at_the_asked_rate_only_while_wanted_and_match_forward_kinematics() {
        let clip = walk();
        let wanted = Arc::new(AtomicUsize::new(0));
        let p: Arc<str> = Arc::from("p");
        let mut stream = PoseStream::new(&clip.skeleton, 120.0, 30.0, wanted.clone());
        let frame = clip.motion.frame(10);
        assert_eq!(stream.frame(&p, 0, 0.0, frame, None), None, "nobody asked");
        wanted.store(1, Ordering::Relaxed);
        let sent: Vec<u64> = (0..12)
            .filter(|&n| stream.frame(&p, n, 0.0, frame, None).is_some())
            .collect();
        assert_eq!(sent, [0, 4, 8]);
        let pose = stream.frame(&p, 12, 0.1, frame, Some(frame)).unwrap();
        let pose = serde_json::to_value(&pose).unwrap();
        let fk = ForwardKinematics::new(&clip.skeleton);
        let mut expected = fk.new_pose();
        fk.solve(frame, &mut expected);
        let joints = pose["joints"].as_array().unwrap();
        assert_eq!(
            joints.len(),
            clip.skeleton.joints().len() + expected.end_sites.len()
        );
        assert_eq!(pose["parents"][0], -1);
        assert_eq!(pose["parents"].as_array().unwrap().len(), joints.len());
        for (got, want) in joints
            .iter()
            .zip(expected.positions.iter().chain(&expected.end_sites))
        {
            for k in 0..3 {
                assert!((got[k].as_f64().unwrap() - want[k]).abs() <= 0.05 + 1e-9);
            }
        }
        assert_eq!(pose["restyled"], pose["joints"]);
        let mut bad = frame.to_vec();
        bad[7] = f64::NAN;
        assert_eq!(stream.frame(&p, 100, 1.0, &bad, None), None);
    }
}
