//! Files that would take the machine down, through the CLI (issue 24): gzip bombs and
//! absurd `Frame Time:` values. Each failed before its fix (memory without bound, or an
//! abort); `docs/RELIABILITY.md` lists them.

mod common;

use std::io::Write;
use std::process::{Command, Output};

fn motif(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(common::repo())
        .output()
        .unwrap()
}

/// A clip that decompresses to 20 MB of spaces from a few kilobytes, read with the limit at
/// 1 MB: a clear error naming the limit and how to raise it, not memory without bound (an
/// 18 MB bomb reached 3.5 GB before a memory limit stopped it, and the error then said "out
/// of memory"). Under the default limit (1 GiB) the same file reads and fails as the text it
/// is.
#[test]
fn a_gzip_bomb_is_refused_at_the_decompression_limit() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bomb.bvh.gz");
    let mut gz = flate2::write::GzEncoder::new(
        std::fs::File::create(&path).unwrap(),
        flate2::Compression::best(),
    );
    let spaces = vec![b' '; 1 << 20];
    for _ in 0..20 {
        gz.write_all(&spaces).unwrap();
    }
    gz.finish().unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < 100_000);
    let file = path.to_str().unwrap();
    let out = motif(&["inspect", file], &[("MOTIF_MAX_INPUT_BYTES", "1000000")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "bad input: {stderr}");
    assert!(
        stderr.contains("decompresses to more than 1000000 bytes")
            && stderr.contains("MOTIF_MAX_INPUT_BYTES"),
        "{stderr}"
    );
    let out = motif(&["inspect", file], &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(!stderr.contains("decompresses to more"), "{stderr}");
}

/// `Frame Time:` 1e-9 or 1e6 aborted the process (exit 134, "memory allocation of
/// 6779520001056 bytes failed"), and 100 took 12.5 s and 1 GB to answer "walk, old". Now each
/// is a typed error at its line and column, for `inspect` and for `classify`.
#[test]
fn absurd_frame_times_are_an_error_at_their_line() {
    for name in [
        "frame_time_1e-9.bvh",
        "frame_time_1e6.bvh",
        "frame_time_100.bvh",
    ] {
        let file = format!("tests/data/bad/{name}");
        for command in [
            vec!["inspect", file.as_str()],
            vec!["classify", "--model", "models/default.motif", file.as_str()],
        ] {
            let out = motif(&command, &[]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(2),
                "bad input, {command:?}: {stderr}"
            );
            assert!(
                stderr.contains(&format!("{name}:18:")) && stderr.contains("outside 0.0005 to 1 s"),
                "{command:?}: {stderr}"
            );
        }
    }
}
