//! The shipped actions model, `models/actions.motif` (`config/train/actions.toml`, CC BY-SA
//! 3.0): trained on CMU and HDM05 only, it names actions on rigs and performers it never saw,
//! Bandai's and Xia's. Its figures are guarded against `docs/RESULTS.md`; what it is and its
//! licence against `models/README.md`.

mod common;

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::skeleton::canonical::CanonicalMaps;

use common::verdicts::{joint_report, per_action};

const MODEL: &str = "models/actions.motif";

/// Actions only, with a background to segment against, the segmenter settings of a model over
/// few columns, its licence stated beside it; and it reads the shipped CMU clip's rig, whose
/// Euler channels the default model refuses.
#[test]
fn the_actions_model_is_actions_only_with_its_licence_and_reads_the_cmu_rig() {
    let model = Recognizer::load(&common::repo().join(MODEL)).unwrap();
    let actions: Vec<&str> = model.actions.iter().map(|a| a.name.as_str()).collect();
    for a in ["walk", "run", "jump", "kick", "squat", "throw"] {
        assert!(actions.contains(&a), "{actions:?}");
    }
    assert!(model.style_classes().values().all(Vec::is_empty));
    assert!(model.background.is_some());
    assert_eq!(model.penalty_scale, 0.25);
    let readme = std::fs::read_to_string(common::repo().join("models/README.md")).unwrap();
    let section = readme
        .split("## ")
        .find(|s| s.contains("actions.motif") && s.contains("CC BY-SA 3.0"))
        .expect("models/README.md gives actions.motif's licence");
    assert!(section.contains("HDM05"), "{section}");

    let clip = Clip::read(common::repo().join("replay/cmu/007_01.bvh.gz")).unwrap();
    let maps = CanonicalMaps::builtin();
    let answer = model.classify(&clip, &maps).unwrap();
    assert_eq!(answer.action, "walk", "{answer:?}");
    let default = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    assert!(default.classify(&clip, &maps).is_err());
}

#[test]
fn the_actions_model_names_bandai_and_xia_actions_it_never_saw() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let figure = |what: &str, (right, total): (usize, usize), documented: &str| {
        common::figures::share(what, right, total, documented)
    };
    // Neither source's styles are the model's: --any-style judges every clip's action.
    let report = |dir: &str| {
        let dir = shared.join(dir);
        per_action(&joint_report(
            MODEL,
            dir.to_str().unwrap(),
            &["--any-style"],
        ))
    };
    let xia = report("xia2015-style-cmu-skeleton");
    figure("Xia walks", xia["walk"], "3/4");
    figure("Xia runs", xia["run"], "3/4");
    figure("Xia jumps", xia["jump"], "3/4");
    figure("Xia kicks", xia["kick"], "4/4");
    let bandai = report("bandai-namco-research-motiondataset");
    figure("Bandai walks", bandai["walk"], "132/148");
    figure("Bandai runs", bandai["run"], "251/269");
}
