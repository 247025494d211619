//! `motif eval classify`, `motif eval segment` and `motif eval restyle`.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::choices::MethodArg;
use super::model_input::{load, model_clips};
use super::report::{document, write_report};
use super::{ConfigArgs, Reported, SegmenterArgs};
use motif::eval;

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
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "train",
        conflicts_with = "train"
    )]
    model: Option<PathBuf>,
    /// A folder holding the model's held-out action and distractor clips (scanned recursively).
    #[arg(long, value_name = "DIR", required_unless_present = "train")]
    data: Option<PathBuf>,
    /// Or cross-validate a training config: each fold's HMMs and background segment its clips.
    #[command(flatten)]
    cv: CrossValArgs,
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
    #[arg(long, conflicts_with = "unseen")]
    training: bool,
    /// DIR is a source the model never saw (another rig, another lab): use every clip of the
    /// model's actions in it, in any style, and every distractor clip. Refused if DIR holds a
    /// clip the model trained on.
    #[arg(long)]
    unseen: bool,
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

/// `motif eval segment --train CONFIG`: cross-validated segmentation.
fn cross_validate_segmentation(
    args: &EvalSegmentArgs,
    config: &std::path::Path,
) -> anyhow::Result<()> {
    let config = motif::train::TrainConfig::read(config)?;
    if args.method != SegmentMethod::Online {
        return Err(Reported(
            "eval segment --train cross-validates the online segmenter only".into(),
        )
        .into());
    }
    let (maps, schemes) = (args.extra.maps()?, args.extra.schemes()?);
    let started = std::time::Instant::now();
    let progress = |fold: &str| {
        eprintln!(
            "[{:>6.1} s] training and segmenting: {fold} held out",
            started.elapsed().as_secs_f64()
        )
    };
    let cv = eval::segmentation::crossval::cross_validate(
        &config,
        &maps,
        &schemes,
        args.cv.scheme(),
        args.segmenter.config()?,
        args.seed,
        &progress,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&cv)?);
    } else {
        print!("{}", cv.to_text());
    }
    Ok(())
}

fn eval_segment(args: &EvalSegmentArgs) -> anyhow::Result<()> {
    let (model, data) = match (&args.model, &args.data, &args.cv.train) {
        (Some(model), Some(data), _) => (model, data),
        (_, _, Some(config)) => return cross_validate_segmentation(args, config),
        _ => {
            return Err(
                Reported("eval segment needs --model and --data, or --train".into()).into(),
            );
        }
    };
    let recognizer = load(model)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let name = motif::dataset::selection::Selected::name;
    let mut actions = model_clips(&recognizer, data, &schemes, args.unseen)?;
    let info = &recognizer.info;
    if args.unseen {
        if let Some(seen) = actions
            .iter()
            .find(|c| info.training_files.contains(&name(c)))
        {
            return Err(Reported(format!(
                "{}: --unseen, but the model trained on {}",
                data.display(),
                seen.display()
            ))
            .into());
        }
    } else if args.training {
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
    let mut distractors = motif::dataset::selection::select(
        std::slice::from_ref(data),
        &distractor_map,
        None,
        &schemes,
        &recognizer.info.cuts,
    )?;
    // Distractor clips the background saw are the ones not held out.
    if !args.unseen {
        distractors.retain(|c| info.validation_distractors.contains(&name(c)) != args.training);
    }
    if actions.is_empty() {
        return Err(Reported(format!(
            "{}: none of the model's {} clips are here",
            data.display(),
            if args.unseen {
                "action"
            } else if args.training {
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
    if args.method.metric().is_some()
        && recognizer
            .part_for(motif::recognizer::Method::KnnAbs)
            .knn
            .is_none()
    {
        return Err(Reported(format!(
            "{}: the model has no nearest-neighbour references",
            model.display()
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
        let mut doc = document("motif: segmentation");
        motif::report::segment::add(&mut doc, &report)?;
        write_report(&doc, dir)?;
    }
    Ok(())
}

/// Arguments of `motif eval classify`.
#[derive(Args)]
pub struct EvalArgs {
    /// The model file.
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "train",
        conflicts_with = "train"
    )]
    model: Option<PathBuf>,
    /// A folder of labelled clips (scanned recursively).
    #[arg(long, value_name = "DIR", required_unless_present = "train")]
    data: Option<PathBuf>,
    /// Or cross-validate a training config: each fold's models classify its clips.
    #[command(flatten)]
    cv: CrossValArgs,
    /// Only the clips the model held out for validation.
    #[arg(long)]
    validation: bool,
    /// Leave out the clips the model was trained on.
    #[arg(long)]
    exclude_training: bool,
    /// Also the clips in styles the model has no model of (Xia's `angry`): their action is
    /// judged, not their style
    #[arg(long)]
    any_style: bool,
    /// The full report as JSON.
    #[arg(long)]
    json: bool,
    /// The classifiers to evaluate, comma-separated (default: hmm-joint); each gets its table,
    /// then a comparison.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "hmm-joint")]
    method: Vec<MethodArg>,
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

/// Cross-validation instead of a model (`eval classify` and `eval segment`).
#[derive(Args)]
pub struct CrossValArgs {
    /// Cross-validate this training config instead of evaluating a model: train on all but one
    /// fold, evaluate on that fold, for every fold (by take unless --leave-out says otherwise).
    #[arg(long, value_name = "CONFIG")]
    train: Option<PathBuf>,
    /// With --train: the number of folds by take (stratified per action and style).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(2..=50))]
    folds: u32,
    /// With --train: leave out each source (data folder of the config) or each performer
    /// (as the label scheme names them: HDM05's actors) instead of folds by take.
    #[arg(long, value_enum, requires = "train")]
    leave_out: Option<LeaveOut>,
}

impl CrossValArgs {
    /// The cross-validation scheme `--leave-out` and `--folds` ask for.
    fn scheme(&self) -> eval::crossval::Scheme {
        match self.leave_out {
            None => eval::crossval::Scheme::Folds(self.folds as usize),
            Some(LeaveOut::Source) => eval::crossval::Scheme::Sources,
            Some(LeaveOut::Performer) => eval::crossval::Scheme::Performers,
        }
    }
}

/// What `--leave-out` holds out.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LeaveOut {
    /// Each data folder of the config in turn.
    Source,
    /// Each performer in turn.
    Performer,
}

/// `motif eval classify --train CONFIG`: cross-validation.
fn cross_validate(args: &EvalArgs, config: &std::path::Path) -> anyhow::Result<()> {
    let config = motif::train::TrainConfig::read(config)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let scheme = args.cv.scheme();
    let methods: Vec<motif::recognizer::Method> = args.method.iter().map(|&m| m.into()).collect();
    let started = std::time::Instant::now();
    let progress = |fold: &str| {
        eprintln!(
            "[{:>6.1} s] training and classifying: {fold} held out",
            started.elapsed().as_secs_f64()
        )
    };
    let cv = eval::crossval::cross_validate(&config, &maps, &schemes, scheme, &methods, &progress)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&cv)?);
    } else {
        print!("{}", cv.to_text());
    }
    Ok(())
}

/// Evaluates a model on a folder.
pub fn eval(command: &EvalCommand) -> anyhow::Result<()> {
    let args = match command {
        EvalCommand::Classify(args) => args,
        EvalCommand::Segment(args) => return eval_segment(args),
        EvalCommand::Restyle(args) => return super::restyle::eval_restyle(args),
    };
    let (Some(model), Some(data)) = (&args.model, &args.data) else {
        return match args.cv.train.as_deref() {
            Some(config) => cross_validate(args, config),
            None => {
                Err(Reported("eval classify needs --model and --data, or --train".into()).into())
            }
        };
    };
    let recognizer = load(model)?;
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let mut clips = model_clips(&recognizer, data, &schemes, args.any_style)?;
    let name = motif::dataset::selection::Selected::name;
    if args.validation {
        clips.retain(|c| recognizer.info.validation_files.contains(&name(c)));
    }
    if args.exclude_training {
        clips.retain(|c| !recognizer.info.training_files.contains(&name(c)));
    }
    if clips.is_empty() {
        return Err(Reported(format!(
            "{}: no labelled clips of the model's classes to evaluate",
            data.display()
        ))
        .into());
    }
    let mut reports = Vec::new();
    for method in args
        .method
        .iter()
        .map(|&m| motif::recognizer::Method::from(m))
    {
        if !recognizer.methods().contains(&method) {
            return Err(Reported(format!(
                "{}: the model has no {} classifier (it has: {})",
                model.display(),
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
