//! `motif train`, `motif classify`, `motif eval classify` and `motif model show|export`.

use std::collections::BTreeSet;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use super::{ConfigArgs, Reported, SegmenterArgs};
use motif::clip::Clip;
use motif::eval;
use motif::recognizer::file::read_document;
use motif::recognizer::{Method, Recognizer};
use motif::train::{self, TrainConfig};

/// Arguments of `motif train`.
#[derive(Args)]
pub struct TrainArgs {
    /// The training config (see config/train/).
    #[arg(long, value_name = "FILE")]
    config: PathBuf,
    /// Where to write the model file.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    extra: ConfigArgs,
}

pub(super) fn load(path: &std::path::Path) -> anyhow::Result<Recognizer> {
    Recognizer::load(path).map_err(|e| Reported(format!("{}: {e}", path.display())).into())
}

/// Trains and writes a model; prints a summary table.
pub fn train(args: &TrainArgs) -> anyhow::Result<()> {
    let config = TrainConfig::read(&args.config)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(0)
    };
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} models ({elapsed})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("training {}", config.name));
    let started = std::time::Instant::now();
    let (recognizer, summaries) = train::train(&config, &maps, &schemes, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    let mut file = std::fs::File::create(&args.output)
        .with_context(|| format!("creating {}", args.output.display()))?;
    recognizer.write_to(&mut file)?;
    println!(
        "{:<24} {:>9} {:>8} {:>10} {:>14}",
        "model", "sequences", "frames", "iterations", "loglik/frame"
    );
    for s in &summaries {
        println!(
            "{:<24} {:>9} {:>8} {:>10} {:>14.3}",
            s.name, s.sequences, s.frames, s.iterations, s.log_likelihood_per_frame
        );
    }
    println!(
        "{} models from {} clips ({} held out) in {:.1} s → {} ({} bytes)",
        summaries.len(),
        recognizer.info.training_files.len(),
        recognizer.info.validation_files.len(),
        started.elapsed().as_secs_f64(),
        args.output.display(),
        std::fs::metadata(&args.output)
            .map(|m| m.len())
            .unwrap_or(0)
    );
    Ok(())
}

/// Arguments of `motif classify`.
#[derive(Args)]
pub struct ClassifyArgs {
    /// The model file.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// BVH files, plain or gzipped, at any rate.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// One JSON object per file.
    #[arg(long)]
    json: bool,
    /// The classifier (the model must carry it: `motif model show` lists them).
    #[arg(long, value_enum, default_value = "hmm")]
    method: Method,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// Classifies clips; returns whether every file could be classified.
pub fn classify(args: &ClassifyArgs) -> anyhow::Result<bool> {
    let recognizer = load(&args.model)?;
    let maps = args.extra.maps()?;
    let mut all_ok = true;
    for path in &args.files {
        let shown = path.display().to_string();
        let result = Clip::read(path)
            .map_err(|e| e.to_string())
            .and_then(|clip| {
                recognizer
                    .classify_with(args.method, &clip, &maps)
                    .map_err(|e| format!("{shown}: {e}"))
            });
        match result {
            Err(message) => {
                eprintln!("{message}");
                all_ok = false;
            }
            Ok(c) if args.json => {
                let mut value = serde_json::to_value(&c)?;
                value
                    .as_object_mut()
                    .map(|o| o.insert("file".into(), shown.clone().into()));
                println!("{}", serde_json::to_string(&value)?);
            }
            Ok(c) => println!(
                "{shown}: {} ({:.0}%), style {} ({:.0}%){}",
                c.action,
                100.0 * c.confidence,
                c.style.as_deref().unwrap_or("-"),
                100.0 * c.style_confidence.unwrap_or(0.0),
                familiarity_note(&c)
            ),
        }
    }
    Ok(all_ok)
}

/// `, familiarity 42% / 0% (style unlike its training clips)` for a model that has training
/// scores; empty otherwise.
fn familiarity_note(c: &motif::recognizer::Classification) -> String {
    let (Some(action), style) = (c.familiarity, c.style_familiarity) else {
        return String::new();
    };
    let unlike = |f: Option<f64>| f.is_some_and(|f| f < motif::recognizer::UNFAMILIAR);
    let warning = match (unlike(Some(action)), unlike(style)) {
        (true, true) => " (action and style unlike their training clips)",
        (true, false) => " (action unlike its training clips)",
        (false, true) => " (style unlike its training clips)",
        (false, false) => "",
    };
    let style = style.map_or("-".into(), |f| format!("{:.0}%", 100.0 * f));
    format!(", familiarity {:.0}% / {style}{warning}", 100.0 * action)
}

/// `motif eval …`.
#[derive(Subcommand)]
pub enum EvalCommand {
    /// Classify every labelled clip in a folder and print the thesis's Table 7.5 layout.
    Classify(EvalArgs),
    /// Segment padded streams of the model's held-out clips and print the Table 7.3 layout.
    Segment(EvalSegmentArgs),
    /// Restyle the model's held-out takes with its style differences; Tables 7.7–7.8.
    Restyle(super::restyle::EvalRestyleArgs),
}

/// Arguments of `motif eval segment`.
#[derive(Args)]
pub struct EvalSegmentArgs {
    /// The model file (with a background model and held-out clips).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// A folder holding the model's held-out action and distractor clips (scanned recursively).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Seed of the padding draw.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The full report as JSON.
    #[arg(long)]
    json: bool,
    /// Also write a report into DIR: index.html and report.md with the table and a few test
    /// streams drawn (likelihoods over time, segments found against the true pieces).
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Use the clips the model was trained on instead of its held-out ones: for choosing
    /// settings without looking at the validation clips.
    #[arg(long)]
    training: bool,
    /// `online` (the HMM segmenter) or the thesis's nearest-neighbour search over the whole
    /// stream (`knn-abs`, `knn-euclid`, or `dtw`: subsequence DTW), offline.
    #[arg(long, value_enum, default_value = "online")]
    method: SegmentMethod,
    #[command(flatten)]
    segmenter: SegmenterArgs,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// How `motif eval segment` and `motif segment` find segments.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SegmentMethod {
    /// The online HMM segmenter.
    Online,
    /// The thesis's exhaustive window search with the HMMs (`motif segment` only).
    Exhaustive,
    /// Nearest neighbour, absolute difference.
    KnnAbs,
    /// Nearest neighbour, pseudo-Euclidean.
    KnnEuclid,
    /// Nearest neighbour by subsequence DTW.
    Dtw,
}

impl SegmentMethod {
    /// The nearest-neighbour metric, for those methods.
    pub fn metric(self) -> Option<motif::model::knn::Metric> {
        use motif::model::knn::Metric;
        match self {
            SegmentMethod::KnnAbs => Some(Metric::Abs),
            SegmentMethod::KnnEuclid => Some(Metric::Euclid),
            SegmentMethod::Dtw => Some(Metric::Dtw),
            _ => None,
        }
    }
}

fn eval_segment(args: &EvalSegmentArgs) -> anyhow::Result<()> {
    let recognizer = load(&args.model)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let name = |c: &train::Selected| {
        c.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let mut actions = model_clips(&recognizer, &args.data, &schemes)?;
    let info = &recognizer.info;
    if args.training {
        actions.retain(|c| info.training_files.contains(&name(c)));
    } else {
        actions.retain(|c| info.validation_files.contains(&name(c)));
    }
    let distractor_map = recognizer
        .info
        .distractors
        .iter()
        .map(|d| (d.clone(), "background".to_string()))
        .collect();
    let mut distractors = train::select(
        std::slice::from_ref(&args.data),
        &distractor_map,
        None,
        &schemes,
    )?;
    // Distractor clips the background saw are the ones not held out.
    distractors.retain(|c| info.validation_distractors.contains(&name(c)) != args.training);
    if actions.is_empty() {
        return Err(Reported(format!(
            "{}: none of the model's {} clips are here",
            args.data.display(),
            if args.training {
                "training"
            } else {
                "held-out"
            }
        ))
        .into());
    }
    let config = args.segmenter.config()?;
    if args.method == SegmentMethod::Exhaustive {
        return Err(Reported(
            "eval segment: --method exhaustive is too slow for the whole evaluation; run it per file with motif segment".into(),
        )
        .into());
    }
    if args.method.metric().is_some() && recognizer.knn.is_none() {
        return Err(Reported(format!(
            "{}: the model has no nearest-neighbour references",
            args.model.display()
        ))
        .into());
    }
    let report = eval::segmentation::evaluate(
        &recognizer,
        &actions,
        &distractors,
        &maps,
        config,
        args.seed,
        args.method.metric(),
    );
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.to_text());
    }
    if let Some(dir) = &args.report {
        let mut doc = super::plot::document("motif: segmentation");
        motif::report::segment::add(&mut doc, &report)?;
        super::plot::write_report(&doc, dir)?;
    }
    Ok(())
}

/// The labelled clips under `data` of the model's action classes and styles.
pub(super) fn model_clips(
    recognizer: &Recognizer,
    data: &std::path::Path,
    schemes: &motif::dataset::labels::LabelSchemes,
) -> anyhow::Result<Vec<train::Selected>> {
    let styles: Vec<String> = recognizer
        .styles
        .values()
        .flatten()
        .map(|m| m.name.clone())
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    Ok(train::select(
        &[data.to_path_buf()],
        &recognizer.info.action_map,
        Some(&styles),
        schemes,
    )?)
}

/// Arguments of `motif eval classify`.
#[derive(Args)]
pub struct EvalArgs {
    /// The model file.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// A folder of labelled clips (scanned recursively).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Only the clips the model held out for validation.
    #[arg(long)]
    validation: bool,
    /// Leave out the clips the model was trained on.
    #[arg(long)]
    exclude_training: bool,
    /// The full report as JSON.
    #[arg(long)]
    json: bool,
    /// The classifiers to evaluate, comma-separated (default: hmm); each gets its table, then
    /// a comparison.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "hmm")]
    method: Vec<Method>,
    /// For the nearest-neighbour methods: the thesis's greedy extension (the nearest
    /// test-reference pair of all decided first, both set aside, and again).
    #[arg(long)]
    greedy: bool,
    /// Also write a report into DIR: index.html and report.md with the tables, SVG confusion
    /// matrices, accuracy bars and likelihood curves.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    #[command(flatten)]
    extra: ConfigArgs,
}

/// Evaluates a model on a folder.
pub fn eval(command: &EvalCommand) -> anyhow::Result<()> {
    let args = match command {
        EvalCommand::Classify(args) => args,
        EvalCommand::Segment(args) => return eval_segment(args),
        EvalCommand::Restyle(args) => return super::restyle::eval_restyle(args),
    };
    let recognizer = load(&args.model)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let mut clips = model_clips(&recognizer, &args.data, &schemes)?;
    let name = |c: &train::Selected| {
        c.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    if args.validation {
        clips.retain(|c| recognizer.info.validation_files.contains(&name(c)));
    }
    if args.exclude_training {
        clips.retain(|c| !recognizer.info.training_files.contains(&name(c)));
    }
    if clips.is_empty() {
        return Err(Reported(format!(
            "{}: no labelled clips of the model's classes to evaluate",
            args.data.display()
        ))
        .into());
    }
    let mut reports = Vec::new();
    for &method in &args.method {
        if !recognizer.methods().contains(&method) {
            return Err(Reported(format!(
                "{}: the model has no {} classifier (it has: {})",
                args.model.display(),
                method.name(),
                recognizer
                    .methods()
                    .iter()
                    .map(|m| m.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
            .into());
        }
        let report = match method.metric() {
            Some(metric) if args.greedy => {
                eval::evaluate_greedy(&recognizer, &clips, &maps, metric, method)
            }
            _ => eval::evaluate(&recognizer, &clips, &maps, method),
        };
        if !args.json {
            if args.method.len() > 1 {
                println!("== {}", method.name());
            }
            print!("{}", report.to_text());
        }
        reports.push(report);
    }
    if let Some(dir) = &args.report {
        super::plot::classify_report(dir, &recognizer, &maps, &clips, &reports)?;
    }
    if args.json {
        if reports.len() == 1 {
            println!("{}", serde_json::to_string_pretty(&reports[0])?);
        } else {
            println!("{}", serde_json::to_string_pretty(&reports)?);
        }
    } else if reports.len() > 1 {
        println!(
            "\n{:<11} {:>8} {:>8} {:>12}",
            "method", "action", "style", "ms per clip"
        );
        for r in &reports {
            println!(
                "{:<11} {:>7.2}% {:>7.2}% {:>12.2}",
                r.method.name(),
                100.0 * r.action_accuracy,
                100.0 * r.style_accuracy,
                1e3 * r.seconds_per_clip
            );
        }
    }
    Ok(())
}

/// `motif model …`.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// Classes, states, features, training data and date of a model file.
    Show {
        /// The model file.
        model: PathBuf,
    },
    /// Every HMM's parameters as JSON (the schema in the recognizer::params docs).
    Export {
        /// The model file.
        model: PathBuf,
        /// JSON (the only format).
        #[arg(long, required = true)]
        json: bool,
    },
}

/// Shows or exports a model.
pub fn model(command: &ModelCommand) -> anyhow::Result<()> {
    match command {
        ModelCommand::Show { model } => {
            let r = load(model)?;
            println!(
                "model:      {} (trained {})",
                r.info.name, r.info.trained_at
            );
            if !r.info.description.is_empty() {
                println!("about:      {}", r.info.description);
            }
            let actions: Vec<&str> = r.actions.iter().map(|m| m.name.as_str()).collect();
            println!("actions:    {}", actions.join(", "));
            for (action, models) in &r.styles {
                let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
                println!("styles:     {action}: {}", names.join(", "));
            }
            let states = r.actions.first().map_or(0, |m| m.hmm.states());
            println!("states:     {states}");
            for (k, v) in &r.info.settings {
                println!("  {k}: {v}");
            }
            let p = &r.preprocess;
            println!(
                "preprocess: {} fps, filter {} ({}), features {:?} over {:?}, hips in {:?} frame",
                p.fps,
                p.filter,
                if p.zero_phase {
                    "zero phase offline"
                } else {
                    "causal"
                },
                p.features.kind,
                p.features.joints,
                p.features.heading
            );
            println!("columns:    {} ({})", r.columns.len(), r.columns.join(", "));
            println!(
                "data:       {} training clips, {} held out",
                r.info.training_files.len(),
                r.info.validation_files.len()
            );
            let methods: Vec<&str> = r.methods().iter().map(|m| m.name()).collect();
            println!("methods:    {}", methods.join(", "));
            let scored: usize = r.actions.iter().map(|m| m.familiar.len()).sum();
            println!(
                "familiar:   {}",
                if scored == 0 {
                    "no training scores (a model file older than format 4): familiarity is null"
                        .to_string()
                } else {
                    format!(
                        "the scores of {scored} training clips under their action models, and under their style models"
                    )
                }
            );
            if !r.restyle.is_empty() {
                let pairs: Vec<String> = r
                    .restyle
                    .iter()
                    .map(|d| format!("{} {}→{}", d.action, d.from, d.to))
                    .collect();
                println!("restyle:    {}", pairs.join(", "));
            }
            if let Some(f) = &r.restyle_forest {
                let cells: Vec<String> = f
                    .forest
                    .styles
                    .iter()
                    .flat_map(|(a, nets)| nets.iter().map(move |n| format!("{a} {}", n.name)))
                    .collect();
                println!(
                    "transfer:   {} networks over {} joints ({})",
                    cells.len(),
                    f.joints.len(),
                    cells.join(", ")
                );
            }
            if let Some(k) = &r.knn {
                println!(
                    "knn:        {} references over {} columns",
                    k.references.len(),
                    k.dim()
                );
            }
            if let Some(f) = &r.forest {
                let nets: Vec<_> = f
                    .actions
                    .iter()
                    .chain(f.styles.values().flatten())
                    .collect();
                let epochs: Vec<usize> = nets.iter().map(|n| n.epochs).collect();
                println!(
                    "forest:     {} networks of {} parameters, {}–{} epochs",
                    nets.len(),
                    nets.first().map_or(0, |n| n.mlp.parameters()),
                    epochs.iter().min().unwrap_or(&0),
                    epochs.iter().max().unwrap_or(&0)
                );
            }
            Ok(())
        }
        ModelCommand::Export { model, .. } => {
            let bytes = std::fs::read(model).with_context(|| model.display().to_string())?;
            let doc =
                read_document(&bytes).map_err(|e| Reported(format!("{}: {e}", model.display())))?;
            Recognizer::from_document(doc.clone())
                .map_err(|e| Reported(format!("{}: {e}", model.display())))?;
            println!("{}", serde_json::to_string_pretty(&doc)?);
            Ok(())
        }
    }
}
