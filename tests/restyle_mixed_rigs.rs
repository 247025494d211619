//! Style differences Γ from a config whose clips come from two rigs: styled Bandai walks and an
//! unstyled CMU walk (as in a model of walk, run and jump across rigs). Γ is built on the rig of
//! the styled clips whichever clip comes first. Before, the first clip's rig was taken, and a
//! CMU clip sorted first left no Bandai clip of the same layout: no Γ at all.

mod common;

use motif::dataset::selection::{NO_STYLE, Selected};
use motif::train::restyle::{RestyleConfig, fit};

#[test]
fn an_unstyled_clip_of_another_rig_first_changes_no_style_difference() {
    let Some(shared) = common::shared_data() else {
        return;
    };
    let d2 = shared.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data",
    );
    let clip = |path: std::path::PathBuf, style: &str| Selected {
        path,
        action: "walk".into(),
        style: style.into(),
        source: 0,
        performer: None,
        span: None,
    };
    let mut styled = Vec::new();
    for style in ["masculine", "feminine"] {
        for take in ["002", "003"] {
            let file = d2.join(format!("dataset-2_walk_{style}_{take}.bvh.gz"));
            styled.push(clip(file, style));
        }
    }
    let cmu = clip(common::repo().join("replay/cmu/007_01.bvh.gz"), NO_STYLE);
    let config: RestyleConfig = toml::from_str("pairs = [[\"masculine\", \"feminine\"]]").unwrap();
    let forest = Default::default();
    let maps = motif::skeleton::canonical::CanonicalMaps::builtin();
    let deltas = |clips: &[&Selected]| fit(&config, &forest, clips, &maps, &|_, _| {}).unwrap();
    let alone = deltas(&styled.iter().collect::<Vec<_>>());
    let mixed = deltas(&std::iter::once(&cmu).chain(&styled).collect::<Vec<_>>());
    let pairs: Vec<(&str, &str)> = alone
        .deltas
        .iter()
        .map(|d| (d.from.as_str(), d.to.as_str()))
        .collect();
    assert_eq!(
        pairs,
        [("masculine", "feminine"), ("feminine", "masculine")],
        "{pairs:?}"
    );
    assert_eq!(mixed.deltas.len(), alone.deltas.len());
    assert!(mixed.deltas == alone.deltas, "the CMU clip changed Γ");
}
