//! Segmentation evaluation, the thesis's protocol (METHOD.md §5): every held-out action clip is
//! padded before and after, either with meaningless frames or with a held-out distractor clip,
//! joined with the root path continued, and run through the online [`Segmenter`]. Reported as
//! Table 7.3: mean start and end error per action × style (frames and ms), the detection rate
//! (right action, covering at least half of the clip), and the median decision latency; plus
//! false segments per minute on streams of distractor clips only.
//!
//! Meaningless frames: each channel walks randomly from the clip's first frame, with steps of
//! that channel's own per-frame spread in the clip (seeded), so they move like motion but mean
//! nothing. Padding lengths are 1–3 s, seeded.

pub mod crossval;
mod text;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::streams;
use crate::clip::Clip;
use crate::dataset::selection::Selected;
use crate::frame::Motion;
use crate::model::knn::Metric;
use crate::recognizer::Recognizer;
use crate::segment::{Event, Segment, Segmenter, SegmenterConfig, nearest};
use crate::skeleton::canonical::CanonicalMaps;

/// One padded clip's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    /// The clip.
    pub file: String,
    /// True action and style.
    pub action: String,
    /// True style.
    pub style: String,
    /// `meaningless` or the distractor clip's name.
    pub padding: String,
    /// Whether a segment with the right action covered at least half of the clip.
    pub detected: bool,
    /// |found − true| start, frames (when detected).
    pub start_error: Option<f64>,
    /// found − true start, frames (when detected): positive is late.
    pub start_offset: Option<i64>,
    /// found − true end, frames (when detected): positive is late.
    pub end_offset: Option<i64>,
    /// |found − true| end, frames (when detected).
    pub end_error: Option<f64>,
    /// Seconds from the clip's true end to the segment event (when detected).
    pub latency_s: Option<f64>,
    /// Seconds from the clip's true start to the first `onset` of its action inside it (online
    /// method only).
    pub onset_latency_s: Option<f64>,
    /// Segments that matched nothing.
    pub extra_segments: usize,
    /// The detected segment's style.
    pub found_style: Option<String>,
    /// The detected segment's familiarity to its action's training clips (HMM models with
    /// training scores; see [`mod@crate::recognizer::familiarity`]).
    pub familiarity: Option<f64>,
    /// The same for its style.
    pub style_familiarity: Option<f64>,
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentationReport {
    /// Every trial.
    pub trials: Vec<Trial>,
    /// Minutes of distractor-only stream run.
    pub distractor_minutes: f64,
    /// Segments found in it.
    pub false_segments: usize,
    /// Onsets announced in it (each one later cancelled or a false segment).
    pub false_onsets: usize,
    /// The model rate (frames per second).
    pub fps: f64,
    /// A few of the padded streams in full, for plots (the online method only).
    #[serde(skip)]
    pub examples: Vec<Example>,
}

/// Padded streams kept in full for reports.
pub const EXAMPLES: usize = 4;

/// One padded stream in full: its pieces, the segments found and the likelihoods over it.
#[derive(Debug, Clone, PartialEq)]
pub struct Example {
    /// The clip.
    pub file: String,
    /// `meaningless` or the distractor clips' names.
    pub padding: String,
    /// The stream's length, seconds.
    pub length: f64,
    /// The true pieces: `(start s, end s, class, label)` of the padding before, the clip and
    /// the padding after (the paddings' class is `background`).
    pub truth: Vec<(f64, f64, String, String)>,
    /// The segments found, as `truth`.
    pub found: Vec<(f64, f64, String, String)>,
    /// Background, then each action: the likelihoods' order.
    pub classes: Vec<String>,
    /// `(seconds, normalised likelihood of each class)`, every 4 model frames.
    pub likelihoods: Vec<(f64, Vec<f64>)>,
}

/// A random walk from `clip`'s first frame, `frames` long, with each channel stepping by its own
/// per-frame spread in the clip.
fn meaningless(clip: &Clip, frames: usize, rng: &mut ChaCha8Rng) -> Motion {
    let m = &clip.motion;
    let channels = m.channels();
    let mut spread = vec![0.0; channels];
    for t in 1..m.len() {
        for (c, s) in spread.iter_mut().enumerate() {
            *s += (m.frame(t)[c] - m.frame(t - 1)[c]).powi(2);
        }
    }
    spread
        .iter_mut()
        .for_each(|s| *s = (*s / (m.len().max(2) - 1) as f64).sqrt());
    let mut values = Vec::with_capacity(frames * channels);
    let mut current = m.frame(0).to_vec();
    for _ in 0..frames {
        for (c, x) in current.iter_mut().enumerate() {
            *x += spread[c] * (2.0 * rng.random::<f64>() - 1.0) * 1.7;
        }
        values.extend_from_slice(&current);
    }
    // Finite steps from finite values.
    Motion::new(m.frame_time(), channels, values).expect("random walk is valid")
}

fn as_clip(template: &Clip, motion: Motion) -> Clip {
    Clip {
        skeleton: template.skeleton.clone(),
        motion,
        source: None,
        warnings: Vec::new(),
    }
}

/// Runs the segmenter (or, with `metric`, the nearest-neighbour search) over a stream;
/// returns its segments.
/// An `onset` event: action index, estimated first frame, and the frame it came at.
type Onset = (usize, u64, u64);

/// The segments found in `clip`, and the onsets announced (none for nearest neighbour, which
/// works offline).
fn segments_of(
    recognizer: &Recognizer,
    clip: &Clip,
    maps: &CanonicalMaps,
    config: SegmenterConfig,
    metric: Option<Metric>,
) -> Option<(Vec<Segment>, Vec<Onset>)> {
    if let Some(metric) = metric {
        let found = nearest::segment(recognizer, metric, clip, maps).ok()?;
        return Some((found.into_iter().map(|f| f.0).collect(), Vec::new()));
    }
    let mut segmenter = Segmenter::new(recognizer, &clip.skeleton, maps, config).ok()?;
    let (mut found, mut onsets) = (Vec::new(), Vec::new());
    let mut on_event = |_: &Segmenter, e: Event| match e {
        Event::Segment(s) => found.push(s),
        Event::Onset {
            action,
            start_frame,
            frame,
        } => onsets.push((action, start_frame, frame)),
        _ => {}
    };
    for frame in clip.motion.frames() {
        segmenter.process(frame, &mut on_event);
    }
    segmenter.flush(&mut on_event);
    Some((found, onsets))
}

/// Evaluates segmentation with `config` (or the nearest-neighbour `metric`) on `actions`
/// (held-out trained clips) and `distractors` (held-out other motion), all at the model's rate
/// and on one skeleton.
pub fn evaluate(
    recognizer: &Recognizer,
    actions: &[Selected],
    distractors: &[Selected],
    maps: &CanonicalMaps,
    config: SegmenterConfig,
    seed: u64,
    metric: Option<Metric>,
) -> SegmentationReport {
    let fps = recognizer.preprocess.fps;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Every clip at the model rate, so that padding lengths and the true pieces are counted in
    // the frames the segmenter reports (Xia's and HDM05's clips are at 120 fps).
    let read = |s: &Selected| {
        let mut clip = s.read().ok()?;
        if (crate::frame::nominal_fps(clip.motion.fps()) - fps).abs() > 1e-9 {
            clip.motion =
                crate::transforms::resample::resample(&clip.skeleton, &clip.motion, fps).ok()?;
        }
        Some(clip)
    };
    let distractor_clips: Vec<(String, Clip)> = distractors
        .iter()
        .filter_map(|s| read(s).map(|c| (c.file_name().to_string(), c)))
        .collect();
    let mut trials = Vec::new();
    let mut examples = Vec::new();
    for (i, s) in actions.iter().enumerate() {
        let Some(clip) = read(s) else { continue };
        let Ok(map) = maps.resolve_with(&clip.skeleton, Some(&clip.motion)) else {
            continue;
        };
        let use_distractor = rng.random::<bool>() && !distractor_clips.is_empty();
        let (before, after, padding) = if use_distractor {
            let a = &distractor_clips[(2 * i) % distractor_clips.len()];
            let b = &distractor_clips[(2 * i + 1) % distractor_clips.len()];
            (a.1.clone(), b.1.clone(), format!("{} + {}", a.0, b.0))
        } else {
            let n1 = rng.random_range((fps as usize)..(3 * fps as usize));
            let n2 = rng.random_range((fps as usize)..(3 * fps as usize));
            (
                as_clip(&clip, meaningless(&clip, n1, &mut rng)),
                as_clip(&clip, meaningless(&clip, n2, &mut rng)),
                "meaningless".to_string(),
            )
        };
        if before.skeleton.channel_count() != clip.skeleton.channel_count() {
            continue;
        }
        let stream = streams::join(&[&before, &clip, &after], &map);
        let joined = as_clip(&clip, stream.motion);
        let Some((found, onsets)) = segments_of(recognizer, &joined, maps, config, metric) else {
            continue;
        };
        // One stream of each action with each kind of padding, while there is room.
        let kind = (s.action.as_str(), use_distractor);
        if metric.is_none()
            && examples.len() < EXAMPLES
            && !examples
                .iter()
                .any(|(k, _): &((String, bool), Example)| (k.0.as_str(), k.1) == kind)
            && let Some(e) = example(
                recognizer,
                &joined,
                maps,
                config,
                &stream.pieces,
                s,
                &padding,
            )
        {
            examples.push(((s.action.clone(), use_distractor), e));
        }
        trials.push(trial(
            recognizer,
            s,
            &found,
            &onsets,
            stream.pieces[1],
            padding,
        ));
    }
    let (minutes, false_segments, false_onsets) =
        distractor_streams(recognizer, &distractor_clips, maps, config, metric);
    SegmentationReport {
        trials,
        distractor_minutes: minutes,
        false_segments,
        false_onsets,
        fps,
        examples: examples.into_iter().map(|e| e.1).collect(),
    }
}

/// What one action clip's stream gave: the segment that covers most of the clip (more than half
/// of it) with the right action, its errors, and the first onset of that action inside it.
/// `piece` is the clip's first and last frame in the stream.
fn trial(
    recognizer: &Recognizer,
    s: &Selected,
    found: &[Segment],
    onsets: &[(usize, u64, u64)],
    piece: (u64, u64),
    padding: String,
) -> Trial {
    let fps = recognizer.preprocess.fps;
    let (first, last) = piece;
    let overlap =
        |g: &Segment| (g.end_frame.min(last) + 1).saturating_sub(g.start_frame.max(first));
    let right = |action: usize| {
        recognizer
            .actions
            .get(action - 1)
            .is_some_and(|m| m.name == s.action)
    };
    let hit = found
        .iter()
        .filter(|g| right(g.action) && 2 * overlap(g) > last - first)
        .max_by_key(|g| overlap(g));
    // The first onset of the right action inside the clip.
    let onset = onsets
        .iter()
        .find(|&&(a, start, frame)| right(a) && frame >= first && start <= last);
    Trial {
        file: s.name(),
        action: s.action.clone(),
        style: s.style.clone(),
        padding,
        detected: hit.is_some(),
        start_error: hit.map(|g| (g.start_frame as f64 - first as f64).abs()),
        start_offset: hit.map(|g| g.start_frame as i64 - first as i64),
        end_offset: hit.map(|g| g.end_frame as i64 - last as i64),
        end_error: hit.map(|g| (g.end_frame as f64 - last as f64).abs()),
        latency_s: hit.map(|g| (g.decided_frame as f64 - g.end_frame as f64) / fps),
        onset_latency_s: onset.map(|&(_, _, frame)| (frame as f64 - first as f64) / fps),
        extra_segments: found.len() - usize::from(hit.is_some()),
        found_style: hit.and_then(|g| {
            let action = &recognizer.actions[g.action - 1].name;
            g.style
                .and_then(|i| recognizer.style_classes().get(action)?.get(i))
                .map(|m| m.name.clone())
        }),
        familiarity: hit.and_then(|g| g.familiarity),
        style_familiarity: hit.and_then(|g| g.style_familiarity),
    }
}

/// Distractor-only streams: all held-out distractor clips, joined in groups of 8. Returns their
/// minutes, and the segments and onsets found in them (all false).
fn distractor_streams(
    recognizer: &Recognizer,
    distractor_clips: &[(String, Clip)],
    maps: &CanonicalMaps,
    config: SegmenterConfig,
    metric: Option<Metric>,
) -> (f64, usize, usize) {
    let fps = recognizer.preprocess.fps;
    let (mut minutes, mut false_segments, mut false_onsets) = (0.0, 0, 0);
    for group in distractor_clips.chunks(8) {
        let clips: Vec<&Clip> = group.iter().map(|(_, c)| c).collect();
        let Ok(map) = maps.resolve(&clips[0].skeleton) else {
            continue;
        };
        if clips
            .iter()
            .any(|c| c.skeleton.channel_count() != clips[0].skeleton.channel_count())
        {
            continue;
        }
        let stream = streams::join(&clips, &map);
        minutes += stream.motion.len() as f64 / fps / 60.0;
        let joined = as_clip(clips[0], stream.motion);
        if let Some((found, onsets)) = segments_of(recognizer, &joined, maps, config, metric) {
            false_segments += found.len();
            false_onsets += onsets.len();
        }
    }
    (minutes, false_segments, false_onsets)
}

/// Runs the segmenter over `stream` again, taking its likelihoods every 4 frames, for a plot
/// (a second run, so the figures of the evaluation are the first run's, untouched).
fn example(
    recognizer: &Recognizer,
    stream: &Clip,
    maps: &CanonicalMaps,
    config: SegmenterConfig,
    pieces: &[(u64, u64)],
    clip: &Selected,
    padding: &str,
) -> Option<Example> {
    let config = SegmenterConfig {
        likelihood_every: 4,
        ..config
    };
    let mut segmenter = Segmenter::new(recognizer, &stream.skeleton, maps, config).ok()?;
    let fps = recognizer.preprocess.fps;
    let mut found = Vec::new();
    let mut likelihoods = Vec::new();
    let mut on_event = |s: &Segmenter, e: Event| match e {
        Event::Segment(g) => {
            let action = s.action_name(g.action).to_string();
            let label = match g.style {
                Some(i) => format!("{action} · {}", s.style_name(g.action, i)),
                None => action.clone(),
            };
            found.push((
                g.start_frame as f64 / fps,
                g.end_frame as f64 / fps,
                action,
                label,
            ));
        }
        Event::Likelihoods { frame, .. } => {
            likelihoods.push((frame as f64 / fps, s.likelihoods().to_vec()));
        }
        Event::Onset { .. } | Event::Cancel { .. } => {}
    };
    for frame in stream.motion.frames() {
        segmenter.process(frame, &mut on_event);
    }
    segmenter.flush(&mut on_event);
    let mut classes = vec!["background".to_string()];
    classes.extend(recognizer.actions.iter().map(|a| a.name.clone()));
    let span = |(a, b): (u64, u64), class: &str, label: &str| {
        (
            a as f64 / fps,
            (b + 1) as f64 / fps,
            class.to_string(),
            label.to_string(),
        )
    };
    let pad = if padding == "meaningless" {
        "meaningless"
    } else {
        "distractor"
    };
    Some(Example {
        file: clip.path.file_name()?.to_string_lossy().into_owned(),
        padding: padding.to_string(),
        length: stream.motion.len() as f64 / fps,
        truth: vec![
            span(pieces[0], "background", pad),
            span(
                pieces[1],
                &clip.action,
                &format!("{} · {}", clip.action, clip.style),
            ),
            span(pieces[2], "background", pad),
        ],
        found,
        classes,
        likelihoods,
    })
}
