//! `motif features`: the features the models see, one row per frame.

use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::{ConfigArgs, Reported};
use motif::clip::Clip;
use motif::frame::nominal_fps;
use motif::transforms::features::{
    FeatureConfig, FeatureExtractor, FeatureKind, HeadingFrame, JointSelection,
};
use motif::transforms::filter::{self, FilterConfig};
use motif::transforms::quantize::FixedBins;
use motif::transforms::resample;

/// Output format.
#[derive(Clone, Copy, ValueEnum)]
enum Format {
    /// Comma-separated, with a header row.
    Csv,
    /// One JSON object per row, keyed by column name.
    Json,
}

/// Arguments of `motif features`.
#[derive(Args)]
pub struct FeaturesArgs {
    /// A BVH file, plain or gzipped.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Resample to this rate first (frames per second); default: the file's nominal rate.
    #[arg(long, value_name = "F")]
    fps: Option<f64>,
    /// thesis (Euler + hip velocities), rotvec (angular velocities), position (body frame) or
    /// velocity (body-frame velocities alone, the same across rigs).
    #[arg(long, default_value = "thesis", value_parser = |s: &str| s.parse::<FeatureKind>())]
    features: FeatureKind,
    /// lower7, all, or a comma-separated list of canonical joints (hips,left_foot,…).
    #[arg(long, default_value = "lower7", value_parser = |s: &str| s.parse::<JointSelection>())]
    joints: JointSelection,
    /// world (hips features in world axes, the thesis) or hips (in the hips' heading frame,
    /// the same whichever way the performer faces); thesis features only.
    #[arg(long, default_value = "world", value_parser = |s: &str| s.parse::<HeadingFrame>())]
    heading: HeadingFrame,
    /// none, butter2:HZ, butter4:HZ or oneeuro:MIN,BETA[,DCUTOFF].
    #[arg(long, default_value = "none", value_parser = |s: &str| s.parse::<FilterConfig>())]
    filter: FilterConfig,
    /// Run the filter forward and backward (no delay; offline only).
    #[arg(long)]
    zero_phase: bool,
    /// Quantise every value into bins of this width (deg/s for angles, the column's unit
    /// otherwise): floor(v / STEP).
    #[arg(long, value_name = "STEP")]
    quantize: Option<f64>,
    /// csv or json (JSON lines).
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// Describe the settings (filter delay, columns and their equations) instead of writing rows.
    #[arg(long)]
    explain: bool,
    #[command(flatten)]
    config: ConfigArgs,
}

/// What one column means, for `--explain`.
fn meaning(name: &str, heading: HeadingFrame) -> &'static str {
    let hips_frame = heading == HeadingFrame::Hips && name.starts_with("hips.");
    match name {
        "root.speed" => return "horizontal speed of the hips",
        "root.vel_up" => return "vertical velocity of the hips",
        "body.mean_speed" => return "mean over joints of each joint's speed |v| (eq. 3.13)",
        "body.net_velocity" => return "Φ = Σ over joints of each joint's speed |v| (eq. 5.3–5.4)",
        "feet.min_speed" => {
            return "world speed of the slower foot (near 0 while a foot is planted)";
        }
        _ => {}
    }
    let quantity = name.rsplit('.').next().unwrap_or("");
    match quantity {
        "vel_heading" => "fr·wrap(h[t] − h[t−1]), turning rate of the hips' heading",
        q if q.ends_with("rot") && hips_frame => {
            "Euler channel velocity (eq. 3.6–3.10) of the hips with its heading taken out"
        }
        q if q.ends_with("rot") => "fr·wrap(θ[t] − θ[t−1]), Euler channel velocity (eq. 3.6–3.10)",
        q if q.ends_with("pos") && hips_frame => {
            "Yaw(−h)·fr·(D[t] − D[t−1]), hip velocity in the hips' heading frame"
        }
        q if q.ends_with("pos") => "fr·(D[t] − D[t−1]), global hip position velocity (eq. 3.6)",
        q if q.starts_with("angvel") => {
            "fr·log(R[t−1]ᵀR[t]), angular velocity in the joint's frame"
        }
        q if q.starts_with("pos_") => {
            "position relative to the hips in the body frame / leg length"
        }
        q if q.starts_with("vel_") => "fr·Δ of the body-frame position",
        _ => "",
    }
}

fn explain(
    args: &FeaturesArgs,
    clip: &Clip,
    map_name: &str,
    fps: f64,
    extractor: &FeatureExtractor,
) -> anyhow::Result<()> {
    let mut out = String::new();
    use std::fmt::Write as _;
    let source_fps = nominal_fps(clip.motion.fps());
    let _ = writeln!(out, "file:      {}", args.file.display());
    let _ = writeln!(
        out,
        "skeleton:  {map_name}; {} frames at {source_fps} fps",
        clip.motion.len()
    );
    if (fps - source_fps).abs() > 1e-9 {
        let how = if fps < source_fps {
            format!("band-limited: windowed sinc, cutoff at {:.3} Hz", 0.5 * fps)
        } else {
            "slerp rotations, lerp positions".to_string()
        };
        let _ = writeln!(out, "resample:  {source_fps} → {fps} fps ({how})");
    }
    let delay = args.filter.group_delay_frames(fps)?;
    let mode = if args.zero_phase {
        "zero phase: no delay"
    } else {
        "causal"
    };
    let _ = writeln!(
        out,
        "filter:    {} ({mode}); online group delay at low speed {delay:.2} frames = {:.1} ms",
        args.filter,
        delay / fps * 1000.0
    );
    let _ = writeln!(
        out,
        "\nonline group delay of common settings at {fps} fps (frames / ms):"
    );
    let nyquist = fps / 2.0;
    for text in [
        "butter2:3",
        "butter2:6",
        "butter2:10",
        "butter4:3",
        "butter4:6",
        "butter4:10",
        "oneeuro:1,0.007",
        "oneeuro:0.5,0.5",
    ] {
        let setting: FilterConfig = text.parse()?;
        match setting.group_delay_frames(fps) {
            Ok(d) => {
                let _ = writeln!(out, "  {text:<16} {d:6.2} / {:6.1}", d / fps * 1000.0);
            }
            Err(_) => {
                let _ = writeln!(out, "  {text:<16} (cutoff not below Nyquist {nyquist} Hz)");
            }
        }
    }
    let _ = writeln!(
        out,
        "  (One Euro: at rest; faster motion raises the cutoff and lowers the delay)"
    );
    let _ = writeln!(
        out,
        "\ncolumns ({}; row t uses frames t−1 and t):",
        extractor.columns().len()
    );
    for column in extractor.columns() {
        let _ = writeln!(
            out,
            "  {:<28} {:<6} {}",
            column.name,
            column.unit.symbol(),
            meaning(&column.name, args.heading)
        );
    }
    if let Some(step) = args.quantize {
        let _ = writeln!(out, "\nquantised: floor(v / {step}) per value");
    }
    print!("{out}");
    Ok(())
}

/// Writes the rows (or the explanation).
pub fn run(args: &FeaturesArgs) -> anyhow::Result<()> {
    let maps = args.config.maps()?;
    let clip = Clip::read(&args.file).map_err(|e| Reported(e.to_string()))?;
    let bad = |e: &dyn std::fmt::Display| Reported(format!("{}: {e}", args.file.display()));
    let map = maps
        .resolve_with(&clip.skeleton, Some(&clip.motion))
        .map_err(|e| bad(&e))?;
    let fps = args.fps.unwrap_or_else(|| nominal_fps(clip.motion.fps()));
    let mut motion = resample::resample(&clip.skeleton, &clip.motion, fps).map_err(|e| bad(&e))?;
    args.filter.validate(fps).map_err(|e| bad(&e))?;
    if let Some(step) = args.quantize
        && !(step > 0.0 && step.is_finite())
    {
        return Err(bad(&format!("--quantize {step} must be a positive number")).into());
    }
    let config = FeatureConfig {
        kind: args.features,
        joints: args.joints.clone(),
        root: true,
        body: true,
        heading: args.heading,
    };
    let mut extractor =
        FeatureExtractor::new(&config, &clip.skeleton, &map, fps).map_err(|e| bad(&e))?;
    if args.explain {
        return explain(args, &clip, &map.name, fps, &extractor);
    }
    if args.zero_phase {
        motion = filter::zero_phase(&args.filter, &clip.skeleton, &motion).map_err(|e| bad(&e))?;
    }
    let mut channel_filter = (!args.zero_phase)
        .then(|| args.filter.build(&clip.skeleton, fps))
        .transpose()
        .map_err(|e| bad(&e))?;
    let bins = args.quantize.map(|step| FixedBins {
        angular_step: step,
        linear_step: step,
        max_bin: i32::MAX / 2,
    });

    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let columns = extractor.columns().to_vec();
    let result = (|| -> io::Result<()> {
        if matches!(args.format, Format::Csv) {
            write!(out, "frame,time")?;
            for c in &columns {
                write!(out, ",{}", c.name)?;
            }
            writeln!(out)?;
        }
        let mut filtered = vec![0.0; motion.channels()];
        let mut row = vec![0.0; columns.len()];
        for (t, frame) in motion.frames().enumerate() {
            let input = match &mut channel_filter {
                Some(f) => {
                    f.process(frame, &mut filtered);
                    &filtered[..]
                }
                None => frame,
            };
            if !extractor.process(input, &mut row) {
                continue;
            }
            let time = t as f64 / fps;
            match args.format {
                Format::Csv => {
                    write!(out, "{t},{time}")?;
                    for (v, c) in row.iter().zip(&columns) {
                        match &bins {
                            Some(b) => write!(out, ",{}", b.bin(*v, c))?,
                            None => write!(out, ",{v}")?,
                        }
                    }
                    writeln!(out)?;
                }
                Format::Json => {
                    let mut object = serde_json::Map::new();
                    object.insert("frame".into(), t.into());
                    object.insert("time".into(), time.into());
                    for (v, c) in row.iter().zip(&columns) {
                        let value = match &bins {
                            Some(b) => b.bin(*v, c).into(),
                            None => serde_json::Value::from(*v),
                        };
                        object.insert(c.name.clone(), value);
                    }
                    serde_json::to_writer(&mut out, &object)?;
                    writeln!(out)?;
                }
            }
        }
        out.flush()
    })();
    match result {
        // A closed pipe (`motif features … | head`) is not an error.
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other?),
    }
}
