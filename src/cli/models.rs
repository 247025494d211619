//! `motif train`, `motif classify` and `motif model show|export`.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use super::choices::MethodArg;
use super::model_input::load;
use super::{ConfigArgs, Reported};
use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::recognizer::file::load_document;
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
    /// The classifier (the model must carry it: `motif model show` lists them). The default,
    /// `hmm-joint`, names the action by the best of its own model and its style models.
    #[arg(long, value_enum, default_value = "hmm-joint")]
    method: MethodArg,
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
                    .classify_with(args.method.into(), &clip, &maps)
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
            Ok(c) => match &c.style_refused {
                Some(why) => println!(
                    "{shown}: {} ({:.0}%), no style: {why}{}",
                    c.action,
                    100.0 * c.confidence,
                    familiarity_note(&c)
                ),
                None => println!(
                    "{shown}: {} ({:.0}%), style {} ({:.0}%){}",
                    c.action,
                    100.0 * c.confidence,
                    c.style.as_deref().unwrap_or("-"),
                    100.0 * c.style_confidence.unwrap_or(0.0),
                    familiarity_note(&c)
                ),
            },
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
            show(&load(model)?);
            Ok(())
        }
        ModelCommand::Export { model, .. } => {
            let doc =
                load_document(model).map_err(|e| Reported(format!("{}: {e}", model.display())))?;
            Recognizer::from_document(doc.clone())
                .map_err(|e| Reported(format!("{}: {e}", model.display())))?;
            println!("{}", serde_json::to_string_pretty(&doc)?);
            Ok(())
        }
    }
}

/// `motif model show`: what the model is, how it was trained, and the parts it has.
fn show(r: &Recognizer) {
    println!(
        "model:      {} (trained {})",
        r.info.name, r.info.trained_at
    );
    if !r.info.description.is_empty() {
        println!("about:      {}", r.info.description);
    }
    let actions: Vec<&str> = r.actions.iter().map(|m| m.name.as_str()).collect();
    println!("actions:    {}", actions.join(", "));
    for (action, models) in r.style_classes() {
        let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
        println!("styles:     {action}: {}", names.join(", "));
    }
    if let Some(part) = &r.style_part {
        println!(
            "style part: {} features over {} columns (the styles above are named on them)",
            part.preprocess.features.kind.name(),
            part.columns.len()
        );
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
            "no training scores (a model file older than format 4): familiarity is null".to_string()
        } else {
            format!(
                "the scores of {scored} training clips under their action models, and under their style models"
            )
        }
    );
    show_parts(r);
}

/// The optional parts of a model: style differences, transfer networks, kNN, forest.
fn show_parts(r: &Recognizer) {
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
}
