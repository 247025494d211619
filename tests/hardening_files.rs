//! Files that would take the machine down, through the CLI (issue 24): gzip bombs, absurd
//! `Frame Time:` values, and huge files read whole before any check. Each failed before its
//! fix (memory without bound, or an abort); `docs/RELIABILITY.md` lists them.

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
/// of memory"). Under the default limit (1 GiB) the same file fails for what it is: a line
/// of spaces longer than any clip's.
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
    assert!(
        stderr.contains("bomb.bvh.gz:1: a line longer than"),
        "{stderr}"
    );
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

/// `motif` in a process that may map at most `kib` KiB of memory.
fn motif_within(kib: u64, args: &[&str]) -> Output {
    Command::new("sh")
        .args(["-c", &format!("ulimit -v {kib} && exec \"$0\" \"$@\"")])
        .arg(env!("CARGO_BIN_EXE_motif"))
        .args(args)
        .current_dir(common::repo())
        .output()
        .unwrap()
}

/// A 2 GiB model file of zeros (sparse: it takes no disk), a 2 GiB BVH whose first line never
/// ends, and a BVH whose hierarchy is fine but whose first frame is a 1 GiB line: before, each
/// was read whole before any check (about 1.05 GB resident for 1 GB; here, allowed 1.5 GB of
/// memory, the 2 GiB files aborted the process). Now the model's header is read first (24
/// bytes), and a clip is read in 1 MiB pieces that stop at the first line over 8 MiB: a typed
/// error, exit 2, within the same memory.
#[test]
fn huge_files_are_refused_before_they_are_read_whole() {
    let dir = tempfile::tempdir().unwrap();
    let sparse = |name: &str, head: &[u8], len: u64| {
        let path = dir.path().join(name);
        let mut file = std::fs::File::create(&path).unwrap();
        file.write_all(head).unwrap();
        file.set_len(len).unwrap();
        path.to_str().unwrap().to_string()
    };
    let model = sparse("zeros.motif", b"", 2 << 30);
    let line = sparse("zeros.bvh", b"", 2 << 30);
    let header = std::fs::read_to_string(common::repo().join("tests/data/bad/frame_time_100.bvh"))
        .unwrap()
        .replace("Frame Time: 100", "Frame Time: 0.0333333");
    let cut = header.find("1 90").unwrap();
    let frame = sparse("one_huge_frame.bvh", &header.as_bytes()[..cut], 1 << 30);
    let cases = [
        (
            vec!["classify", "--model", model.as_str(), common::engine::WALK],
            "not a motif model file".to_string(),
        ),
        (
            vec!["model", "show", model.as_str()],
            "not a motif model file".into(),
        ),
        (
            vec!["inspect", line.as_str()],
            "zeros.bvh:1: a line longer than 8388608 bytes".into(),
        ),
        (
            vec!["inspect", frame.as_str()],
            "one_huge_frame.bvh:19: a line longer than 8388608 bytes".into(),
        ),
    ];
    for (args, said) in cases {
        let out = motif_within(1_500_000, &args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(&said), "{args:?}: {stderr}");
    }
}
