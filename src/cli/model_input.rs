//! What the model commands read first: a model file (with a clear error), and the labelled
//! clips of a folder that are of the model's classes.

use std::collections::BTreeSet;

use super::Reported;
use motif::recognizer::Recognizer;

/// The model file at `path`, or an error that names it.
pub(super) fn load(path: &std::path::Path) -> anyhow::Result<Recognizer> {
    Recognizer::load(path).map_err(|e| Reported(format!("{}: {e}", path.display())).into())
}

/// The labelled clips under `data` of the model's action classes and styles.
pub(super) fn model_clips(
    recognizer: &Recognizer,
    data: &std::path::Path,
    schemes: &motif::dataset::labels::LabelSchemes,
) -> anyhow::Result<Vec<motif::dataset::selection::Selected>> {
    let styles: Vec<String> = recognizer
        .styles
        .values()
        .flatten()
        .map(|m| m.name.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    Ok(motif::dataset::selection::select(
        &[data.to_path_buf()],
        &recognizer.info.action_map,
        Some(&styles),
        schemes,
    )?)
}
