//! Automatic skeleton mapping on real skeletons: every skeleton in `../shared/data` (Bandai 1
//! and 2, Xia on CMU's 31 joints, CMU through Character Creator, HDM05's three actors as ASF)
//! mapped from its shape alone gives the joints its map in `config/skeletons.toml` names; and a
//! real skeleton renamed into each common convention (OptiTrack Motive, Xsens MVN, Mixamo,
//! Unreal, Unity, Rokoko, and no usable names at all) maps without a map file, to the same
//! joints, and with the same up axis.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use motif::clip::Clip;
use motif::skeleton::automap::automap_with;
use motif::skeleton::canonical::{AUTO, CanonicalJoint, CanonicalMaps};
use motif::skeleton::{Joint, Skeleton};

/// The parts where the shape and the named map disagree, as `part: shape vs named`.
fn disagreements(clip: &Clip) -> Vec<String> {
    let named = CanonicalMaps::builtin().resolve(&clip.skeleton).unwrap();
    assert_ne!(named.name, AUTO);
    let auto = automap_with(&clip.skeleton, Some(&clip.motion))
        .unwrap_or_else(|e| panic!("{}: {e}", clip.file_name()));
    let name =
        |j: Option<usize>| j.map_or("-".to_string(), |j| clip.skeleton.joints()[j].name.clone());
    assert_eq!(auto.up, named.up, "{}", clip.file_name());
    CanonicalJoint::ALL
        .into_iter()
        .filter(|&c| named.get(c).is_some() && auto.joints[c.index()] != named.get(c))
        .map(|c| {
            format!(
                "{}: {} vs {}",
                c.name(),
                name(auto.joints[c.index()]),
                name(named.get(c))
            )
        })
        .collect()
}

/// One file per distinct skeleton (joints and offsets: each performer's calibration) under
/// `dir`, at most `most`.
fn one_per_skeleton(dir: &Path, most: usize) -> Vec<PathBuf> {
    let mut seen: Vec<Skeleton> = Vec::new();
    let mut chosen = Vec::new();
    let schemes = motif::dataset::labels::LabelSchemes::builtin();
    for entry in motif::dataset::scan(dir, &schemes).unwrap() {
        let Ok(clip) = Clip::read(&entry.path) else {
            continue;
        };
        if chosen.len() < most && !seen.contains(&clip.skeleton) {
            seen.push(clip.skeleton);
            chosen.push(entry.path);
        }
    }
    chosen
}

#[test]
fn every_shared_skeleton_maps_from_its_shape_as_its_named_map_does() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let mut report = BTreeMap::new();
    let mut count = 0;
    for source in [
        "bandai-namco-research-motiondataset",
        "xia2015-style-cmu-skeleton",
        "cmu-mocap-iclone-cc-skeleton",
        "hdm05-cut-clips",
    ] {
        for path in one_per_skeleton(&data.join(source), 8) {
            let clip = Clip::read(&path).unwrap();
            count += 1;
            let wrong = disagreements(&clip);
            if !wrong.is_empty() {
                report.insert(path.display().to_string(), wrong);
            }
        }
    }
    println!("{count} skeletons checked");
    assert!(count >= 12, "{count}");
    assert!(report.is_empty(), "{report:#?}");
}

/// The Bandai walk with its joints renamed by `rename` (joint name → new name).
fn renamed(rename: &dyn Fn(&str) -> String) -> Clip {
    let mut clip =
        Clip::read(common::repo().join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
            .unwrap();
    let joints: Vec<Joint> = clip
        .skeleton
        .joints()
        .iter()
        .map(|j| Joint {
            name: rename(&j.name),
            ..j.clone()
        })
        .collect();
    clip.skeleton = Skeleton::new(joints).unwrap();
    clip
}

/// Bandai joint → name in a convention, for the trunk and the left side (`L` → `R` gives the
/// right side by the convention's own rule).
type Table = [(&'static str, &'static str); 13];

/// A convention: its name, its table, and how it names the right side from the left.
type Convention = (&'static str, Table, fn(&str) -> String);

const CONVENTIONS: [Convention; 6] = [
    (
        "optitrack-motive",
        [
            ("Hips", "Hips"),
            ("Spine", "Ab"),
            ("Chest", "Chest"),
            ("Neck", "Neck"),
            ("Head", "Head"),
            ("Shoulder", "LeftCollar"),
            ("UpperArm", "LeftShoulder"),
            ("LowerArm", "LeftElbow"),
            ("Hand", "LeftWrist"),
            ("UpperLeg", "LeftHip"),
            ("LowerLeg", "LeftKnee"),
            ("Foot", "LeftAnkle"),
            ("Toes", "LeftToe"),
        ],
        |n| n.replacen("Left", "Right", 1),
    ),
    (
        "xsens-mvn",
        [
            ("Hips", "Pelvis"),
            ("Spine", "L5"),
            ("Chest", "T8"),
            ("Neck", "Neck"),
            ("Head", "Head"),
            ("Shoulder", "LeftShoulder"),
            ("UpperArm", "LeftUpperArm"),
            ("LowerArm", "LeftForeArm"),
            ("Hand", "LeftHand"),
            ("UpperLeg", "LeftUpperLeg"),
            ("LowerLeg", "LeftLowerLeg"),
            ("Foot", "LeftFoot"),
            ("Toes", "LeftToe"),
        ],
        |n| n.replacen("Left", "Right", 1),
    ),
    (
        "mixamo",
        [
            ("Hips", "mixamorig:Hips"),
            ("Spine", "mixamorig:Spine"),
            ("Chest", "mixamorig:Spine2"),
            ("Neck", "mixamorig:Neck"),
            ("Head", "mixamorig:Head"),
            ("Shoulder", "mixamorig:LeftShoulder"),
            ("UpperArm", "mixamorig:LeftArm"),
            ("LowerArm", "mixamorig:LeftForeArm"),
            ("Hand", "mixamorig:LeftHand"),
            ("UpperLeg", "mixamorig:LeftUpLeg"),
            ("LowerLeg", "mixamorig:LeftLeg"),
            ("Foot", "mixamorig:LeftFoot"),
            ("Toes", "mixamorig:LeftToeBase"),
        ],
        |n| n.replacen("Left", "Right", 1),
    ),
    (
        "unreal-mannequin",
        [
            ("Hips", "pelvis"),
            ("Spine", "spine_01"),
            ("Chest", "spine_03"),
            ("Neck", "neck_01"),
            ("Head", "head"),
            ("Shoulder", "clavicle_l"),
            ("UpperArm", "upperarm_l"),
            ("LowerArm", "lowerarm_l"),
            ("Hand", "hand_l"),
            ("UpperLeg", "thigh_l"),
            ("LowerLeg", "calf_l"),
            ("Foot", "foot_l"),
            ("Toes", "ball_l"),
        ],
        |n| format!("{}_r", n.strip_suffix("_l").unwrap_or(n)),
    ),
    (
        "unity-humanoid",
        [
            ("Hips", "Hips"),
            ("Spine", "Spine"),
            ("Chest", "Chest"),
            ("Neck", "Neck"),
            ("Head", "Head"),
            ("Shoulder", "LeftShoulder"),
            ("UpperArm", "LeftUpperArm"),
            ("LowerArm", "LeftLowerArm"),
            ("Hand", "LeftHand"),
            ("UpperLeg", "LeftUpperLeg"),
            ("LowerLeg", "LeftLowerLeg"),
            ("Foot", "LeftFoot"),
            ("Toes", "LeftToes"),
        ],
        |n| n.replacen("Left", "Right", 1),
    ),
    (
        "rokoko",
        [
            ("Hips", "Hips"),
            ("Spine", "Spine1"),
            ("Chest", "Spine4"),
            ("Neck", "Neck"),
            ("Head", "Head"),
            ("Shoulder", "LeftShoulder"),
            ("UpperArm", "LeftArm"),
            ("LowerArm", "LeftForeArm"),
            ("Hand", "LeftHand"),
            ("UpperLeg", "LeftThigh"),
            ("LowerLeg", "LeftShin"),
            ("Foot", "LeftFoot"),
            ("Toes", "LeftToe"),
        ],
        |n| n.replacen("Left", "Right", 1),
    ),
];

fn convention_name(table: &Table, right: fn(&str) -> String, bandai: &str) -> String {
    if bandai == "joint_Root" {
        return "Reference".into();
    }
    let (base, side) = match bandai.rsplit_once('_') {
        Some((base, side)) if side == "L" || side == "R" => (base, Some(side)),
        _ => (bandai, None),
    };
    let left = table
        .iter()
        .find(|(b, _)| *b == base)
        .map(|(_, n)| *n)
        .expect("every Bandai joint is in the table");
    match side {
        Some("R") => right(left),
        _ => left.to_string(),
    }
}

#[test]
fn each_convention_maps_without_a_map_file_to_the_same_joints() {
    let bandai = renamed(&|n| n.to_string());
    let reference = CanonicalMaps::builtin().resolve(&bandai.skeleton).unwrap();
    let conventions = CONVENTIONS
        .iter()
        .map(|(name, table, right)| {
            (
                *name,
                Box::new(move |n: &str| convention_name(table, *right, n))
                    as Box<dyn Fn(&str) -> String>,
            )
        })
        .chain(std::iter::once((
            "no names",
            Box::new(|n: &str| {
                format!(
                    "joint{}",
                    n.len() * 7 + n.chars().map(|c| c as usize).sum::<usize>()
                )
            }) as Box<dyn Fn(&str) -> String>,
        )));
    for (convention, rename) in conventions {
        let clip = renamed(&*rename);
        let map = CanonicalMaps::builtin()
            .resolve_with(&clip.skeleton, Some(&clip.motion))
            .unwrap();
        assert_eq!(map.name, AUTO, "{convention}: a named map fit");
        for part in CanonicalJoint::ALL {
            assert_eq!(
                map.get(part),
                reference.get(part),
                "{convention}: {}",
                part.name()
            );
            assert!(map.how(part).is_some());
        }
        assert_eq!(map.up, reference.up, "{convention}");
        assert_eq!(map.length_unit_cm, 1.0, "{convention}");
    }
}
