//! Every BVH file in `../shared/data` (about 2,540 files, three skeletons, 30/60/120 fps):
//! it parses, its frame and channel counts agree with a plain-text reading of its header and
//! rows, and it round-trips through the writer exactly.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use motif::clip::{Clip, read_maybe_gzipped};
use motif::codec::bvh::{self, Precision, WriteOptions};
use motif::frame::nominal_fps;

/// Counts read from the text without the parser: the sum of `CHANNELS n`, the `Frames:`
/// value, and the number of values on each non-empty line after `Frame Time:`.
struct TextCounts {
    channels: usize,
    declared_frames: usize,
    row_lengths: Vec<usize>,
}

fn text_counts(text: &str) -> TextCounts {
    let mut channels = 0;
    let mut declared_frames = 0;
    let mut row_lengths = Vec::new();
    let mut in_rows = false;
    for line in text.lines() {
        let trimmed = line.trim();
        if in_rows {
            if !trimmed.is_empty() {
                row_lengths.push(trimmed.split_whitespace().count());
            }
        } else if let Some(rest) = trimmed.strip_prefix("CHANNELS") {
            channels += rest
                .split_whitespace()
                .next()
                .unwrap()
                .parse::<usize>()
                .unwrap();
        } else if let Some(rest) = trimmed.strip_prefix("Frames:") {
            declared_frames = rest.trim().parse().unwrap();
        } else if trimmed.starts_with("Frame Time:") {
            in_rows = true;
        }
    }
    TextCounts {
        channels,
        declared_frames,
        row_lengths,
    }
}

/// Checks one file; returns (skeleton signature, nominal fps, bytes) or a description of the
/// failure.
fn check(path: &Path) -> Result<(String, u32, usize), String> {
    let bytes = read_maybe_gzipped(path).map_err(|e| e.to_string())?;
    let parsed = bvh::parse_bytes(&bytes).map_err(|e| format!("{}:{e}", path.display()))?;
    let clip = Clip::from_bvh(parsed, Some(path.into()));
    let text = std::str::from_utf8(&bytes).map_err(|e| e.to_string())?;
    let counts = text_counts(text);
    let fail = |what: String| Err(format!("{}: {what}", path.display()));
    if clip.skeleton.channel_count() != counts.channels {
        return fail(format!(
            "channels {} vs header {}",
            clip.skeleton.channel_count(),
            counts.channels
        ));
    }
    if clip.motion.len() != counts.declared_frames
        || counts.row_lengths.len() != counts.declared_frames
    {
        return fail(format!(
            "frames {} vs declared {} vs rows {}",
            clip.motion.len(),
            counts.declared_frames,
            counts.row_lengths.len()
        ));
    }
    if let Some(row) = counts
        .row_lengths
        .iter()
        .position(|&n| n != counts.channels)
    {
        return fail(format!("row {row} has {} values", counts.row_lengths[row]));
    }
    if !clip.warnings.is_empty() {
        return fail(format!("unexpected warnings {:?}", clip.warnings));
    }
    let mut written = Vec::new();
    clip.write(
        &mut written,
        &WriteOptions {
            precision: Precision::Exact,
        },
    )
    .unwrap();
    let back = bvh::parse_bytes(&written).map_err(|e| format!("re-read: {e}"))?;
    if back.skeleton != clip.skeleton {
        return fail("skeleton differs after round trip".into());
    }
    let same_bits = back.motion.frame_time().to_bits() == clip.motion.frame_time().to_bits()
        && back.motion.values().len() == clip.motion.values().len()
        && back
            .motion
            .values()
            .iter()
            .zip(clip.motion.values())
            .all(|(a, b)| a.to_bits() == b.to_bits());
    if !same_bits {
        return fail("values differ after round trip".into());
    }
    let signature = format!(
        "{} joints/{} channels",
        clip.skeleton.len(),
        counts.channels
    );
    Ok((
        signature,
        nominal_fps(clip.motion.fps()) as u32,
        bytes.len(),
    ))
}

#[test]
fn every_shared_bvh_parses_matches_its_header_and_round_trips_exactly() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let files = common::bvh_files(&data);
    assert!(
        files.len() >= 2_500,
        "expected about 2,540 BVH files, found {}",
        files.len()
    );
    let results = common::parallel_map(&files, |p| check(p));
    let failures: Vec<&String> = results.iter().filter_map(|r| r.as_ref().err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} files failed:\n{}",
        failures.len(),
        files.len(),
        failures
            .iter()
            .take(20)
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );

    let mut kinds: BTreeMap<(String, u32), usize> = BTreeMap::new();
    let mut bytes = 0;
    for (signature, fps, size) in results.into_iter().flatten() {
        *kinds.entry((signature, fps)).or_default() += 1;
        bytes += size;
    }
    println!(
        "{} files, {:.0} MB of BVH text:",
        files.len(),
        bytes as f64 / 1e6
    );
    for ((signature, fps), n) in &kinds {
        println!("  {n:5} × {signature} at {fps} fps");
    }
    // Bandai (22 joints, 30 fps), Xia (31 joints, 120 fps), CC (100 and 101 joints, 60 fps).
    let fps: std::collections::BTreeSet<u32> = kinds.keys().map(|(_, f)| *f).collect();
    assert_eq!(fps.into_iter().collect::<Vec<_>>(), vec![30, 60, 120]);
    assert_eq!(kinds.len(), 4, "{kinds:?}");
}

/// The six-decimal writer (the default) brings every value back within half a unit in the
/// sixth decimal, and is a fixed point: writing what it read back changes nothing.
#[test]
fn default_precision_round_trip_on_one_file_per_skeleton() {
    let Some(data) = common::shared_data() else {
        return;
    };
    let files = [
        "bandai-namco-research-motiondataset/dataset/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_walk_feminine_002.bvh.gz",
        "xia2015-style-cmu-skeleton/data/xia_test/angry_13_000.bvh.gz",
        "cmu-mocap-iclone-cc-skeleton/All_BVH/subjects/007/007_01.bvh.gz",
    ];
    for file in files {
        let clip = Clip::read(data.join(file)).unwrap();
        let six = bvh::to_string(&clip.skeleton, &clip.motion, &WriteOptions::default());
        let back = bvh::parse(&six).unwrap();
        assert_eq!(back.motion.frame_time(), clip.motion.frame_time(), "{file}");
        for (a, b) in back.motion.values().iter().zip(clip.motion.values()) {
            assert!(
                (a - b).abs() <= 0.5e-6 + 4.0 * f64::EPSILON * b.abs(),
                "{file}: {a} vs {b}"
            );
        }
        assert_eq!(
            bvh::to_string(&back.skeleton, &back.motion, &WriteOptions::default()),
            six
        );
    }
}

/// Debian's `assimp-testmodels` BVH files (BSD-3-Clause, CMU source), installed by `.ci/run`:
/// classic CMU BVH with `Frame Time: .0083333`, and `Boxing_Toes.bvh`, whose `Frames:` is one
/// less than its rows (kept, with a warning).
#[test]
fn assimp_test_models_read_with_the_expected_counts_and_warnings() {
    let dir = std::path::Path::new("/usr/share/assimp/models/BVH");
    if !dir.is_dir() {
        common::skip::<()>(
            "MOTIF_REQUIRE_REFERENCE",
            "assimp-testmodels is not installed",
        );
        return;
    }
    let clip = Clip::read(dir.join("01_01.bvh")).unwrap();
    assert_eq!((clip.skeleton.len(), clip.motion.len()), (31, 2752));
    assert_eq!(
        (clip.motion.frame_time(), nominal_fps(clip.motion.fps())),
        (0.0083333, 120.0)
    );
    assert!(clip.warnings.is_empty());

    let boxing = Clip::read(dir.join("Boxing_Toes.bvh")).unwrap();
    assert_eq!(boxing.motion.len(), 3070);
    assert_eq!(
        boxing.warnings,
        vec![bvh::BvhWarning::FrameCountMismatch {
            line: 128,
            declared: 3069,
            found: 3070
        }]
    );
    let strict = bvh::ParseOptions {
        frame_count: bvh::FrameCountPolicy::Strict,
        ..Default::default()
    };
    let bytes = read_maybe_gzipped(&dir.join("Boxing_Toes.bvh")).unwrap();
    assert!(bvh::parse_with(&bytes, &strict).is_err());
    for file in ["01_01.bvh", "01_03.bvh", "Boxing_Toes.bvh"] {
        let clip = Clip::read(dir.join(file)).unwrap();
        let text = bvh::to_string(
            &clip.skeleton,
            &clip.motion,
            &WriteOptions {
                precision: Precision::Exact,
            },
        );
        let back = bvh::parse(&text).unwrap();
        assert!(
            back.skeleton == clip.skeleton && back.motion == clip.motion,
            "{file}"
        );
    }
}
