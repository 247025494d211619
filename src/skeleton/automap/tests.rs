use nalgebra::Vector3;

use super::*;
use crate::skeleton::Joint;

/// A small T-pose body (y up, facing +z, left is +x) with the given names: hips, spine, chest,
/// neck, head, then per side (left first) upper leg, lower leg, foot, toe, clavicle, upper arm,
/// forearm, hand.
fn body(names: &[&str; 21]) -> Skeleton {
    let mut joints = Vec::new();
    let mut add = |name: &str, parent: Option<usize>, offset: [f64; 3], end: Option<[f64; 3]>| {
        joints.push(Joint {
            name: name.into(),
            parent,
            offset: Vector3::from(offset),
            channels: vec![],
            first_channel: 0,
            end_site: end.map(Vector3::from),
        });
        joints.len() - 1
    };
    let hips = add(names[0], None, [0.0, 95.0, 0.0], None);
    let spine = add(names[1], Some(hips), [0.0, 10.0, 0.0], None);
    let chest = add(names[2], Some(spine), [0.0, 25.0, 0.0], None);
    let neck = add(names[3], Some(chest), [0.0, 20.0, 0.0], None);
    add(
        names[4],
        Some(neck),
        [0.0, 10.0, 0.0],
        Some([0.0, 18.0, 0.0]),
    );
    for (side, x) in [(0, 1.0), (1, -1.0)] {
        let n = |i: usize| names[5 + side * 8 + i];
        let upper = add(n(0), Some(hips), [9.0 * x, -5.0, 0.0], None);
        let lower = add(n(1), Some(upper), [0.0, -42.0, 0.0], None);
        let foot = add(n(2), Some(lower), [0.0, -40.0, 0.0], None);
        add(n(3), Some(foot), [0.0, -6.0, 12.0], Some([0.0, 0.0, 5.0]));
        let clavicle = add(n(4), Some(chest), [3.0 * x, 15.0, 0.0], None);
        let arm = add(n(5), Some(clavicle), [15.0 * x, 0.0, 0.0], None);
        let forearm = add(n(6), Some(arm), [28.0 * x, 0.0, 0.0], None);
        add(
            n(7),
            Some(forearm),
            [25.0 * x, 0.0, 0.0],
            Some([8.0 * x, 0.0, 0.0]),
        );
    }
    Skeleton::new(joints).unwrap()
}

const PARTS: [C; 21] = {
    use C::*;
    [
        Hips,
        Spine,
        Chest,
        Neck,
        Head,
        LeftUpperLeg,
        LeftLowerLeg,
        LeftFoot,
        LeftToe,
        LeftShoulder,
        LeftUpperArm,
        LeftLowerArm,
        LeftHand,
        RightUpperLeg,
        RightLowerLeg,
        RightFoot,
        RightToe,
        RightShoulder,
        RightUpperArm,
        RightLowerArm,
        RightHand,
    ]
};

fn check(names: &[&str; 21]) -> AutoMap {
    let skeleton = body(names);
    let map = automap(&skeleton).unwrap();
    for (i, part) in PARTS.iter().enumerate() {
        assert_eq!(
            map.joints[part.index()].map(|j| skeleton.joints()[j].name.as_str()),
            Some(names[i]),
            "{}",
            part.name()
        );
        assert!(map.found[part.index()].is_some());
    }
    assert_eq!(map.up, UpAxis::Y);
    map
}

#[test]
fn a_body_with_no_usable_names_is_mapped_from_its_shape_and_sides() {
    let names: Vec<String> = (0..21).map(|i| format!("j{i}")).collect();
    let names: [&str; 21] = std::array::from_fn(|i| names[i].as_str());
    let map = check(&names);
    assert!(map.sides_by.starts_with("the side"));
    assert_eq!(map.length_unit_cm, 1.0);
}

#[test]
fn names_decide_left_and_right_even_against_the_side() {
    // The "right" names are on the +x side: names win.
    let names = [
        "pelvis",
        "spine_01",
        "spine_03",
        "neck_01",
        "head",
        "thigh_r",
        "calf_r",
        "foot_r",
        "ball_r",
        "clavicle_r",
        "upperarm_r",
        "lowerarm_r",
        "hand_r",
        "thigh_l",
        "calf_l",
        "foot_l",
        "ball_l",
        "clavicle_l",
        "upperarm_l",
        "lowerarm_l",
        "hand_l",
    ];
    let skeleton = body(&names);
    let map = automap(&skeleton).unwrap();
    let name = |part: C| map.joints[part.index()].map(|j| skeleton.joints()[j].name.as_str());
    assert_eq!(name(C::LeftUpperLeg), Some("thigh_l"));
    assert_eq!(name(C::RightHand), Some("hand_r"));
    assert!(map.sides_by.starts_with("names"));
}

#[test]
fn units_are_guessed_from_the_legs() {
    assert_eq!(unit_for(0.82), 100.0);
    assert_eq!(unit_for(820.0), 0.1);
    assert_eq!(unit_for(14.5), 2.54 / 0.45);
    assert_eq!(unit_for(32.0), 2.54);
    assert_eq!(unit_for(85.0), 1.0);
    assert_eq!(unit_for(0.0), 1.0);
}

#[test]
fn a_chain_with_no_mirror_is_refused() {
    let joints = (0..4usize)
        .map(|i| Joint {
            name: format!("j{i}"),
            parent: i.checked_sub(1),
            offset: Vector3::new(0.0, 1.0, 0.0),
            channels: vec![],
            first_channel: 0,
            end_site: None,
        })
        .collect();
    let skeleton = Skeleton::new(joints).unwrap();
    assert_eq!(automap(&skeleton), Err(AutoMapError::NoLegs));
}
