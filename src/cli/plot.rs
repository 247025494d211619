//! `motif plot` (the online stage's likelihoods and segments over one file, as SVG) and the
//! report of `motif eval classify --report DIR`.

use std::path::{Path, PathBuf};

use clap::Args;

use super::model_input::load;
use super::report::{document, write_report};
use super::{ConfigArgs, Reported};
use motif::clip::Clip;
use motif::dataset::selection::Selected;
use motif::recognizer::Recognizer;
use motif::report::{classify, trace};
use motif::skeleton::canonical::CanonicalMaps;

/// Arguments of `motif plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// A BVH file, plain or gzipped, at any rate.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The model file (with a background model).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// The SVG to write.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    out: PathBuf,
    /// Take the likelihoods every N model frames.
    #[arg(long, value_name = "N", default_value_t = 4)]
    every: u64,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// The plot of one clip, with its label (when its name has one the model knows) as the truth.
fn clip_plot(
    recognizer: &Recognizer,
    maps: &CanonicalMaps,
    path: &Path,
    label: Option<(String, Option<String>)>,
    every: u64,
) -> anyhow::Result<String> {
    let clip = Clip::read(path).map_err(|e| Reported(e.to_string()))?;
    let t = trace::trace(recognizer, &clip, maps, every)
        .map_err(|e| Reported(format!("{}: {e}", path.display())))?;
    let truth: Vec<_> = label
        .iter()
        .map(|(action, style)| classify::label_row(action, style.as_deref(), t.length))
        .collect();
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    Ok(t.plot(&name, &truth)?)
}

/// `motif plot`.
pub fn run(args: &PlotArgs) -> anyhow::Result<()> {
    if args.out.extension().and_then(|e| e.to_str()) != Some("svg") {
        return Err(Reported(format!(
            "-o {}: plots are SVG files (.svg)",
            args.out.display()
        ))
        .into());
    }
    let recognizer = load(&args.model)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let label = schemes.label(&args.file).and_then(|l| {
        let class = recognizer
            .info
            .action_map
            .get(l.action.as_deref()?)?
            .clone();
        Some((class, l.style))
    });
    let svg = clip_plot(&recognizer, &maps, &args.file, label, args.every)?;
    std::fs::write(&args.out, svg).map_err(|e| Reported(format!("{}: {e}", args.out.display())))?;
    eprintln!("motif: wrote {}", args.out.display());
    Ok(())
}

/// Clips shown with their likelihoods in a classification report.
const TRACED_CLIPS: usize = 4;

/// Writes the report of `motif eval classify` into `dir`: each classifier's section, then the
/// likelihoods over the first clip of each (action, style) cell, up to [`TRACED_CLIPS`].
pub(super) fn classify_report(
    dir: &Path,
    recognizer: &Recognizer,
    maps: &CanonicalMaps,
    clips: &[Selected],
    reports: &[motif::eval::Report],
) -> anyhow::Result<()> {
    let mut doc = document("motif: classification");
    for r in reports {
        classify::add(&mut doc, r)?;
    }
    doc.section("Likelihoods over time").text(
        "The online stage run over whole clips: each class's normalised likelihood, the \
         segments it found, and the clip's label.",
    );
    let mut seen = std::collections::BTreeSet::new();
    let shown = clips
        .iter()
        .filter(|c| seen.insert((c.action.clone(), c.style.clone())))
        .take(TRACED_CLIPS);
    for (i, c) in shown.enumerate() {
        let label = Some((c.action.clone(), Some(c.style.clone())));
        match clip_plot(recognizer, maps, &c.path, label, 4) {
            Ok(svg) => {
                let name = c
                    .path
                    .file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
                doc.figure(&format!("likelihoods-{}.svg", i + 1), svg, &name);
            }
            Err(e) => {
                doc.text(&format!("{}: no likelihoods: {e}", c.path.display()));
            }
        }
    }
    write_report(&doc, dir)
}
