//! A model with a style part (`[styles]` in its training config): the action named on velocity
//! features that any rig gives, the style on the thesis's features of the Bandai rig. Trained
//! here on Bandai dataset-2 (needs `../shared`); nearest-neighbour segmentation through a part on
//! the shipped models.

mod common;

use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;

const OUTER: &str = r#"
name = "two-parts"
[data]
folders = ["DATA"]
holdout = 0.2
seed = 7
[classes]
styles = ["feminine", "masculine", "tired", "energetic", "young", "old", "neutral"]
distractors = ["wave-both-hands", "bow", "punch", "kick"]
[classes.actions]
walk = ["walk"]
run = ["run", "dash"]
[preprocess]
fps = 30
filter = { type = "none" }
zero_phase = false
features = { kind = "velocity", joints = { list = ["left_foot", "right_foot"] } }
[model]
states = 8
iterations = 20
emission = { type = "gaussian", variance_floor = 0.01 }
outlier = { spread = 10.0 }
[styles]
config = "PART"
"#;

const PART: &str = r#"
name = "styles"
[data]
folders = ["DATA"]
[classes]
styles = ["feminine", "masculine", "tired", "energetic", "young", "old", "neutral"]
[classes.actions]
walk = ["walk"]
run = ["run", "dash"]
[preprocess]
fps = 30
filter = { type = "none" }
zero_phase = false
features = { kind = "thesis", joints = "all", heading = "hips" }
[model]
states = 8
iterations = 20
emission = { type = "gaussian", variance_floor = 0.01 }
"#;

/// The composite model, trained into `dir`.
fn train(shared: &std::path::Path, dir: &std::path::Path) -> Recognizer {
    let data = shared.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data",
    );
    let part = dir.join("part.toml");
    std::fs::write(&part, PART.replace("DATA", data.to_str().unwrap())).unwrap();
    let outer = OUTER
        .replace("DATA", data.to_str().unwrap())
        .replace("PART", part.to_str().unwrap());
    let config = dir.join("two-parts.toml");
    std::fs::write(&config, outer).unwrap();
    let model = dir.join("two-parts.motif");
    let out = common::motif_stdout(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "-o",
        model.to_str().unwrap(),
    ]);
    // The part's models are listed with the model's, and counted.
    let out = String::from_utf8(out).unwrap();
    assert!(out.contains("\npart:walk/tired "), "{out}");
    assert!(
        out.contains("33 models from"),
        "2 actions, 14 styles, the background, the part's 16: {out}"
    );
    Recognizer::load(&model).unwrap()
}

#[test]
fn the_part_names_the_style_of_the_action_the_model_names_and_none_on_a_rig_it_refuses() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let model = train(&shared, dir.path());
    let part = model.style_part.as_deref().expect("a style part");
    assert_eq!(part.preprocess.features.kind.name(), "thesis");
    assert_eq!(model.preprocess.features.kind.name(), "velocity");
    let maps = CanonicalMaps::builtin();

    // Held-out Bandai takes: wherever the part alone names the same action as the model, the
    // model's style is the part's own choice among that action's styles.
    let data = shared.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data",
    );
    let held: Vec<std::path::PathBuf> = model
        .info
        .validation_files
        .iter()
        .map(|f| data.join(f))
        .collect();
    assert!(held.len() >= 40, "{} held out", held.len());
    let mut agreed = 0;
    for path in held.iter().take(40) {
        let clip = Clip::read(path).unwrap();
        let c = model.classify(&clip, &maps).unwrap();
        let own = part.classify(&clip, &maps).unwrap();
        assert!(c.style.is_some() && c.style_refused.is_none(), "{path:?}");
        if own.action == c.action {
            agreed += 1;
            assert_eq!(c.style, own.style, "{path:?}");
            assert_eq!(c.style_scores, own.style_scores, "{path:?}");
        }
    }
    assert!(agreed >= 30, "the part agreed on {agreed} of 40 actions");

    // Xia's skeleton: the velocity features accept it, the thesis features do not (its Euler
    // channels come in another order). The action is named; the style is not, and why is said.
    let xia = shared.join("xia2015-style-cmu-skeleton");
    let xia_files = common::bvh_files(&xia);
    let clip = Clip::read(xia_files.first().unwrap()).unwrap();
    assert!(part.classify(&clip, &maps).is_err(), "the part refuses Xia");
    let c = model.classify(&clip, &maps).unwrap();
    assert_eq!(c.style, None);
    let why = c.style_refused.expect("the reason");
    assert!(why.contains("columns"), "{why}");
    let file = dir.path().join("two-parts.motif");
    let text = common::motif_stdout(&[
        "classify",
        "--model",
        file.to_str().unwrap(),
        xia_files[0].to_str().unwrap(),
    ]);
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("no style: the style part's features"),
        "{text}"
    );

    // Live: on the Bandai rig the segments' styles are the part's; on Xia's there are none.
    let walk = held
        .iter()
        .find(|p| p.to_string_lossy().contains("_walk_"))
        .unwrap();
    let bandai = Clip::read(walk).unwrap();
    let mut segmenter =
        Segmenter::new(&model, &bandai.skeleton, &maps, SegmenterConfig::default()).unwrap();
    let names: Vec<&str> = part.styles["walk"]
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    let walk_index = 1 + model.actions.iter().position(|a| a.name == "walk").unwrap();
    assert_eq!(segmenter.style_scores(walk_index).len(), names.len());
    let mut styles = Vec::new();
    let mut take = |s: &Segmenter, e: Event| {
        if let Event::Segment(seg) = e {
            let style = seg.style.map(|i| s.style_name(seg.action, i).to_string());
            styles.push((s.action_name(seg.action).to_string(), style));
        }
    };
    for frame in bandai.motion.frames() {
        segmenter.process(frame, &mut take);
    }
    segmenter.flush(&mut take);
    assert!(!styles.is_empty(), "no segment in {walk:?}");
    for (_, style) in &styles {
        let style = style.as_deref().expect("a style");
        assert!(names.contains(&style), "{style} is not one of {names:?}");
    }
    let segmenter =
        Segmenter::new(&model, &clip.skeleton, &maps, SegmenterConfig::default()).unwrap();
    assert!(
        segmenter.style_scores(walk_index).is_empty(),
        "no styles on Xia"
    );
}

/// Nearest-neighbour segmentation runs on the part's references, and its segments are numbered
/// as the model's own actions and styles: a model of twelve actions (the shipped actions
/// model) with the default model as its part names the walk the default model's references
/// find. Before, the part's action numbers were read as the model's (the walk as another action).
#[test]
fn nearest_neighbour_segments_of_a_part_are_named_as_the_model_names_them() {
    let repo = common::repo();
    let part = Recognizer::load(&repo.join("models/default.motif")).unwrap();
    let mut model = Recognizer::load(&repo.join("models/actions.motif")).unwrap();
    model.knn = None;
    model.style_part = Some(Box::new(part.clone()));
    let maps = CanonicalMaps::builtin();
    let clip = Clip::read(repo.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let metric = motif::model::knn::Metric::Abs;
    let named = |r: &Recognizer| -> Vec<(String, Option<String>, u64, u64)> {
        motif::segment::nearest::segment(r, metric, &clip, &maps)
            .unwrap()
            .into_iter()
            .map(|(s, _)| {
                let action = r.actions[s.action - 1].name.clone();
                let style = s.style.map(|i| r.style_classes()[&action][i].name.clone());
                (action, style, s.start_frame, s.end_frame)
            })
            .collect()
    };
    let own = named(&part);
    assert!(own.iter().any(|(a, ..)| a == "walk"), "{own:?}");
    assert_eq!(named(&model), own);
}
