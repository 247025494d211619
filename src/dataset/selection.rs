//! Choosing the labelled clips of a model's classes (to train on, or to evaluate) and holding
//! some out.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use super::cuts::{Cuts, Span};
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
    /// Which of the folders it was found in (its source), from 0.
    pub source: usize,
    /// Who performed it, when the label scheme says.
    pub performer: Option<String>,
    /// The span of the file it is, when a cuts file names one ([`super::cuts`]); else all.
    pub span: Option<Span>,
}

impl Selected {
    /// Reads the clip: the file, or its span.
    pub fn read(&self) -> Result<crate::clip::Clip, crate::clip::ClipError> {
        let clip = crate::clip::Clip::read(&self.path)?;
        match self.span {
            None => Ok(clip),
            Some(span) => clip.excerpt(span),
        }
    }

    /// The file's name, with its span's start and end in seconds when it is a cut
    /// (`001_01.bvh.gz@1.37-2.67`).
    pub fn name(&self) -> String {
        let file = self.path.file_name().unwrap_or_default();
        self.with_span(file.to_string_lossy().into_owned())
    }

    /// The file's path, with its span as [`Self::name`] writes it.
    pub fn display(&self) -> String {
        self.with_span(self.path.display().to_string())
    }

    fn with_span(&self, file: String) -> String {
        match self.span {
            None => file,
            Some(s) => format!(
                "{file}@{}-{}",
                s.start_ms as f64 / 1000.0,
                s.end_ms as f64 / 1000.0
            ),
        }
    }
}

/// A selected clip's style when its label has none (HDM05's clips: actions only).
pub const NO_STYLE: &str = "-";

/// The labelled clips under `folders` whose action maps to a class and whose style is trained
/// (`styles = None` or empty: any style). A clip whose label has no style (CMU's, HDM05's) is
/// chosen with the style [`NO_STYLE`]: it trains its action's model and no style model. A file
/// that `cuts` names gives one clip per cut, with the cut's action, instead of itself.
pub fn select(
    folders: &[PathBuf],
    action_map: &BTreeMap<String, String>,
    styles: Option<&[String]>,
    schemes: &LabelSchemes,
    cuts: &Cuts,
) -> Result<Vec<Selected>, ScanError> {
    let mut chosen = Vec::new();
    for (source, folder) in folders.iter().enumerate() {
        for Entry { path, label } in scan(folder, schemes)? {
            let (raw, style, performer) = match label {
                Some(Label {
                    action,
                    style,
                    performer,
                    ..
                }) => (action, style, performer),
                None => (None, None, None),
            };
            let style = style.unwrap_or_else(|| NO_STYLE.to_string());
            if style != NO_STYLE && styles.is_some_and(|s| !s.is_empty() && !s.contains(&style)) {
                continue;
            }
            let spans: Vec<(String, Option<Span>)> = match cuts.of(&path) {
                Some(list) => list
                    .iter()
                    .map(|c| (c.action.clone(), Some(c.span)))
                    .collect(),
                None => raw.into_iter().map(|raw| (raw, None)).collect(),
            };
            for (raw, span) in spans {
                if let Some(class) = action_map.get(&raw) {
                    chosen.push(Selected {
                        path: path.clone(),
                        action: class.clone(),
                        style: style.clone(),
                        source,
                        performer: performer.clone(),
                        span,
                    });
                }
            }
        }
    }
    Ok(chosen)
}

/// What a cross-validation fold holds out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Holdout {
    /// Fold `index` of `folds`, stratified: in each (action, style) cell, sorted by path and
    /// shuffled with the seed, the `i`th clip goes to fold `i mod folds`.
    Fold {
        /// Number of folds.
        folds: usize,
        /// The fold held out, from 0.
        index: usize,
    },
    /// Every clip of one source (folder index).
    Source(usize),
    /// Every clip of one performer.
    Performer(String),
}

impl Holdout {
    /// Splits clips into (training, held out); `seed` shuffles the folds.
    pub fn split(&self, clips: Vec<Selected>, seed: u64) -> (Vec<Selected>, Vec<Selected>) {
        match self {
            Holdout::Fold { folds, index } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let (mut train, mut hold) = (Vec::new(), Vec::new());
                for (_, mut cell) in cells(clips) {
                    cell.sort_by(|a, b| (&a.path, a.span).cmp(&(&b.path, b.span)));
                    cell.shuffle(&mut rng);
                    for (i, clip) in cell.into_iter().enumerate() {
                        match i % folds.max(&1) == *index {
                            true => hold.push(clip),
                            false => train.push(clip),
                        }
                    }
                }
                (train, hold)
            }
            Holdout::Source(source) => clips.into_iter().partition(|c| c.source != *source),
            Holdout::Performer(who) => clips
                .into_iter()
                .partition(|c| c.performer.as_deref() != Some(who.as_str())),
        }
    }
}

fn cells(clips: Vec<Selected>) -> BTreeMap<(String, String), Vec<Selected>> {
    let mut cells: BTreeMap<(String, String), Vec<Selected>> = BTreeMap::new();
    for clip in clips {
        cells
            .entry((clip.action.clone(), clip.style.clone()))
            .or_default()
            .push(clip);
    }
    cells
}

/// Splits clips into (training, validation): in each (action, style) cell, sorted by path and
/// shuffled with `seed`, `round(fraction · n)` clips are held out (at least one when the
/// fraction is positive and the cell has two or more).
pub fn split(clips: Vec<Selected>, fraction: f64, seed: u64) -> (Vec<Selected>, Vec<Selected>) {
    let cells = cells(clips);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut train, mut hold) = (Vec::new(), Vec::new());
    for (_, mut cell) in cells {
        cell.sort_by(|a, b| (&a.path, a.span).cmp(&(&b.path, b.span)));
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

#[cfg(test)]
mod fold_tests {
    use super::*;

    fn clip(action: &str, style: &str, n: usize, performer: &str) -> Selected {
        Selected {
            path: PathBuf::from(format!("{action}_{style}_{n:03}.bvh")),
            action: action.into(),
            style: style.into(),
            source: n % 2,
            performer: Some(performer.into()),
            span: None,
        }
    }

    #[test]
    fn every_clip_is_held_out_by_exactly_one_fold_and_folds_are_stratified() {
        let clips: Vec<Selected> = (0..23)
            .map(|n| {
                clip(
                    ["walk", "run"][n % 2],
                    ["old", "young", "tired"][n % 3],
                    n,
                    "a",
                )
            })
            .collect();
        let mut held_count = BTreeMap::new();
        for index in 0..5 {
            let (train, hold) = Holdout::Fold { folds: 5, index }.split(clips.clone(), 3);
            assert_eq!(train.len() + hold.len(), clips.len());
            for c in &hold {
                *held_count.entry(c.path.clone()).or_insert(0) += 1;
            }
            // Each cell of 3-4 clips gives a fold at most one.
            let cells = super::cells(hold);
            assert!(cells.values().all(|c| c.len() <= 1), "{cells:?}");
        }
        assert_eq!(held_count.len(), clips.len());
        assert!(held_count.values().all(|&n| n == 1));
    }

    #[test]
    fn sources_and_performers_are_left_out_whole() {
        let clips: Vec<Selected> = (0..10)
            .map(|n| clip("walk", "old", n, ["bd", "bk"][n / 5]))
            .collect();
        let (train, hold) = Holdout::Source(1).split(clips.clone(), 1);
        assert!(hold.iter().all(|c| c.source == 1) && train.iter().all(|c| c.source == 0));
        let (train, hold) = Holdout::Performer("bk".into()).split(clips, 1);
        assert_eq!((train.len(), hold.len()), (5, 5));
        assert!(hold.iter().all(|c| c.performer.as_deref() == Some("bk")));
    }
}
