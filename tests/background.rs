//! `model.background_of`: the background model learns every clip (`all`, the thesis's) or the
//! distractors alone (`distractors`). Trained here on a few Bandai dataset-2 classes (needs
//! `../shared`).

mod common;

use motif::dataset::labels::LabelSchemes;
use motif::skeleton::canonical::CanonicalMaps;
use motif::train::TrainConfig;

const CONFIG: &str = r#"
name = "background"
[data]
folders = ["DATA"]
holdout = 0.2
seed = 7
[classes]
styles = ["feminine", "masculine"]
distractors = ["wave-left-hand"]
[classes.actions]
walk = ["walk"]
[preprocess]
fps = 30
filter = { type = "none" }
zero_phase = false
features = { kind = "velocity", joints = { list = ["left_foot", "right_foot"] } }
[model]
states = 3
iterations = 3
emission = { type = "gaussian", variance_floor = 1.0 }
BACKGROUND
"#;

/// The background model's training sequences, and the walk model's, under `background_of`.
fn sequences(data: &str, background_of: &str) -> (usize, usize) {
    let text = CONFIG
        .replace("DATA", data)
        .replace("BACKGROUND", background_of);
    let config: TrainConfig = motif::config::from_toml(&text, "test").unwrap();
    let maps = CanonicalMaps::builtin();
    let (model, summaries) =
        motif::train::train(&config, &maps, &LabelSchemes::builtin(), &|_, _| {}).unwrap();
    assert!(model.background.is_some());
    let of = |name: &str| {
        let s = summaries.iter().find(|s| s.name == name).unwrap();
        s.sequences
    };
    (of("background"), of("walk"))
}

#[test]
fn the_background_learns_the_distractors_alone_when_asked() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let data = shared.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data",
    );
    let data = data.to_str().unwrap();
    let (all, walks) = sequences(data, "");
    let (distractors, same_walks) = sequences(data, r#"background_of = "distractors""#);
    assert_eq!(walks, same_walks);
    assert!(walks > 0 && distractors > 0);
    // Every walk style in the config trains the walk model; `all` adds them to the distractors.
    assert_eq!(all, distractors + walks, "{all} = {distractors} + {walks}");
}
