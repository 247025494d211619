//! Canonical joints from a hierarchy's shape, for skeletons no map in `skeletons.toml` fits.
//!
//! Written by us: no crate maps an arbitrary BVH hierarchy to body parts. The method uses the
//! rest pose (the offsets) and the tree, and names only where shape cannot decide:
//! 1. **Limb pairs.** Two end joints (leaves) are a mirrored pair when the paths from their
//!    lowest common ancestor have the same number of joints and the same segment lengths
//!    (within 15%). The legs are the longest pair nearest the root; the arms the longest pair
//!    hanging from elsewhere (finger tips make pairs too: the longest wins, and fingers end the
//!    arms' chains).
//! 2. **Trunk.** The hips are the common ancestor of the legs' and the arms' branch points; the
//!    chest is the arms' branch point; the spine the joint after the hips on the way to it; the
//!    neck the joint after the chest on the way to the farthest other end (the head's); the
//!    head the joint named `head` on that path, else its last joint.
//! 3. **Within a limb.** From its end, the first segment at least half as long as the longest
//!    is the shin (forearm) and the segment before it the thigh (upper arm): the upper leg
//!    starts the first, the lower leg the second, the foot is where it ends and the toe the
//!    joint after; a clavicle is the joint before the upper arm.
//! 4. **Left and right** from the names when the two chains' names differ by one `left`/`right`
//!    or `l`/`r` ([`sides`]), else from the side: left is up × forward, with up from the feet
//!    to the hips and forward from the ankles to the toes, in a frame where the body stands
//!    ([`automap_with`]; the rest pose when no frame does).
//! 5. **Units**: the world axis nearest up, and the length unit (m, dm, cm, mm, inch, or CMU's
//!    inch/0.45) that makes the rest pose's hip-to-ankle distance nearest 80 cm.
//!
//! Each part's [`Found`] says which rule placed it, for `motif inspect --joints`.

mod limbs;
mod pose;
pub mod sides;

use nalgebra::Vector3;

use super::Skeleton;
use super::parts::{CanonicalJoint as C, UpAxis};
use crate::frame::Motion;
use limbs::{Pair, limb, pairs};
use pose::{Posed, Rest, leaves};

/// How one canonical joint was found.
pub type Found = &'static str;

/// The result: joint per canonical part, how each was found, the up axis and the unit.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoMap {
    /// Joint index per canonical joint (in [`C::ALL`] order).
    pub joints: [Option<usize>; C::ALL.len()],
    /// How each was found.
    pub found: [Option<Found>; C::ALL.len()],
    /// The world axis nearest the rest pose's up.
    pub up: UpAxis,
    /// Centimetres per unit, guessed from the legs.
    pub length_unit_cm: f64,
    /// How left and right were told apart.
    pub sides_by: Found,
}

/// Why the shape does not give a body.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AutoMapError {
    /// No two end joints mirror each other: no legs.
    #[error("no two limbs mirror each other (legs need two chains of equal segment lengths)")]
    NoLegs,
    /// Only one mirrored pair of limbs.
    #[error("only one pair of mirrored limbs (legs and arms need two)")]
    NoArms,
}

fn normalized(name: &str) -> String {
    let name = name.rsplit([':', '|']).next().unwrap_or(name);
    name.to_ascii_lowercase()
        .trim_start_matches("cc_base_")
        .trim_start_matches("bip01")
        .trim_start_matches("bip001")
        .trim_matches(|c: char| !c.is_ascii_alphanumeric())
        .to_string()
}

/// Maps a skeleton from its shape, with up, forward and sides from its rest pose.
pub fn automap(skeleton: &Skeleton) -> Result<AutoMap, AutoMapError> {
    automap_with(skeleton, None)
}

/// Maps a skeleton from its shape, with up, forward and sides from the first of a few frames
/// of `motion` (its first, and a quarter, half and three quarters in) in which the feet and
/// the head are on opposite sides of the hips, else from the rest pose. Frames come first:
/// exporters such as Bandai's write a rest pose that is a body lying along x, while captured
/// frames stand in the world.
pub fn automap_with(skeleton: &Skeleton, motion: Option<&Motion>) -> Result<AutoMap, AutoMapError> {
    let rest = Rest::new(skeleton);
    let pairs = pairs(&rest);
    let depth = |j: usize| skeleton.depth(j);
    // Legs: of the longest pairs, the one branching nearest the root.
    let longest = pairs.first().ok_or(AutoMapError::NoLegs)?.length;
    let legs = pairs
        .iter()
        .filter(|p| p.length >= 0.6 * longest)
        .min_by_key(|p| depth(p.ancestor))
        .ok_or(AutoMapError::NoLegs)?;
    let in_legs = |j: usize| legs.chains.iter().any(|c| c.contains(&j));
    let arms = pairs
        .iter()
        .find(|p| p.ancestor != legs.ancestor && !in_legs(p.ancestor))
        .ok_or(AutoMapError::NoArms)?;
    let chest = arms.ancestor;
    let chest_path = rest.path(chest);
    let legs_path = rest.path(legs.ancestor);
    let common = chest_path
        .iter()
        .zip(&legs_path)
        .take_while(|(a, b)| a == b)
        .count();
    let hips = chest_path[common.max(1) - 1];
    let mut joints = [None; C::ALL.len()];
    let mut found: [Option<Found>; C::ALL.len()] = [None; C::ALL.len()];
    let mut set = |part: C, joint: Option<usize>, how: Found| {
        if let Some(j) = joint {
            joints[part.index()] = Some(j);
            found[part.index()] = Some(how);
        }
    };
    set(
        C::Hips,
        Some(hips),
        "where the legs' and the arms' branches meet",
    );
    set(C::Chest, Some(chest), "where the arms branch");
    let spine = chest_path.get(common).copied().filter(|&s| s != chest);
    set(C::Spine, spine, "the joint after the hips toward the chest");
    // The head: the farthest end below the chest outside the arms (and their fingers).
    let arm_roots: Vec<usize> = arms
        .chains
        .iter()
        .filter_map(|c| c.first().copied())
        .collect();
    let head_end = leaves(skeleton)
        .into_iter()
        .filter(|&e| {
            let path = rest.path(e);
            e != chest && path.contains(&chest) && !arm_roots.iter().any(|a| path.contains(a))
        })
        .max_by(|&a, &b| {
            let reach = |e: usize| {
                let path = rest.path(e);
                let below = path.iter().position(|&j| j == chest).map_or(0, |i| i + 1);
                rest.segments(chest, &path[below..]).iter().sum::<f64>()
            };
            reach(a).total_cmp(&reach(b))
        });
    let mut head = None;
    if let Some(end) = head_end {
        let path = rest.path(end);
        let after = &path[path.iter().position(|&j| j == chest).map_or(0, |i| i + 1)..];
        set(
            C::Neck,
            after.first().copied(),
            "the joint after the chest toward the head",
        );
        let named = after
            .iter()
            .copied()
            .find(|&j| normalized(&skeleton.joints()[j].name) == "head");
        head = named.or(after.last().copied());
        let how = match named {
            Some(_) => "named head, on the way from the chest",
            None => "the end of the chain from the chest",
        };
        set(C::Head, head, how);
    }
    // Up from the hips to the feet; forward from the ankles to the toes; in the first pose
    // where the legs and the head point away from each other.
    let leg_limbs = legs.chains.clone().map(|c| limb(&rest, legs.ancestor, &c));
    let arm_limbs = arms.chains.clone().map(|c| limb(&rest, arms.ancestor, &c));
    let rest = Posed::choose(skeleton, motion, &rest, hips, head, &legs.chains);
    let feet: Vec<Vector3<f64>> = legs
        .chains
        .iter()
        .filter_map(|c| c.last())
        .map(|&e| rest.tip(e))
        .collect();
    let down = feet.iter().sum::<Vector3<f64>>() / feet.len().max(1) as f64 - rest.positions[hips];
    let up = -down.try_normalize(1e-12).unwrap_or(Vector3::y());
    let mut forward = Vector3::zeros();
    for l in &leg_limbs {
        if let (Some(ankle), Some(toe)) = (l.end, l.after.or(l.end)) {
            let tip = if toe == ankle {
                rest.tip(ankle)
            } else {
                rest.positions[toe]
            };
            forward += tip - rest.positions[ankle];
        }
    }
    forward -= up * up.dot(&forward);
    let forward = forward
        .try_normalize(1e-9)
        .unwrap_or_else(|| up.cross(&Vector3::x()).normalize());
    let left_direction = up.cross(&forward);
    // Which chain of a pair is left: names, else the side.
    let first_names_differ = |pair: &Pair| {
        pair.chains[0]
            .iter()
            .zip(&pair.chains[1])
            .find_map(|(&a, &b)| {
                sides::left_of_pair(&skeleton.joints()[a].name, &skeleton.joints()[b].name)
            })
    };
    let by_names = first_names_differ(legs).zip(first_names_differ(arms));
    let side = |pair: &Pair| {
        let end = |c: &Vec<usize>| c.last().map_or(Vector3::zeros(), |&j| rest.tip(j));
        (end(&pair.chains[0]) - end(&pair.chains[1])).dot(&left_direction) > 0.0
    };
    let (legs_left_first, arms_left_first, sides_by) = match by_names {
        Some((l, a)) => (l, a, "names (left/right or l/r)"),
        None => (
            side(legs),
            side(arms),
            "the side (left is up × forward, forward from the ankles to the toes)",
        ),
    };
    let order = |first_left: bool| if first_left { [0, 1] } else { [1, 0] };
    let [ll, rl] = order(legs_left_first);
    let [la, ra] = order(arms_left_first);
    let leg_parts = [
        (
            ll,
            [C::LeftUpperLeg, C::LeftLowerLeg, C::LeftFoot, C::LeftToe],
        ),
        (
            rl,
            [
                C::RightUpperLeg,
                C::RightLowerLeg,
                C::RightFoot,
                C::RightToe,
            ],
        ),
    ];
    for (i, [upper, lower, foot, toe]) in leg_parts {
        let l = &leg_limbs[i];
        set(
            upper,
            l.upper,
            "leg: start of its first long segment (thigh)",
        );
        set(
            lower,
            l.lower,
            "leg: start of its second long segment (shin)",
        );
        set(foot, l.end, "leg: end of the shin");
        set(toe, l.after, "leg: the joint after the foot");
    }
    let arm_parts = [
        (
            la,
            [
                C::LeftShoulder,
                C::LeftUpperArm,
                C::LeftLowerArm,
                C::LeftHand,
            ],
        ),
        (
            ra,
            [
                C::RightShoulder,
                C::RightUpperArm,
                C::RightLowerArm,
                C::RightHand,
            ],
        ),
    ];
    for (i, [shoulder, upper, lower, hand]) in arm_parts {
        let a = &arm_limbs[i];
        set(
            shoulder,
            a.before,
            "arm: the joint before the upper arm (clavicle)",
        );
        set(
            upper,
            a.upper,
            "arm: start of its first long segment (upper arm)",
        );
        set(
            lower,
            a.lower,
            "arm: start of its second long segment (forearm)",
        );
        set(hand, a.end, "arm: end of the forearm");
    }
    let axis = (0..3)
        .max_by(|&a, &b| up[a].abs().total_cmp(&up[b].abs()))
        .unwrap_or(1);
    let up_axis = [UpAxis::X, UpAxis::Y, UpAxis::Z][axis];
    let leg_length = leg_limbs[0]
        .upper
        .zip(leg_limbs[0].end)
        .map_or(0.0, |(hip, ankle)| {
            (rest.positions[ankle] - rest.positions[hip]).norm()
        });
    Ok(AutoMap {
        joints,
        found,
        up: up_axis,
        length_unit_cm: unit_for(leg_length),
        sides_by,
    })
}

/// The unit (cm per unit) among common ones that makes a hip-to-ankle length nearest 80 cm.
pub fn unit_for(leg_length: f64) -> f64 {
    const UNITS: [f64; 7] = [100.0, 10.0, 1.0, 0.1, 2.54, 2.54 / 0.45, 30.48];
    if leg_length <= 0.0 || !leg_length.is_finite() {
        return 1.0;
    }
    UNITS
        .into_iter()
        .min_by(|a, b| {
            let d = |u: f64| (leg_length * u / 80.0).ln().abs();
            d(*a).total_cmp(&d(*b))
        })
        .unwrap_or(1.0)
}

#[cfg(test)]
mod tests;
