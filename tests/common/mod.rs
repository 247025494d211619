//! Helpers shared by the integration tests: where the real data and reference tools are, and
//! how a test skips (with a printed reason) when they are absent.
//!
//! Outside CI a test whose data is missing prints `skipped: …` and passes. CI sets
//! `MOTIF_REQUIRE_DATA=1` and `MOTIF_REQUIRE_REFERENCE=1` (see `.ci/run`), which turn those
//! skips into failures, so a broken CI setup cannot pass by skipping.

#![allow(dead_code)]

pub mod broker;
pub mod engine;
pub mod features;
pub mod figures;
pub mod held_out;
pub mod target;
pub mod verdicts;

use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn required(var: &str) -> bool {
    std::env::var(var).is_ok_and(|v| v == "1")
}

/// Skips (returns `None` after printing why) or, when `require_var` is set, fails.
pub fn skip<T>(require_var: &str, reason: &str) -> Option<T> {
    if required(require_var) {
        panic!("{reason}, and {require_var}=1 says it must be there");
    }
    println!("skipped: {reason}");
    eprintln!("skipped: {reason}");
    None
}

/// `../shared/data` (or `$MOTIF_SHARED_DATA`), if it exists.
pub fn shared_data() -> Option<PathBuf> {
    let dir = std::env::var_os("MOTIF_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("../shared/data"));
    if dir.join("MANIFEST.md").is_file() {
        Some(dir)
    } else {
        skip(
            "MOTIF_REQUIRE_DATA",
            &format!("no shared data at {}", dir.display()),
        )
    }
}

/// Every `.bvh.gz` / `.bvh` file under `dir`, sorted.
pub fn bvh_files(dir: &Path) -> Vec<PathBuf> {
    let schemes = motif::dataset::labels::LabelSchemes::builtin();
    motif::dataset::scan(dir, &schemes)
        .expect("shared data is listable")
        .into_iter()
        .map(|e| e.path)
        .filter(|p| motif::clip::acclaim::kind_of(p) == motif::clip::acclaim::FileKind::Bvh)
        .collect()
}

/// The Python interpreter of the reference venv (`$MOTIF_REFERENCE_PYTHON`, else
/// `.venv-reference/bin/python`), if it exists.
pub fn reference_python() -> Option<PathBuf> {
    let python = std::env::var_os("MOTIF_REFERENCE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join(".venv-reference/bin/python"));
    if python.is_file() {
        Some(python)
    } else {
        skip(
            "MOTIF_REQUIRE_REFERENCE",
            &format!(
                "no reference Python at {} (create it with tests/reference/setup.sh)",
                python.display()
            ),
        )
    }
}

/// Runs `f` over `items` on every core, collecting results in order.
pub fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let chunk = items.len().div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| scope.spawn(|| part.iter().map(&f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker panicked"))
            .collect()
    })
}

/// Runs the `motif` binary from the repository root; fails the test (with its stderr) if it
/// does not exit 0, and returns its standard output.
pub fn motif_stdout(args: &[&str]) -> Vec<u8> {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("the motif binary runs");
    assert!(
        out.status.success(),
        "motif {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// [`motif_stdout`]'s JSON lines.
pub fn motif_json_lines(args: &[&str]) -> Vec<serde_json::Value> {
    String::from_utf8(motif_stdout(args))
        .expect("motif prints UTF-8")
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

/// The shipped masculine walk with the arms' swing doubled (every arm rotation twice as far
/// from its first-frame angle): still a walk, in a style unlike any style model's training clips.
pub fn walk_with_doubled_arm_swing() -> motif::clip::Clip {
    let clip =
        motif::clip::Clip::read(repo().join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"))
            .expect("the shipped walk reads");
    let arms: Vec<usize> = ["Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L"]
        .iter()
        .chain(&["Shoulder_R", "UpperArm_R", "LowerArm_R", "Hand_R"])
        .flat_map(|name| {
            let joint = clip.skeleton.find(name).expect("a Bandai arm joint");
            clip.skeleton.joints()[joint].channel_range()
        })
        .collect();
    let width = clip.motion.channels();
    let first = clip.motion.frame(0).to_vec();
    let mut values = clip.motion.values().to_vec();
    for frame in values.chunks_exact_mut(width) {
        for &c in &arms {
            frame[c] = first[c] + 2.0 * (frame[c] - first[c]);
        }
    }
    motif::clip::Clip {
        motion: motif::frame::Motion::new(clip.motion.frame_time(), width, values)
            .expect("same shape"),
        ..clip
    }
}

/// `motion` with seeded Gaussian jitter of `sigma` (degrees, centimetres) on every channel that
/// moves: what a live capture adds to the cleaned Bandai takes. Channels that never change (the
/// Bandai skeleton's zero root, the bone offsets) carry no measurement, so no jitter either.
pub fn jittered(motion: &motif::frame::Motion, sigma: f64, seed: u64) -> motif::frame::Motion {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let channels = motion.channels();
    let moves: Vec<bool> = (0..channels)
        .map(|c| {
            let first = motion.frame(0)[c];
            motion.frames().any(|f| (f[c] - first).abs() > 1e-9)
        })
        .collect();
    let mut values = motion.values().to_vec();
    for (k, v) in values.iter_mut().enumerate() {
        if moves[k % channels] {
            // Box-Muller.
            let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
            *v += sigma * (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        }
    }
    motif::frame::Motion::new(motion.frame_time(), channels, values).unwrap()
}

/// The median of `v` (sorted in place); NaN when empty.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}
