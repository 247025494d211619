//! The events of online segmentation beside its segments, on held-out Bandai clips and the
//! shipped replays: `motif eval segment`'s table and figures against `docs/RESULTS.md`,
//! `likelihoods` events at their rate, and every onset settled by its segment or a cancel.
//! The segments themselves are `tests/segment_stream.rs`.

mod common;

use std::path::PathBuf;

use common::median;
use motif::clip::Clip;
use motif::recognizer::Recognizer;
use motif::segment::{Event, Segmenter, SegmenterConfig};
use motif::skeleton::canonical::CanonicalMaps;

/// `motif eval segment` on the shared data: the Table 7.3 layout, and the default model's row of
/// `docs/RESULTS.md` ("`motif eval segment`"): 82/82 detected, start / end errors 0.52 / 0.55
/// frames (within 0.005, the page's rounding), median latency 0.30 s, 0 false segments in 23.4
/// min of distractors, 0 extra segments, every clip's onset announced a median 0.33 s after
/// its start and 2 false onsets. These meet issue 5's targets (detection ≥ 95%, errors below the
/// thesis's 1.97 / 1.61, latency < 0.5 s, ≤ 1 false segment per 5 min).
#[test]
fn eval_segment_prints_the_table_and_its_figures_are_as_documented() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let bandai = data.join("bandai-namco-research-motiondataset");
    let out = common::motif_stdout(&[
        "eval",
        "segment",
        "--model",
        "models/default.motif",
        "--json",
        "--data",
        bandai.to_str().unwrap(),
    ]);
    let report: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let trials = report["trials"].as_array().unwrap();
    let hits: Vec<&serde_json::Value> = trials.iter().filter(|t| t["detected"] == true).collect();
    common::figures::share("eval segment, detected", hits.len(), trials.len(), "82/82");
    let minutes = report["distractor_minutes"].as_f64().unwrap();
    common::figures::value("eval segment, distractor minutes", minutes, "23.4", 0.05);
    let count = |key: &str| report[key].as_u64().unwrap();
    assert_eq!(count("false_segments"), 0, "false segments");
    let figures = common::figures::segmentation(&report);
    assert_eq!(figures.extra, 0, "extra segments in the padded streams");
    common::figures::value(
        "eval segment, start error",
        figures.start_error,
        "0.52",
        0.005,
    );
    common::figures::value("eval segment, end error", figures.end_error, "0.55", 0.005);
    let mut latencies: Vec<f64> = hits
        .iter()
        .map(|t| t["latency_s"].as_f64().unwrap())
        .collect();
    common::figures::value(
        "eval segment, median latency (s)",
        median(&mut latencies),
        "0.30",
        0.005,
    );
    // Onsets: announced for every clip, soon after it starts, and rarely among distractors.
    let mut onsets: Vec<f64> = trials
        .iter()
        .filter_map(|t| t["onset_latency_s"].as_f64())
        .collect();
    assert_eq!(onsets.len(), trials.len(), "clips with an onset");
    common::figures::value(
        "eval segment, median onset latency (s)",
        median(&mut onsets),
        "0.33",
        0.005,
    );
    assert_eq!(
        count("false_onsets"),
        2,
        "false onsets among the distractors"
    );
    common::figures::stated_phrase("the distractor-only streams get 2 onsets in 23.4 min");
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args([
            "eval",
            "segment",
            "--model",
            "models/default.motif",
            "--data",
        ])
        .arg(data.join("bandai-namco-research-motiondataset"))
        .current_dir(common::repo())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    println!("{text}");
    assert!(text.contains("start") && text.contains("walk") && text.contains("run"));
}

/// `likelihoods` events come at the configured rate, sum to 1, lead with the action under way,
/// and their phase stays in 0..1.
#[test]
fn likelihood_events_come_at_their_rate_and_are_normalised() {
    let root = common::repo();
    let model = Recognizer::load(&root.join("models/default.motif")).unwrap();
    let clip = Clip::read(root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz")).unwrap();
    let config = SegmenterConfig {
        likelihood_every: 10,
        ..SegmenterConfig::default()
    };
    let mut segmenter =
        Segmenter::new(&model, &clip.skeleton, &CanonicalMaps::builtin(), config).unwrap();
    let mut seen = Vec::new();
    for frame in clip.motion.frames() {
        segmenter.process(frame, |s, e| {
            if let Event::Likelihoods {
                frame,
                leader,
                phase,
            } = e
            {
                let sum: f64 = s.likelihoods().iter().sum();
                assert!((sum - 1.0).abs() < 1e-9 && (0.0..=1.0).contains(&phase));
                seen.push((frame, s.action_name(leader).to_string()));
            }
        });
    }
    assert_eq!(seen.len(), clip.motion.len() / 10);
    assert!(seen.iter().all(|(f, _)| (f + 1) % 10 == 0));
    let walking = seen.iter().filter(|(_, leader)| leader == "walk").count();
    assert!(walking * 10 >= seen.len() * 8, "{seen:?}");
}

/// Checks that every onset in `events` is settled, before the next onset and by the stream's
/// end, by its own segment or by a `cancel` naming it, and that nothing else is cancelled.
/// Returns the number of onsets and of cancels.
fn onsets_are_settled(label: &str, events: &[serde_json::Value]) -> (usize, usize) {
    let mut open: Option<&serde_json::Value> = None;
    let (mut onsets, mut cancels) = (0, 0);
    let key = |e: &serde_json::Value| (e["action"].clone(), e["start_frame"].as_u64().unwrap());
    for e in events {
        match e["event"].as_str().unwrap() {
            "onset" => {
                assert!(open.is_none(), "{label}: {e} while {open:?} is unsettled");
                open = Some(e);
                onsets += 1;
            }
            "cancel" => {
                let onset = open
                    .take()
                    .unwrap_or_else(|| panic!("{label}: {e} of nothing"));
                assert_eq!(key(onset), key(e), "{label}");
                assert!(e["frame"].as_u64() >= onset["frame"].as_u64());
                cancels += 1;
            }
            "segment" => {
                if let Some(onset) = open {
                    let (start, end) = (e["start_frame"].as_u64(), e["end_frame"].as_u64());
                    if e["action"] == onset["action"]
                        && start <= onset["frame"].as_u64()
                        && end >= onset["start_frame"].as_u64()
                    {
                        open = None;
                    } else {
                        assert!(
                            end < onset["start_frame"].as_u64(),
                            "{label}: {e} passes {onset} without settling it"
                        );
                    }
                }
            }
            _ => {}
        }
    }
    assert!(open.is_none(), "{label}: {open:?} is never settled");
    (onsets, cancels)
}

/// `cancel`: an onset that the segmenter gives up is cancelled, so a subscriber never waits
/// for a segment that will not come. On the shipped tired run (whose first second the
/// segmenter takes for a run, then a walk, then a run from a later start, before it settles
/// on one run over the whole clip) and, with the data, on every dataset-1 clip.
#[test]
fn every_onset_is_settled_by_its_segment_or_a_cancel() {
    let tired = "replay/bandai/dataset-1_run_tired_001.bvh.gz";
    let events = common::motif_json_lines(&[
        "segment",
        "--model",
        "models/default.motif",
        "--json",
        tired,
    ]);
    let (onsets, cancels) = onsets_are_settled(tired, &events);
    assert_eq!((onsets, cancels), (2, 1), "{events:?}");
    let segments: Vec<_> = events.iter().filter(|e| e["event"] == "segment").collect();
    assert_eq!(segments.len(), 1, "{events:?}");
    assert_eq!(
        (&segments[0]["action"], &segments[0]["start_frame"]),
        (&serde_json::json!("run"), &serde_json::json!(0))
    );
    let Some(data) = common::shared_data() else {
        println!("skipped the dataset-1 clips: ../shared/data is not there");
        return;
    };
    let dir = data.join(
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-1/data",
    );
    let (mut onsets, mut cancels, mut files) = (0, 0, 0);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".bvh.gz"))
        .collect();
    paths.sort();
    let model = Recognizer::load(&common::repo().join("models/default.motif")).unwrap();
    let maps = CanonicalMaps::builtin();
    for path in paths {
        let clip = Clip::read(&path).unwrap();
        let events =
            motif::pipeline::naming::clip_events(&model, &clip, &maps, SegmenterConfig::default())
                .unwrap();
        let (o, c) = onsets_are_settled(&path.display().to_string(), &events);
        onsets += o;
        cancels += c;
        files += 1;
    }
    println!("{files} dataset-1 clips: {onsets} onsets, {cancels} cancelled");
    assert_eq!(files, 156, "dataset-1 clips");
    // docs/RESULTS.md, "Onsets that do not become segments".
    assert_eq!(
        (onsets, cancels),
        (97, 27),
        "onsets and cancels over dataset-1"
    );
    common::figures::stated_phrase("97 onsets, of which 27 were cancelled");
}
