//! `motif restyle`: turn a take of one style into another, offline (METHOD.md §4); and
//! `motif eval restyle`, which scores the model's style differences on its held-out takes.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};

use super::choices::SpaceArg;
use super::model_input::{load, model_clips};
use super::report::{document, write_report};
use super::{ConfigArgs, Reported};
use motif::clip::Clip;
use motif::codec::bvh::WriteOptions;
use motif::eval;
use motif::frame::Motion;
use motif::recognizer::Recognizer;
use motif::restyle::additive;
use motif::skeleton::canonical::CanonicalMaps;

/// How the style is changed.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RestyleMethod {
    /// The additive model: `Y + w·Γ(from, to)` from the model file.
    Model,
    /// Interpolation with a take of the target style (`--target`), eq. 6.10.
    Interp,
    /// ANN transfer: the target style's next-frame network fed the take (§6.2).
    Forest,
}

/// Arguments of `motif restyle`.
#[derive(Args)]
pub struct RestyleArgs {
    /// The model file (with style differences: a training config with `[restyle]`).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// The take to restyle (BVH, plain or gzipped, on the model's skeleton).
    #[arg(value_name = "IN")]
    input: PathBuf,
    /// Its style.
    #[arg(long, value_name = "STYLE")]
    from: String,
    /// The style wanted.
    #[arg(long, value_name = "STYLE")]
    to: String,
    /// How far: 0 leaves the take, 1 is the full difference (any value; beyond 1 exaggerates).
    #[arg(long, default_value_t = 1.0)]
    weight: f64,
    /// Another style difference to add, `FROM:TO` or `FROM:TO:WEIGHT` (repeatable; model
    /// method): styles combine, e.g. `--from old --to young --add masculine:feminine:0.5`.
    #[arg(long, value_name = "FROM:TO[:W]")]
    add: Vec<String>,
    /// The action, if not the one the model's HMMs recognise in the take.
    #[arg(long)]
    action: Option<String>,
    /// How.
    #[arg(long, value_enum, default_value = "model")]
    method: RestyleMethod,
    /// Where Γ is added (model method).
    #[arg(long, value_enum, default_value = "euler")]
    space: SpaceArg,
    /// Also step at the target style's cadence (model method): each gait cycle is stretched
    /// by the styles' cycle-duration ratio, so the output is longer or shorter than the input.
    #[arg(long)]
    retime: bool,
    /// A take of the target style (interp method).
    #[arg(long, value_name = "FILE")]
    target: Option<PathBuf>,
    /// Per-joint manual offsets added to every frame: a TOML table `JointName = [deg, …]`,
    /// one value per rotation channel in the joint's channel order.
    #[arg(long, value_name = "FILE")]
    offsets: Option<PathBuf>,
    /// The output BVH.
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    #[command(flatten)]
    extra: ConfigArgs,
}

fn apply_offsets(clip: &Clip, motion: Motion, path: &std::path::Path) -> anyhow::Result<Motion> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let table: BTreeMap<String, Vec<f64>> =
        toml::from_str(&text).map_err(|e| Reported(format!("{}: {e}", path.display())))?;
    let mut values = motion.values().to_vec();
    let width = motion.channels();
    for (joint, offsets) in &table {
        let index = clip.skeleton.find(joint).ok_or_else(|| {
            Reported(format!(
                "{}: the skeleton has no joint {joint:?}",
                path.display()
            ))
        })?;
        let channels = clip.skeleton.joints()[index].rotation_channels();
        if offsets.len() != channels.len() || offsets.iter().any(|v| !v.is_finite()) {
            return Err(Reported(format!(
                "{}: {joint} has {} rotation channels; give that many finite degrees",
                path.display(),
                channels.len()
            ))
            .into());
        }
        for t in 0..motion.len() {
            for ((_, c), v) in channels.iter().zip(offsets) {
                values[t * width + c] += v;
            }
        }
    }
    Ok(Motion::new(motion.frame_time(), width, values)?)
}

/// Restyles one file.
pub fn run(args: &RestyleArgs) -> anyhow::Result<()> {
    let recognizer = Recognizer::load(&args.model)
        .map_err(|e| Reported(format!("{}: {e}", args.model.display())))?;
    let maps = args.extra.maps()?;
    let clip = Clip::read(&args.input).map_err(|e| Reported(e.to_string()))?;
    if !args.weight.is_finite() {
        return Err(Reported("--weight must be a finite number".into()).into());
    }
    let restyled = match args.method {
        RestyleMethod::Model => by_model(args, &recognizer, &clip, &maps)?,
        RestyleMethod::Forest => by_forest(args, &recognizer, &clip, &maps)?,
        RestyleMethod::Interp => by_interp(args, &clip)?,
    };
    let restyled = match &args.offsets {
        Some(path) => apply_offsets(&clip, restyled, path)?,
        None => restyled,
    };
    let out = Clip {
        skeleton: clip.skeleton.clone(),
        motion: restyled,
        source: None,
        warnings: Vec::new(),
    };
    let file = std::fs::File::create(&args.output)
        .with_context(|| format!("creating {}", args.output.display()))?;
    out.write(std::io::BufWriter::new(file), &WriteOptions::default())
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!(
        "motif: {} ({} → {}, weight {}) → {} ({} frames)",
        args.input.display(),
        args.from,
        args.to,
        args.weight,
        args.output.display(),
        out.motion.len()
    );
    Ok(())
}

/// `--method model`: the model's style differences Γ, the pair asked for and each `--add`.
fn by_model(
    args: &RestyleArgs,
    recognizer: &Recognizer,
    clip: &Clip,
    maps: &CanonicalMaps,
) -> anyhow::Result<Motion> {
    let action = match &args.action {
        Some(a) => a.clone(),
        None => recognizer.classify(clip, maps)?.action,
    };
    let mut steps = vec![(args.from.clone(), args.to.clone(), args.weight)];
    for extra in &args.add {
        let parts: Vec<&str> = extra.split(':').collect();
        if parts.len() < 2 || parts.len() > 3 {
            return Err(Reported(format!("--add {extra}: give FROM:TO or FROM:TO:WEIGHT")).into());
        }
        let weight = match parts.get(2).map(|w| w.parse::<f64>()) {
            None => 1.0,
            Some(Ok(w)) if w.is_finite() => w,
            Some(_) => {
                return Err(Reported(format!("--add {extra}: the weight is not a number")).into());
            }
        };
        steps.push((parts[0].to_string(), parts[1].to_string(), weight));
    }
    let map = maps
        .resolve_with(&clip.skeleton, Some(&clip.motion))
        .map_err(|e| Reported(format!("{}: {e}", args.input.display())))?;
    let mut motion = clip.motion.clone();
    for (step, (from, to, weight)) in steps.iter().enumerate() {
        let delta = recognizer
            .restyle
            .iter()
            .find(|d| d.action == action && &d.from == from && &d.to == to)
            .ok_or_else(|| {
                let have: Vec<String> = recognizer
                    .restyle
                    .iter()
                    .filter(|d| d.action == action)
                    .map(|d| format!("{} → {}", d.from, d.to))
                    .collect();
                Reported(format!(
                    "{}: no style difference {} → {} for {action} (it has: {})",
                    args.model.display(),
                    from,
                    to,
                    if have.is_empty() {
                        "none".into()
                    } else {
                        have.join(", ")
                    }
                ))
            })?;
        // The first pair sets the cadence.
        motion = if args.retime && step == 0 {
            delta.apply_retimed(&clip.skeleton, &map, &motion, *weight, args.space.into())
        } else {
            delta.apply(&clip.skeleton, &map, &motion, *weight, args.space.into())
        }
        .map_err(|e| Reported(format!("{}: {e}", args.input.display())))?;
    }
    Ok(motion)
}

/// `--method forest`: the ANN transfer networks.
fn by_forest(
    args: &RestyleArgs,
    recognizer: &Recognizer,
    clip: &Clip,
    maps: &CanonicalMaps,
) -> anyhow::Result<Motion> {
    if !args.add.is_empty() || args.retime {
        return Err(Reported(
            "--add and --retime are for the additive model: use --method model".into(),
        )
        .into());
    }
    let forest = recognizer.restyle_forest.as_ref().ok_or_else(|| {
        Reported(format!(
            "{}: the model has no transfer networks (train it with [restyle] forest = true)",
            args.model.display()
        ))
    })?;
    let action = match &args.action {
        Some(a) => a.clone(),
        None => recognizer.classify(clip, maps)?.action,
    };
    Ok(forest
        .transfer(&clip.skeleton, &clip.motion, &action, &args.to, args.weight)
        .map_err(|e| Reported(format!("{}: {e}", args.input.display())))?)
}

/// `--method interp`: interpolation towards a target take.
fn by_interp(args: &RestyleArgs, clip: &Clip) -> anyhow::Result<Motion> {
    if !args.add.is_empty() {
        return Err(Reported(
            "--add combines style differences: use it with --method model".into(),
        )
        .into());
    }
    let path = args
        .target
        .as_ref()
        .ok_or_else(|| Reported("--method interp needs --target FILE".into()))?;
    let target = Clip::read(path).map_err(|e| Reported(e.to_string()))?;
    if !target.skeleton.same_layout(&clip.skeleton) {
        return Err(Reported(format!(
            "{}: another skeleton than {}",
            path.display(),
            args.input.display()
        ))
        .into());
    }
    Ok(additive::interpolate(
        &clip.skeleton,
        &clip.motion,
        &target.motion,
        args.weight,
        motif::restyle::align::Critical::Minimum,
    )
    .map_err(|e| Reported(format!("{}: {e}", args.input.display())))?)
}

/// The transformation `motif eval restyle --method` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Transform {
    /// The additive model.
    Model,
    /// The ANN transfer networks.
    Forest,
}

/// Arguments of `motif eval restyle`.
#[derive(Args)]
pub struct EvalRestyleArgs {
    /// The model file (trained with `[restyle]`).
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// A folder holding the model's clips (scanned recursively).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Where Γ is added.
    #[arg(long, value_enum, default_value = "euler")]
    space: SpaceArg,
    /// The weight of Γ.
    #[arg(long, default_value_t = 1.0)]
    weight: f64,
    /// Also retime each gait cycle to the target style's cadence (`restyle --retime`).
    #[arg(long)]
    retime: bool,
    /// How: the additive model, or the ANN transfer networks (`restyle --method forest`).
    #[arg(long, value_enum, default_value = "model")]
    method: Transform,
    /// Training takes per style used as PCC references.
    #[arg(long, default_value_t = 10)]
    references: usize,
    /// The full report as JSON.
    #[arg(long)]
    json: bool,
    /// Also write a report into DIR: index.html and report.md with the tables and the left
    /// leg's joint curves over the gait cycle before and after, against the target style's.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    #[command(flatten)]
    extra: ConfigArgs,
}

pub fn eval_restyle(args: &EvalRestyleArgs) -> anyhow::Result<()> {
    let recognizer = load(&args.model)?;
    if recognizer.restyle.is_empty() {
        return Err(Reported(format!(
            "{}: the model has no style differences (train it with a [restyle] section)",
            args.model.display()
        ))
        .into());
    }
    let maps = args.extra.maps()?;
    let schemes = args.extra.schemes()?;
    let clips = model_clips(&recognizer, &args.data, &schemes, false)?;
    let name = motif::dataset::selection::Selected::name;
    let (held, training): (Vec<_>, Vec<_>) = clips
        .into_iter()
        .filter(|c| {
            let n = name(c);
            recognizer.info.validation_files.contains(&n)
                || recognizer.info.training_files.contains(&n)
        })
        .partition(|c| recognizer.info.validation_files.contains(&name(c)));
    if held.is_empty() {
        return Err(Reported(format!(
            "{}: none of the model's held-out takes are here",
            args.data.display()
        ))
        .into());
    }
    let report = eval::restyle::evaluate(
        &recognizer,
        &held,
        &training,
        &maps,
        match (args.method, args.retime) {
            (Transform::Model, true) => eval::restyle::How::Retimed(args.space.into()),
            (Transform::Model, false) => eval::restyle::How::Additive(args.space.into()),
            (Transform::Forest, _) => eval::restyle::How::Forest,
        },
        args.weight,
        args.references,
    )
    .map_err(|e| Reported(format!("{}: {e}", args.model.display())))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.to_text());
    }
    if let Some(dir) = &args.report {
        let mut doc = document("motif: re-stylisation");
        motif::report::restyle::add(&mut doc, &report)?;
        write_report(&doc, dir)?;
    }
    Ok(())
}
