//! What the model commands read first: a model file (with a clear error), and the labelled
//! clips of a folder that are of the model's classes.

use std::collections::BTreeSet;

use super::Reported;
use motif::recognizer::Recognizer;

/// The model file at `path`, or an error that names it.
pub(super) fn load(path: &std::path::Path) -> anyhow::Result<Recognizer> {
    Recognizer::load(path).map_err(|e| Reported(format!("{}: {e}", path.display())).into())
}

/// The labelled clips under `data` of the model's action classes and styles, and those with
/// no style label. With `any_style`, also those in styles the model has no model of (Xia's
/// `angry`), kept for their action with the style
/// [`NO_STYLE`](motif::dataset::selection::NO_STYLE), which no style figure counts.
pub(super) fn model_clips(
    recognizer: &Recognizer,
    data: &std::path::Path,
    schemes: &motif::dataset::labels::LabelSchemes,
    any_style: bool,
) -> anyhow::Result<Vec<motif::dataset::selection::Selected>> {
    let styles: Vec<String> = recognizer
        .style_classes()
        .values()
        .flatten()
        .map(|m| m.name.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut clips = motif::dataset::selection::select(
        &[data.to_path_buf()],
        &recognizer.info.action_map,
        (!any_style).then_some(styles.as_slice()),
        schemes,
        &recognizer.info.cuts,
    )?;
    for clip in &mut clips {
        if !styles.contains(&clip.style) {
            clip.style = motif::dataset::selection::NO_STYLE.to_string();
        }
    }
    Ok(clips)
}
