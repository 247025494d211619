//! Choosing the labelled clips of a model's classes (to train on, or to evaluate) and holding
//! some out.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use super::labels::{Label, LabelSchemes};
use super::{Entry, ScanError, scan};

/// A clip chosen for training or validation, with its class and style.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selected {
    /// The file.
    pub path: PathBuf,
    /// Its action class.
    pub action: String,
    /// Its style (thesis name).
    pub style: String,
}

/// The labelled clips under `folders` whose action maps to a class and whose style is trained
/// (`styles = None`: any style).
pub fn select(
    folders: &[PathBuf],
    action_map: &BTreeMap<String, String>,
    styles: Option<&[String]>,
    schemes: &LabelSchemes,
) -> Result<Vec<Selected>, ScanError> {
    let mut chosen = Vec::new();
    for folder in folders {
        for Entry { path, label } in scan(folder, schemes)? {
            let Some(Label {
                action: Some(raw),
                style: Some(style),
                ..
            }) = label
            else {
                continue;
            };
            if let Some(class) = action_map.get(&raw)
                && styles.is_none_or(|s| s.contains(&style))
            {
                chosen.push(Selected {
                    path,
                    action: class.clone(),
                    style,
                });
            }
        }
    }
    Ok(chosen)
}

/// Splits clips into (training, validation): in each (action, style) cell, sorted by path and
/// shuffled with `seed`, `round(fraction · n)` clips are held out (at least one when the
/// fraction is positive and the cell has two or more).
pub fn split(clips: Vec<Selected>, fraction: f64, seed: u64) -> (Vec<Selected>, Vec<Selected>) {
    let mut cells: BTreeMap<(String, String), Vec<Selected>> = BTreeMap::new();
    for clip in clips {
        cells
            .entry((clip.action.clone(), clip.style.clone()))
            .or_default()
            .push(clip);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut train, mut hold) = (Vec::new(), Vec::new());
    for (_, mut cell) in cells {
        cell.sort_by(|a, b| a.path.cmp(&b.path));
        cell.shuffle(&mut rng);
        let mut n = (fraction * cell.len() as f64).round() as usize;
        if fraction > 0.0 && n == 0 && cell.len() >= 2 {
            n = 1;
        }
        hold.extend(cell.drain(..n));
        train.extend(cell);
    }
    (train, hold)
}
