//! Across rigs (`config/train/across-rigs.toml`, docs/RESULTS.md "Across rigs"): a model of
//! walk, run and jump trained on Bandai and CMU, with CMU's jumps cut from a longer take, the
//! velocity features and augmentation, tested on rigs and performers it never saw: Xia's CMU
//! skeleton and HDM05's three actors. The figures are guarded against the page. The velocity
//! features' own test needs only the shipped replay clips.

mod common;

use std::collections::BTreeMap;

use motif::clip::Clip;
use motif::dataset::cuts::Cuts;
use motif::dataset::labels::LabelSchemes;
use motif::dataset::selection::{NO_STYLE, select};
use motif::skeleton::canonical::CanonicalMaps;
use motif::transforms::features::{FeatureConfig, FeatureExtractor, FeatureKind, JointSelection};

use common::features::{feature_rows, replay};
use common::verdicts::{joint_report, per_action};

/// Every cut of `config/cuts/cmu-jumps.csv` is a jump: the hips rise more than 0.15 leg
/// lengths above where the cut starts, and come down again as far.
#[test]
fn the_cmu_jump_cuts_are_ten_jumps_of_take_001_01() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let cuts = Cuts::read(&[common::repo().join("config/cuts/cmu-jumps.csv")]).unwrap();
    let map = BTreeMap::from([("jump".to_string(), "jump".to_string())]);
    let folder = shared.join("cmu-mocap-iclone-cc-skeleton");
    let styles = vec!["neutral".to_string()];
    let clips = select(
        &[folder],
        &map,
        Some(&styles),
        &LabelSchemes::builtin(),
        &cuts,
    )
    .unwrap();
    assert_eq!(clips.len(), 10, "{clips:?}");
    let maps = CanonicalMaps::builtin();
    for s in &clips {
        assert_eq!(s.style, NO_STYLE);
        assert!(s.name().starts_with("001_01.bvh.gz@"), "{}", s.name());
        let clip = s.read().unwrap();
        let (frames, fps) = (clip.motion.len(), clip.motion.fps());
        assert!(
            ((frames as f64 / fps) - 1.3).abs() < 0.05,
            "{frames} at {fps}"
        );
        let map = maps
            .resolve_with(&clip.skeleton, Some(&clip.motion))
            .unwrap();
        let config = FeatureConfig {
            kind: FeatureKind::Velocity,
            ..FeatureConfig::default()
        };
        let mut features = FeatureExtractor::new(&config, &clip.skeleton, &map, fps).unwrap();
        let up = features
            .columns()
            .iter()
            .position(|c| c.name == "root.vel_up")
            .unwrap();
        // The hips' height above the first frame's, in leg lengths.
        let mut row = vec![0.0; features.columns().len()];
        let mut heights = vec![0.0];
        for frame in clip.motion.frames() {
            if features.process(frame, &mut row) {
                heights.push(heights[heights.len() - 1] + row[up] / fps);
            }
        }
        let peak = heights.iter().cloned().fold(f64::MIN, f64::max);
        let (rise, end) = (peak, peak - heights[heights.len() - 1]);
        assert!(
            rise > 0.15 && end > 0.15,
            "{}: rise {rise:.2}, fall {end:.2}",
            s.name()
        );
    }
}

#[test]
fn a_model_of_bandai_and_cmu_names_xia_and_hdm05_actions() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("across-rigs.motif");
    let model = model.to_str().unwrap();
    common::motif_stdout(&[
        "train",
        "--config",
        "config/train/across-rigs.toml",
        "-o",
        model,
    ]);
    let xia = shared.join("xia2015-style-cmu-skeleton");
    let hdm05 = shared.join("hdm05-cut-clips");
    // Xia's styles are not the model's: --any-style judges their actions all the same.
    let xia = per_action(&joint_report(
        model,
        xia.to_str().unwrap(),
        &["--any-style"],
    ));
    let hdm05 = per_action(&joint_report(model, hdm05.to_str().unwrap(), &[]));
    let figure = |what: &str, (right, total): (usize, usize), documented: &str| {
        common::figures::share(what, right, total, documented)
    };
    figure("Xia walks", xia["walk"], "4/4");
    figure("Xia runs", xia["run"], "4/4");
    figure("Xia jumps", xia["jump"], "3/4");
    figure("HDM05 hops", hdm05["jump"], "30/30");
    figure("HDM05 jogs", hdm05["run"], "10/10");
}

/// The velocity kind is the position kind's velocity columns, plus `feet.min_speed`: the slower
/// foot's world speed, near zero while a foot is planted (every frame of a walk), well above it
/// in a run's flight phases.
#[test]
fn velocity_features_are_the_position_velocities_and_the_slower_foot_tells_a_run() {
    let config = |kind| FeatureConfig {
        kind,
        joints: JointSelection::Lower7,
        root: true,
        body: true,
        heading: Default::default(),
    };
    let walk = replay("bandai/dataset-2_walk_masculine_002.bvh.gz");
    let (position_names, position) = feature_rows(&walk, &config(FeatureKind::Position));
    let (names, velocity) = feature_rows(&walk, &config(FeatureKind::Velocity));
    assert!(names.iter().all(|n| !n.contains(".pos_")), "{names:?}");
    assert_eq!(names.last().map(String::as_str), Some("body.net_velocity"));
    for (i, name) in names.iter().enumerate() {
        let Some(j) = position_names.iter().position(|p| p == name) else {
            assert_eq!(name, "feet.min_speed");
            continue;
        };
        for (a, b) in velocity.iter().zip(&position) {
            assert!((a[i] - b[j]).abs() < 1e-12, "{name}");
        }
    }
    let min_speed = |clip: &Clip| {
        let (names, rows) = feature_rows(clip, &config(FeatureKind::Velocity));
        let c = names.iter().position(|n| n == "feet.min_speed").unwrap();
        rows.iter().map(|r| r[c]).sum::<f64>() / rows.len() as f64
    };
    let run = replay("bandai/dataset-2_run_feminine_002.bvh.gz");
    let (walking, running) = (min_speed(&walk), min_speed(&run));
    println!("mean slower-foot speed: walk {walking:.2}, run {running:.2} leg lengths/s");
    assert!(
        walking < 0.5 && running > 3.0 * walking,
        "{walking} {running}"
    );
}

/// `data.exclude` leaves files out of a config's clips, by name with or without `.gz`.
#[test]
fn excluded_takes_are_never_selected() {
    if common::shared_data().is_none() {
        return;
    }
    let path = common::repo().join("config/train/across-rigs.toml");
    let mut config = motif::train::TrainConfig::read(&path).unwrap();
    let schemes = LabelSchemes::builtin();
    let names = |config: &motif::train::TrainConfig| -> Vec<String> {
        let clips = motif::train::config_clips(config, &schemes).unwrap();
        clips.actions.iter().map(|s| s.name()).collect()
    };
    let all = names(&config);
    assert!(all.iter().any(|n| n == "007_03.bvh.gz"), "{all:?}");
    config.data.exclude = vec!["007_03.bvh".into(), "007_04.bvh.gz".into()];
    let kept = names(&config);
    assert_eq!(kept.len(), all.len() - 2);
    assert!(
        !kept
            .iter()
            .any(|n| n.starts_with("007_03") || n.starts_with("007_04"))
    );
}
