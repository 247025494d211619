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
                    TrainConfig::read(&file).unwrap_or_else(|e| panic!("{e}"));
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
