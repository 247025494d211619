//! Where the joints are: the rest pose (offsets only) for the tree's lengths, and a posed
//! frame for the directions.

use nalgebra::Vector3;

use crate::frame::Motion;
use crate::skeleton::Skeleton;
use crate::skeleton::kinematics::ForwardKinematics;

/// The rest pose: where each joint is with every channel at zero, and where each chain ends.
pub(super) struct Rest<'a> {
    pub(super) skeleton: &'a Skeleton,
    pub(super) positions: Vec<Vector3<f64>>,
}

impl<'a> Rest<'a> {
    pub(super) fn new(skeleton: &'a Skeleton) -> Rest<'a> {
        let mut positions: Vec<Vector3<f64>> = Vec::with_capacity(skeleton.len());
        for joint in skeleton.joints() {
            let p = match joint.parent {
                Some(parent) => positions[parent] + joint.offset,
                None => Vector3::zeros(),
            };
            positions.push(p);
        }
        Rest {
            skeleton,
            positions,
        }
    }

    /// The point a chain ending in `joint` reaches: its end site, else the joint.
    pub(super) fn tip(&self, joint: usize) -> Vector3<f64> {
        let j = &self.skeleton.joints()[joint];
        self.positions[joint] + j.end_site.unwrap_or_else(Vector3::zeros)
    }

    /// Path from the root to `joint`, root first.
    pub(super) fn path(&self, joint: usize) -> Vec<usize> {
        let mut path = vec![joint];
        while let Some(parent) = self.skeleton.joints()[*path.last().unwrap_or(&joint)].parent {
            path.push(parent);
        }
        path.reverse();
        path
    }

    /// Segment lengths along `chain` from `from`: from each joint to the next, and the last to
    /// its tip.
    pub(super) fn segments(&self, from: usize, chain: &[usize]) -> Vec<f64> {
        let mut points: Vec<Vector3<f64>> = std::iter::once(from)
            .chain(chain.iter().copied())
            .map(|j| self.positions[j])
            .collect();
        if let Some(&last) = chain.last() {
            points.push(self.tip(last));
        }
        points.windows(2).map(|w| (w[1] - w[0]).norm()).collect()
    }
}

/// Joint and chain-end positions in one pose, for the directions (up, forward, left).
pub(super) struct Posed {
    pub(super) positions: Vec<Vector3<f64>>,
    tips: Vec<Vector3<f64>>,
}

impl Posed {
    pub(super) fn of_rest(rest: &Rest) -> Posed {
        let tips = (0..rest.positions.len()).map(|j| rest.tip(j)).collect();
        Posed {
            positions: rest.positions.clone(),
            tips,
        }
    }

    pub(super) fn of_frame(skeleton: &Skeleton, frame: &[f64]) -> Posed {
        let fk = ForwardKinematics::new(skeleton);
        let mut pose = fk.new_pose();
        fk.solve(frame, &mut pose);
        let mut tips = pose.positions.clone();
        for (site, &joint) in fk.end_site_joints().iter().enumerate() {
            tips[joint] = pose.end_sites[site];
        }
        Posed {
            positions: pose.positions,
            tips,
        }
    }

    pub(super) fn tip(&self, joint: usize) -> Vector3<f64> {
        self.tips[joint]
    }

    /// Whether the feet and the head are on opposite sides of the hips.
    pub(super) fn upright(&self, hips: usize, head: Option<usize>, legs: &[Vec<usize>; 2]) -> bool {
        let Some(head) = head else {
            return true;
        };
        let feet: Vector3<f64> = legs
            .iter()
            .filter_map(|c| c.last())
            .map(|&e| self.tip(e))
            .sum();
        let down = feet / 2.0 - self.positions[hips];
        let up = self.tip(head) - self.positions[hips];
        down.dot(&up) < -0.5 * down.norm() * up.norm()
    }

    pub(super) fn choose(
        skeleton: &Skeleton,
        motion: Option<&Motion>,
        rest: &Rest,
        hips: usize,
        head: Option<usize>,
        legs: &[Vec<usize>; 2],
    ) -> Posed {
        let frames = motion.filter(|m| m.channels() == skeleton.channel_count() && !m.is_empty());
        let candidates = frames.into_iter().flat_map(|m| {
            [0, m.len() / 4, m.len() / 2, 3 * m.len() / 4]
                .map(|f| Posed::of_frame(skeleton, m.frame(f)))
        });
        let mut first = None;
        for posed in candidates.chain(std::iter::once(Posed::of_rest(rest))) {
            if posed.upright(hips, head, legs) {
                return posed;
            }
            first.get_or_insert(posed);
        }
        first.unwrap_or_else(|| Posed::of_rest(rest))
    }
}

pub(super) fn leaves(skeleton: &Skeleton) -> Vec<usize> {
    (0..skeleton.len())
        .filter(|&j| skeleton.children(j).next().is_none())
        .collect()
}
