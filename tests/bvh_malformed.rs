//! Malformed BVH: every file in `tests/data/bad/` (made by `make_bad_files.py` there) gives a
//! typed error at the stated line, and nothing panics; a property test mutates valid files and
//! checks the reader never panics and never returns an inconsistent clip.

mod common;

use std::collections::BTreeMap;

use motif::clip::{Clip, ClipError, read_maybe_gzipped};
use motif::codec::bvh::{self, BvhErrorKind, ParseOptions, Precision, WriteOptions};
use proptest::prelude::*;

/// The name of an error kind's variant (`TooDeep` for `TooDeep { max: 256 }`).
fn variant(kind: &BvhErrorKind) -> String {
    format!("{kind:?}")
        .split([' ', '(', '{'])
        .next()
        .unwrap_or_default()
        .to_string()
}

#[test]
fn every_bad_file_gives_its_typed_error_at_its_line() {
    // file → (error variant, line)
    let expected: BTreeMap<&str, (&str, usize)> = [
        ("binary_garbage.bvh", ("Expected", 1)),
        ("channel_count_seven.bvh", ("ChannelCount", 9)),
        ("channel_names_short.bvh", ("TooFewChannelNames", 10)),
        ("deep_nesting.bvh.gz", ("TooDeep", 771)),
        ("duplicate_channel.bvh", ("DuplicateChannel", 9)),
        ("empty.bvh", ("Expected", 1)),
        ("garbage_number.bvh", ("InvalidNumber", 20)),
        ("huge_frame_count.bvh", ("MissingFrames", 17)),
        ("inf_value.bvh", ("NonFinite", 20)),
        ("long_row.bvh", ("RowOverrun", 19)),
        ("missing_brace.bvh", ("Expected", 3)),
        ("missing_frame_time.bvh", ("Expected", 19)),
        ("missing_frames_line.bvh", ("Expected", 18)),
        ("missing_motion.bvh", ("Expected", 16)),
        ("missing_offset.bvh", ("MissingOffset", 13)),
        ("nan_offset.bvh", ("NonFinite", 8)),
        ("nan_value.bvh", ("NonFinite", 19)),
        ("negative_frame_time.bvh", ("FrameTime", 18)),
        ("negative_frames.bvh", ("FrameCountSyntax", 17)),
        ("short_row.bvh", ("RowOverrun", 21)),
        ("truncated_header.bvh", ("Expected", 8)),
        ("truncated_row.bvh", ("TruncatedRow", 20)),
        ("two_end_sites.bvh", ("SecondEndSite", 14)),
        ("unclosed_joint.bvh", ("Expected", 15)),
        ("unknown_channel.bvh", ("UnknownChannel", 9)),
        ("utf16.bvh", ("Utf16", 1)),
        ("zero_frame_time.bvh", ("FrameTime", 18)),
        ("frame_time_1e-9.bvh", ("FrameTimeRange", 18)),
        ("frame_time_1e6.bvh", ("FrameTimeRange", 18)),
        ("frame_time_100.bvh", ("FrameTimeRange", 18)),
    ]
    .into_iter()
    .collect();
    let dir = common::repo().join("tests/data/bad");
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        if name.ends_with(".py") {
            continue;
        }
        let Some(&(kind, line)) = expected.get(name.as_str()) else {
            panic!("{name} is in tests/data/bad but not in this test's table");
        };
        match Clip::read(&path) {
            Err(ClipError::Bvh { error, .. }) => {
                assert_eq!(
                    (variant(&error.kind).as_str(), error.line),
                    (kind, line),
                    "{name}: {error}"
                );
                assert!(error.column >= 1);
            }
            other => panic!("{name}: expected a BVH error, got {other:?}"),
        }
        seen.push(name);
    }
    assert_eq!(
        seen.len(),
        expected.len(),
        "files listed here are missing from the folder"
    );
    assert!(seen.len() >= 15);
}

/// The depth limit is a policy, not a crutch: with it raised, the reader (an explicit stack,
/// no recursion) reads all 10,000 levels, and the writer writes them back.
#[test]
fn ten_thousand_levels_read_without_recursion_when_allowed() {
    let bytes =
        read_maybe_gzipped(&common::repo().join("tests/data/bad/deep_nesting.bvh.gz")).unwrap();
    let options = ParseOptions {
        max_depth: 20_000,
        ..Default::default()
    };
    let parsed = bvh::parse_with(&bytes, &options).unwrap();
    assert_eq!(parsed.skeleton.len(), 10_001);
    assert_eq!(parsed.skeleton.depth(10_000), 10_000);
    let text = bvh::to_string(&parsed.skeleton, &parsed.motion, &WriteOptions::default());
    let back = bvh::parse_with(text.as_bytes(), &options).unwrap();
    assert!(back.skeleton == parsed.skeleton && back.motion == parsed.motion);
}

/// Valid files to mutate: the hand-built FK file and every clip shipped in `replay/`.
fn seeds() -> &'static [Vec<u8>] {
    static SEEDS: std::sync::OnceLock<Vec<Vec<u8>>> = std::sync::OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut files = vec![common::repo().join("tests/data/fk/rotation_orders.bvh")];
        files.extend(common::bvh_files(&common::repo().join("replay")));
        assert!(files.len() >= 5, "expected the replay clips as seeds");
        files
            .iter()
            .map(|p| read_maybe_gzipped(p).unwrap())
            .collect()
    })
}

/// Tokens that stress the grammar when dropped into a valid file.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "\n",
    "\r\n",
    " ",
    "\t",
    "nan",
    "inf",
    "-",
    "e",
    ".",
    "1e999",
    "JOINT x",
    "End Site",
    "CHANNELS 6",
    "CHANNELS 9",
    "OFFSET",
    "MOTION",
    "Frames: 99999999",
    "Frame Time: 0",
    "\u{feff}",
    "\0",
    "é",
    "99999999999999999999",
];

#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, usize),
    Duplicate(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Mutation::Flip(a, b)),
        (any::<usize>(), 1..64usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), 1..200usize).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let at = |a: usize, len: usize| if len == 0 { 0 } else { a % len };
    match *m {
        Mutation::Flip(a, b) if !bytes.is_empty() => {
            let i = at(a, bytes.len());
            bytes[i] = b;
        }
        Mutation::Delete(a, n) => {
            let i = at(a, bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Mutation::Insert(a, t) => {
            let i = at(a, bytes.len() + 1);
            bytes.splice(i..i, TOKENS[t].bytes());
        }
        Mutation::Duplicate(a, n) => {
            let i = at(a, bytes.len());
            let end = (i + n).min(bytes.len());
            let copy = bytes[i..end].to_vec();
            bytes.splice(end..end, copy);
        }
        Mutation::Truncate(a) => bytes.truncate(at(a, bytes.len() + 1)),
        Mutation::Flip(..) => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn mutated_files_never_panic_and_what_reads_is_consistent(
        seed in 0..64usize,
        mutations in proptest::collection::vec(mutation(), 1..6),
    ) {
        let seeds = seeds();
        let mut bytes = seeds[seed % seeds.len()].clone();
        for m in &mutations {
            apply(&mut bytes, m);
        }
        match bvh::parse_bytes(&bytes) {
            Err(error) => {
                prop_assert!(error.line >= 1 && error.column >= 1);
                prop_assert!(!error.to_string().is_empty());
            }
            Ok(parsed) => {
                let channels = parsed.skeleton.channel_count();
                prop_assert_eq!(parsed.motion.channels(), channels);
                prop_assert_eq!(parsed.motion.values().len(), parsed.motion.len() * channels);
                prop_assert!(parsed.motion.values().iter().all(|v| v.is_finite()));
                let exact = WriteOptions { precision: Precision::Exact };
                let text = bvh::to_string(&parsed.skeleton, &parsed.motion, &exact);
                let back = bvh::parse(&text).map_err(|e| TestCaseError::fail(e.to_string()))?;
                prop_assert_eq!(back.skeleton, parsed.skeleton);
                prop_assert_eq!(back.motion, parsed.motion);
            }
        }
    }
}
