//! Label schemes: a clip's file name → its action, style and take.
//!
//! A scheme is a regular expression with named groups `action`, `style` and `take`, an optional
//! table of action codes (Xia's `01` = walk), and an optional take index (CMU's `CMU data.csv`,
//! whose descriptions give the action by keyword). Raw styles go through the thesis style map
//! (`masculinity` → masculine, `exhausted` → tired, …). The built-in schemes and map are
//! `config/labels.toml`, embedded; a user file of the same shape is tried first.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use regex::Regex;
use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError};

/// The built-in schemes for the Bandai, Xia and CMU data sets.
pub const BUILTIN_LABELS_TOML: &str = include_str!("../../config/labels.toml");

/// How far up from a clip's folder a take index is looked for.
const INDEX_SEARCH_DEPTH: usize = 6;

/// A take index: a CSV file that describes each take (CMU's `CMU data.csv`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndexConfig {
    /// The CSV file's name, looked for in the clip's folder and up to six folders above it.
    pub file: String,
    /// CSV columns that identify a take.
    pub key_columns: Vec<String>,
    /// The pattern's groups that hold the same values, in the same order. Values that are
    /// both integers compare as integers (`005` = `5`).
    pub key_groups: Vec<String>,
    /// The column with the free-text description.
    pub description_column: String,
    /// `[keyword, action]` pairs: the keyword found first in the description (at the start of
    /// a word, ignoring case) names the action.
    pub keywords: Vec<[String; 2]>,
}

/// One label scheme, as written in a config file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchemeConfig {
    /// A short name (`bandai`), reported with each label.
    pub name: String,
    /// Regular expression matched against the file name.
    pub pattern: String,
    /// Raw action code → action name. Codes not listed keep their raw text.
    #[serde(default)]
    pub actions: BTreeMap<String, String>,
    /// An optional take index that gives the action (and a description).
    #[serde(default)]
    pub index: Option<IndexConfig>,
}

/// Label schemes and the style map, as written in `config/labels.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelsConfig {
    /// Raw style → thesis style.
    #[serde(default)]
    pub styles: BTreeMap<String, String>,
    /// The schemes, tried in order.
    #[serde(default, rename = "scheme")]
    pub schemes: Vec<SchemeConfig>,
}

/// What a file name says about a clip.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Label {
    /// The action (`walk`, `walk-turn-left`, `jump`), if the scheme gives one.
    pub action: Option<String>,
    /// The style after the style map (`masculine`, `tired`), if the scheme gives one.
    pub style: Option<String>,
    /// The take (`001`).
    pub take: Option<String>,
    /// The style as the file names it (`masculinity`).
    pub raw_style: Option<String>,
    /// Who performed the take, if the scheme says (a `performer` group: HDM05's actor).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub performer: Option<String>,
    /// The scheme that matched.
    pub scheme: String,
    /// The take's description from the scheme's index, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

impl LabelsConfig {
    /// The built-in schemes.
    pub fn builtin() -> LabelsConfig {
        // Checked by this module's tests, so failing here is a build bug.
        config::from_toml(BUILTIN_LABELS_TOML, "built-in labels.toml")
            .expect("the embedded config/labels.toml is valid")
    }

    /// These schemes before the built-in ones; these style entries override built-in ones.
    pub fn before_builtin(mut self) -> LabelsConfig {
        let builtin = LabelsConfig::builtin();
        self.schemes.extend(builtin.schemes);
        for (raw, style) in builtin.styles {
            self.styles.entry(raw).or_insert(style);
        }
        self
    }

    /// Validates every scheme (patterns compile, name at least one label group, index keys
    /// match the pattern's groups) and builds the runtime schemes.
    pub fn build(self, origin: &str) -> Result<LabelSchemes, ConfigError> {
        let mut problems = Vec::new();
        let mut schemes = Vec::new();
        for (i, scheme) in self.schemes.iter().enumerate() {
            let label = format!("scheme {} ({:?})", i + 1, scheme.name);
            if scheme.name.trim().is_empty() {
                problems.push(format!("{label}: name is empty"));
            }
            let regex = match Regex::new(&scheme.pattern) {
                Ok(regex) => regex,
                Err(e) => {
                    problems.push(format!("{label}: pattern does not compile: {e}"));
                    continue;
                }
            };
            let groups: Vec<&str> = regex.capture_names().flatten().collect();
            if !["action", "style", "take"]
                .iter()
                .any(|g| groups.contains(g))
            {
                problems.push(format!(
                    "{label}: pattern has none of the groups action, style, take"
                ));
            }
            if let Some(index) = &scheme.index {
                if index.key_columns.is_empty() || index.key_columns.len() != index.key_groups.len()
                {
                    problems.push(format!(
                        "{label}: index needs as many key_groups as key_columns"
                    ));
                }
                for group in &index.key_groups {
                    if !groups.contains(&group.as_str()) {
                        problems.push(format!(
                            "{label}: index key group {group:?} is not in the pattern"
                        ));
                    }
                }
                if index
                    .keywords
                    .iter()
                    .any(|[k, a]| k.trim().is_empty() || a.trim().is_empty())
                {
                    problems.push(format!("{label}: index keywords must not be empty"));
                }
            }
            schemes.push(Scheme {
                config: scheme.clone(),
                regex,
            });
        }
        for (raw, style) in &self.styles {
            if raw.trim().is_empty() || style.trim().is_empty() {
                problems.push(format!("styles: {raw:?} = {style:?} has an empty side"));
            }
        }
        config::problems_to_result(origin, problems)?;
        Ok(LabelSchemes {
            schemes,
            styles: self.styles,
            indexes: Mutex::default(),
        })
    }
}

#[derive(Debug)]
struct Scheme {
    config: SchemeConfig,
    regex: Regex,
}

/// A take index read from CSV: key values → description.
type TakeIndex = HashMap<Vec<String>, String>;

/// Validated label schemes.
#[derive(Debug)]
pub struct LabelSchemes {
    schemes: Vec<Scheme>,
    styles: BTreeMap<String, String>,
    /// Take indexes already read, by file path (`None`: looked for and absent or unreadable).
    indexes: Mutex<HashMap<PathBuf, Option<Arc<TakeIndex>>>>,
}

/// Normalises a key value so `005` and `5` compare equal.
fn key_value(text: &str) -> String {
    let trimmed = text.trim();
    trimmed
        .parse::<u64>()
        .map_or_else(|_| trimmed.to_string(), |n| n.to_string())
}

/// The action named by the keyword that occurs first in `description`, at a word start.
fn action_from_description(description: &str, keywords: &[[String; 2]]) -> Option<String> {
    let lower = description.to_lowercase();
    let at_word_start = |pos: usize| pos == 0 || !lower.as_bytes()[pos - 1].is_ascii_alphanumeric();
    keywords
        .iter()
        .filter_map(|[keyword, action]| {
            let keyword = keyword.to_lowercase();
            lower
                .match_indices(&keyword)
                .map(|(pos, _)| pos)
                .find(|&pos| at_word_start(pos))
                .map(|pos| (pos, action))
        })
        .min_by_key(|(pos, _)| *pos)
        .map(|(_, action)| action.clone())
}

fn read_index(path: &Path, index: &IndexConfig) -> Option<TakeIndex> {
    let mut reader = csv::Reader::from_path(path).ok()?;
    let headers = reader.headers().ok()?.clone();
    let column = |name: &str| headers.iter().position(|h| h == name);
    let keys: Option<Vec<usize>> = index.key_columns.iter().map(|c| column(c)).collect();
    let keys = keys?;
    let description = column(&index.description_column)?;
    let mut map = TakeIndex::new();
    for record in reader.records().flatten() {
        let key: Option<Vec<String>> = keys.iter().map(|&k| record.get(k).map(key_value)).collect();
        if let (Some(key), Some(text)) = (key, record.get(description)) {
            map.entry(key).or_insert_with(|| text.to_string());
        }
    }
    Some(map)
}

impl LabelSchemes {
    /// The built-in schemes.
    pub fn builtin() -> LabelSchemes {
        // The embedded file is valid (tested), so this cannot fail.
        LabelsConfig::builtin()
            .build("built-in labels.toml")
            .expect("built-in schemes are valid")
    }

    /// The thesis style for a raw style name (unlisted names map to themselves).
    pub fn style(&self, raw: &str) -> String {
        self.styles
            .get(raw)
            .cloned()
            .unwrap_or_else(|| raw.to_string())
    }

    /// The index for a clip: the nearest `file` in the clip's folder or above, read once.
    fn index_for(&self, clip: &Path, index: &IndexConfig) -> Option<Arc<TakeIndex>> {
        let folder = clip.parent()?;
        let candidate = folder
            .ancestors()
            .take(INDEX_SEARCH_DEPTH + 1)
            .map(|dir| dir.join(&index.file))
            .find(|path| path.is_file())?;
        let mut cache = self
            .indexes
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry(candidate.clone())
            .or_insert_with(|| read_index(&candidate, index).map(Arc::new))
            .clone()
    }

    /// The label of the clip at `path`, from the first scheme whose pattern matches its file
    /// name; `None` when no scheme matches.
    pub fn label(&self, path: &Path) -> Option<Label> {
        let name = path.file_name()?.to_str()?;
        let (scheme, captures) = self
            .schemes
            .iter()
            .find_map(|s| s.regex.captures(name).map(|c| (s, c)))?;
        let group = |g: &str| captures.name(g).map(|m| m.as_str().to_string());
        let mut action =
            group("action").map(|raw| scheme.config.actions.get(&raw).cloned().unwrap_or(raw));
        let raw_style = group("style");
        let mut description = None;
        if let Some(index) = &scheme.config.index {
            let key: Option<Vec<String>> = index
                .key_groups
                .iter()
                .map(|g| group(g).map(|v| key_value(&v)))
                .collect();
            if let (Some(key), Some(table)) = (key, self.index_for(path, index))
                && let Some(text) = table.get(&key)
            {
                action = action.or_else(|| action_from_description(text, &index.keywords));
                description = Some(text.clone());
            }
        }
        Some(Label {
            action,
            style: raw_style.as_deref().map(|s| self.style(s)),
            take: group("take"),
            raw_style,
            performer: group("performer"),
            scheme: scheme.config.name.clone(),
            description,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn label(name: &str) -> Option<Label> {
        LabelSchemes::builtin().label(Path::new(name))
    }

    #[test]
    fn builtin_schemes_read_each_data_set_name() {
        let l = label("dataset-1_walk-back_masculinity_001.bvh.gz").unwrap();
        assert_eq!(
            (
                l.action.as_deref(),
                l.style.as_deref(),
                l.take.as_deref(),
                l.raw_style.as_deref()
            ),
            (
                Some("walk-back"),
                Some("masculine"),
                Some("001"),
                Some("masculinity")
            )
        );
        assert_eq!(l.scheme, "bandai");
        let l = label("dataset-2_run_exhausted_017.bvh").unwrap();
        assert_eq!(
            (l.action.as_deref(), l.style.as_deref()),
            (Some("run"), Some("tired"))
        );
        let l = label("proud_16_000.bvh.gz").unwrap();
        assert_eq!(
            (l.action.as_deref(), l.style.as_deref(), l.scheme.as_str()),
            (Some("jump"), Some("proud"), "xia")
        );
        let l = label("007_12.bvh.gz").unwrap();
        assert_eq!(
            (l.action, l.style, l.take.as_deref()),
            (None, None, Some("12"))
        );
        assert_eq!(label("Boxing_Toes.bvh"), None);
    }

    #[test]
    fn the_thesis_style_map_is_complete() {
        let s = LabelSchemes::builtin();
        for (raw, style) in [
            ("masculinity", "masculine"),
            ("exhausted", "tired"),
            ("tired", "tired"),
            ("active", "energetic"),
            ("youthful", "young"),
            ("childish", "young"),
            ("elderly", "old"),
            ("old", "old"),
            ("normal", "neutral"),
            ("feminine", "feminine"),
            ("angry", "angry"),
        ] {
            assert_eq!(s.style(raw), style);
        }
    }

    #[test]
    fn cmu_actions_come_from_the_take_index_by_first_keyword() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("CMU data.csv"),
            "\"Subject\",\"Trial #\",\"Motion Description\"\n\
             1,1,\"playground - forward jumps, turn around\"\n\
             1,14,\"playground - climb, jump down\"\n7,12,\"brisk walk\"\n",
        )
        .unwrap();
        let sub = dir.path().join("All_BVH/subjects/001");
        std::fs::create_dir_all(&sub).unwrap();
        let schemes = LabelSchemes::builtin();
        let l = schemes.label(&sub.join("001_01.bvh.gz")).unwrap();
        assert_eq!(l.action.as_deref(), Some("jump"));
        assert_eq!(
            l.description.as_deref(),
            Some("playground - forward jumps, turn around")
        );
        assert_eq!(
            schemes
                .label(&sub.join("001_14.bvh"))
                .unwrap()
                .action
                .as_deref(),
            Some("climb")
        );
        assert_eq!(
            schemes
                .label(&sub.join("007_12.bvh"))
                .unwrap()
                .action
                .as_deref(),
            Some("walk")
        );
        // A take the index does not list keeps no action.
        assert_eq!(schemes.label(&sub.join("009_01.bvh")).unwrap().action, None);
    }

    #[test]
    fn build_collects_every_problem() {
        let text = r#"
            [styles]
            "" = "x"
            [[scheme]]
            name = "a"
            pattern = "(unclosed"
            [[scheme]]
            name = ""
            pattern = "^(?P<other>x)$"
            [scheme.index]
            file = "f.csv"
            key_columns = ["A"]
            key_groups = ["missing"]
            description_column = "D"
            keywords = [["", "walk"]]
        "#;
        let config: LabelsConfig = config::from_toml(text, "t").unwrap();
        let ConfigError::Invalid { problems, .. } = config.build("t").unwrap_err() else {
            panic!("expected Invalid");
        };
        assert_eq!(problems.len(), 6, "{problems:#?}");
        assert!(
            config::from_toml::<LabelsConfig>("[[scheme]]\nname='a'\npattern='x'\ncolor=1\n", "t")
                .is_err()
        );
    }
}
