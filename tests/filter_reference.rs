//! The filters against their references (`tests/reference/filter_reference.py`): SciPy's
//! `sosfilt` / `sosfiltfilt` for Butterworth, the PyPI `OneEuroFilter` for One Euro, on every
//! channel of real clips (the shipped Bandai and CMU clips, plus a 120 fps Xia clip when
//! `../shared/data` is there). What is compared is motif's real code paths: the per-frame
//! `ChannelFilter` (online) and `filter::zero_phase` (offline). Tolerance: 1e-9 · max(1, |x|).

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

use motif::clip::Clip;
use motif::skeleton::ChannelKind;
use motif::transforms::filter::{FilterConfig, unwrap_degrees, zero_phase};
use serde_json::{Value, json};

const TOLERANCE: f64 = 1e-9;

/// Every channel of the clip as a column, rotations unwrapped (what the filters see).
fn columns(clip: &Clip) -> Vec<Vec<f64>> {
    let kinds: Vec<ChannelKind> = clip.skeleton.channel_kinds().collect();
    (0..clip.motion.channels())
        .map(|c| {
            let mut column: Vec<f64> = clip.motion.frames().map(|f| f[c]).collect();
            if matches!(kinds[c], ChannelKind::Rotation(_)) {
                unwrap_degrees(&mut column);
            }
            column
        })
        .collect()
}

fn case(config: &FilterConfig, fs: f64, signal: &[f64]) -> Value {
    match *config {
        FilterConfig::Butterworth { order, cutoff_hz } => {
            json!({"fs": fs, "filter": "butter", "order": order, "cutoff": cutoff_hz, "signal": signal})
        }
        FilterConfig::OneEuro {
            min_cutoff,
            beta,
            d_cutoff,
        } => json!({
            "fs": fs, "filter": "oneeuro", "min_cutoff": min_cutoff, "beta": beta,
            "d_cutoff": d_cutoff, "signal": signal
        }),
        FilterConfig::None => unreachable!("not compared"),
    }
}

/// `{"cases": cases}` sent to `tests/reference/<script>`; its `results`, one per case.
fn reference(python: &std::path::Path, script: &str, cases: Vec<Value>) -> Vec<Value> {
    let mut child = Command::new(python)
        .arg(common::repo().join("tests/reference").join(script))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let request = serde_json::to_vec(&json!({ "cases": &cases })).unwrap();
    child.stdin.take().unwrap().write_all(&request).unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(output.status.success(), "{script} failed");
    let mut response: Value = serde_json::from_slice(&output.stdout).unwrap();
    let results = response["results"].take();
    let Value::Array(results) = results else {
        panic!("{script} sent no results");
    };
    assert_eq!(results.len(), cases.len());
    results
}

fn worst(ours: impl Iterator<Item = f64>, reference: &Value) -> f64 {
    let reference = reference.as_array().unwrap();
    let mut worst: f64 = 0.0;
    let mut n = 0;
    for (a, b) in ours.zip(reference) {
        let b = b.as_f64().unwrap();
        worst = worst.max((a - b).abs() / b.abs().max(1.0));
        n += 1;
    }
    assert_eq!(n, reference.len());
    worst
}

#[test]
fn filters_match_scipy_and_the_one_euro_reference_on_real_clips() {
    let Some(python) = common::reference_python() else {
        return;
    };
    let mut files = vec![
        common::repo().join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"),
        common::repo().join("replay/cmu/007_01.bvh.gz"),
    ];
    if let Some(data) = common::shared_data() {
        files.push(data.join("xia2015-style-cmu-skeleton/data/xia_test/neutral_13_000.bvh.gz"));
    }
    let mut report = Vec::new();
    for file in &files {
        let clip = Clip::read(file).unwrap();
        let fs = motif::frame::nominal_fps(clip.motion.fps());
        let high = if fs > 40.0 { 10.0 } else { 6.0 };
        let configs = [
            FilterConfig::Butterworth {
                order: 2,
                cutoff_hz: 6.0,
            },
            FilterConfig::Butterworth {
                order: 4,
                cutoff_hz: high,
            },
            FilterConfig::OneEuro {
                min_cutoff: 1.0,
                beta: 0.007,
                d_cutoff: 1.0,
            },
            FilterConfig::OneEuro {
                min_cutoff: 0.5,
                beta: 0.5,
                d_cutoff: 2.0,
            },
        ];
        let inputs = columns(&clip);
        let mut cases = Vec::new();
        for config in &configs {
            for column in &inputs {
                cases.push(case(config, fs, column));
            }
        }
        let results = reference(&python, "filter_reference.py", cases);

        let channels = clip.motion.channels();
        for (k, config) in configs.iter().enumerate() {
            // Online: the per-frame ChannelFilter, frame by frame.
            let mut filter = config.build(&clip.skeleton, fs).unwrap();
            let mut online = vec![0.0; clip.motion.values().len()];
            for (frame, out) in clip.motion.frames().zip(online.chunks_exact_mut(channels)) {
                filter.process(frame, out);
            }
            // Offline: zero phase over the whole clip.
            let offline = zero_phase(config, &clip.skeleton, &clip.motion).unwrap();
            let (mut causal, mut zero) = (0.0f64, 0.0f64);
            for c in 0..channels {
                let result = &results[k * channels + c];
                causal = causal.max(worst(
                    online.iter().skip(c).step_by(channels).copied(),
                    &result["causal"],
                ));
                zero = zero.max(worst(
                    offline.values().iter().skip(c).step_by(channels).copied(),
                    &result["zero_phase"],
                ));
            }
            report.push(format!(
                "{} {config}: {channels} channels, worst causal {causal:.1e}, zero-phase {zero:.1e}",
                clip.file_name()
            ));
            assert!(
                causal <= TOLERANCE && zero <= TOLERANCE,
                "{}",
                report.last().unwrap()
            );
        }
    }
    println!("{}", report.join("\n"));
}

/// The band-limited resampler (what `motif` runs going down in rate offline) against SciPy's
/// `resample_poly` with the same Kaiser-windowed sinc (`tests/reference/resample_reference.py`),
/// on every channel of real clips: the shipped 60 fps CMU clip and, when `../shared/data` is
/// there, a 120 fps Xia clip, both to 30 fps. Tolerance: 1e-9 · max(1, |x|).
#[test]
fn band_limited_decimation_matches_scipy_resample_poly_on_real_clips() {
    use motif::transforms::band_limited;
    let Some(python) = common::reference_python() else {
        return;
    };
    let mut files = vec![common::repo().join("replay/cmu/007_01.bvh.gz")];
    if let Some(data) = common::shared_data() {
        files.push(data.join("xia2015-style-cmu-skeleton/data/xia_test/neutral_01_000.bvh.gz"));
    }
    for file in &files {
        let clip = Clip::read(file).unwrap();
        let fs = motif::frame::nominal_fps(clip.motion.fps());
        let down = (fs / 30.0).round() as usize;
        assert!(
            down >= 2 && (fs - 30.0 * down as f64).abs() < 1e-9,
            "{fs} fps"
        );
        let cases: Vec<Value> = columns(&clip)
            .iter()
            .map(|signal| {
                json!({
                    "down": down, "beta": band_limited::BETA,
                    "half_width_periods": band_limited::HALF_WIDTH_PERIODS, "cutoff": 1.0,
                    "signal": signal
                })
            })
            .collect();
        let results = reference(&python, "resample_reference.py", cases);

        let ours = band_limited::resample(&clip.skeleton, &clip.motion, 30.0, 1.0).unwrap();
        let channels = clip.motion.channels();
        let mut worst_error: f64 = 0.0;
        for (c, reference) in results.iter().enumerate() {
            worst_error = worst_error.max(worst(
                ours.values().iter().skip(c).step_by(channels).copied(),
                reference,
            ));
        }
        println!(
            "{} {fs} → 30 fps, {channels} channels, {} frames out: worst {worst_error:.1e}",
            clip.file_name(),
            ours.len()
        );
        assert!(
            worst_error <= TOLERANCE,
            "{}: {worst_error:e}",
            file.display()
        );
    }
}
