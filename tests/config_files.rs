//! Every file in `config/` loads and validates, and the built-in defaults are exactly these
//! files (they are embedded, so the two cannot drift).

mod common;

use motif::config;
use motif::dataset::labels::{BUILTIN_LABELS_TOML, LabelsConfig};
use motif::engine::config::EngineConfig;
use motif::skeleton::canonical::{BUILTIN_SKELETONS_TOML, CanonicalMapsConfig};
use motif::train::TrainConfig;

#[test]
fn every_config_file_loads_and_validates() {
    let dir = common::repo().join("config");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let origin = path.display().to_string();
        match name.as_str() {
            "skeletons.toml" => {
                let maps: CanonicalMapsConfig = config::read_toml(&path).unwrap();
                maps.validate(&origin).unwrap();
                assert_eq!(
                    std::fs::read_to_string(&path).unwrap(),
                    BUILTIN_SKELETONS_TOML
                );
            }
            "labels.toml" => {
                let labels: LabelsConfig = config::read_toml(&path).unwrap();
                labels.build(&origin).unwrap();
                assert_eq!(std::fs::read_to_string(&path).unwrap(), BUILTIN_LABELS_TOML);
            }
            "train" => {
                for entry in std::fs::read_dir(&path).unwrap() {
                    let file = entry.unwrap().path();
                    assert_eq!(
                        file.extension().and_then(|e| e.to_str()),
                        Some("toml"),
                        "{}",
                        file.display()
                    );
                    let train = TrainConfig::read(&file).unwrap_or_else(|e| panic!("{e}"));
                    // Its cuts files read from the repository root, as the config says.
                    let cuts = train.data.cuts.iter().map(|c| common::repo().join(c));
                    motif::dataset::cuts::Cuts::read(&cuts.collect::<Vec<_>>())
                        .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
                    checked += 1;
                }
                continue;
            }
            "cuts" => {
                for entry in std::fs::read_dir(&path).unwrap() {
                    let file = entry.unwrap().path();
                    let cuts = motif::dataset::cuts::Cuts::read(std::slice::from_ref(&file))
                        .unwrap_or_else(|e| panic!("{e}"));
                    assert!(!cuts.is_empty(), "{}", file.display());
                    checked += 1;
                }
                continue;
            }
            "default.toml" => {
                EngineConfig::load(&path).unwrap_or_else(|e| panic!("{e}"));
            }
            "examples" => {
                for entry in std::fs::read_dir(&path).unwrap() {
                    let file = entry.unwrap().path();
                    EngineConfig::load(&file).unwrap_or_else(|e| panic!("{e}"));
                    checked += 1;
                }
                continue;
            }
            other => panic!("config/{other} has no loader in this test: add one"),
        }
        checked += 1;
    }
    assert!(checked >= 9, "{checked}");
}

/// The engine config's `[segmenter]` table reaches every performer's segmenter: the shipped
/// session replayed with `decision_delay_s = 1.0` has its segments decided a second after they
/// end (latency_s ≥ 0.95), where the default 0.3 s decides them sooner (latency_s < 0.6). The
/// last segment is left out: it is settled at the end of the stream, not by the delay.
#[test]
fn the_segmenter_table_of_the_engine_config_sets_the_decision_delay() {
    use common::engine::{of, replay, start};
    let session = common::repo().join("replay/sessions/walk-run-dash-walk.bvh.gz");
    let mut latencies = Vec::new();
    for extra in ["", "[segmenter]\ndecision_delay_s = 1.0\n"] {
        let engine = start(extra);
        replay(engine.port, &session, &["--speed", "4", "--performer", "p"]);
        let events = engine.stop();
        let segments = of(&events, "segment", "p");
        assert!(segments.len() >= 3, "{extra}: {segments:?}");
        let decided: Vec<f64> = segments[..segments.len() - 1]
            .iter()
            .map(|s| s["latency_s"].as_f64().unwrap())
            .collect();
        latencies.push(decided);
    }
    assert!(latencies[0].iter().all(|&l| l < 0.6), "{latencies:?}");
    assert!(latencies[1].iter().all(|&l| l >= 0.95), "{latencies:?}");
}

/// A `[segmenter]` value out of range is a problem of the config, named by its key.
#[test]
fn a_segmenter_setting_out_of_range_is_a_config_problem() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("engine.toml");
    let root = common::repo();
    std::fs::write(
        &path,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\n\n\
             [segmenter]\nenter_log_prob = 3.0\n\
             max_segment_s = 0\nlikelihood_every = 5\n",
            root.join("models/default.motif"),
            root.join(common::engine::WALK),
        ),
    )
    .unwrap();
    let text = EngineConfig::load(&path).unwrap_err().to_string();
    for key in [
        "segmenter.enter_log_prob = 3 must be negative",
        "segmenter.max_segment_s = 0 must be in (0, 600] seconds",
        "segmenter.likelihood_every: set output.likelihoods_every instead",
    ] {
        assert!(text.contains(key), "{key} missing from {text}");
    }
}
