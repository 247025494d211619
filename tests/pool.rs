//! Performers on the worker pool, through `motif run` on real sockets: the engine's thread count
//! does not grow with its performers, and each performer's frames are still processed in order
//! (every performer sent the same walk, interleaved with the others, and each gives the events
//! a performer alone gives).

mod common;

use common::engine::{WALK, of, start, wait_until};

use std::net::UdpSocket;
use std::time::Duration;

use motif::clip::Clip;
use motif::codec::osc::encode_frame;
use serde_json::Value;

/// Threads of process `pid`, from /proc (None where there is no /proc).
fn threads(pid: u32) -> Option<usize> {
    Some(std::fs::read_dir(format!("/proc/{pid}/task")).ok()?.count())
}

/// Sends the walk (at its 30 fps, with timetags) as `performers` performers, frame by frame in
/// turn, paced so the socket's buffer never overflows.
fn send(port: u16, performers: usize) {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    for (n, frame) in clip.motion.frames().enumerate() {
        for p in 0..performers {
            let bytes = encode_frame(&format!("p{p:02}"), n as u64, frame, Some(n as f64 / 30.0));
            socket.send_to(&bytes, ("127.0.0.1", port)).unwrap();
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// The engine's threads once `performers` performers are running, and its events.
fn run(performers: usize) -> Option<(usize, Vec<Value>)> {
    let engine = start("[limits]\nworkers = 2\nmax_performers = 64\n");
    let pid = engine.child.id();
    threads(pid)?;
    send(engine.port, performers);
    // Every performer has been created, and is scoring its walk, once each has sent an onset.
    wait_until(
        "an onset from every performer",
        Duration::from_secs(60),
        || {
            std::fs::read_to_string(&engine.events)
                .map(|t| t.matches("\"event\":\"onset\"").count() >= performers)
                .unwrap_or(false)
        },
    );
    let count = threads(pid)?;
    Some((count, engine.stop()))
}

/// What a performer's events say, without its name and timing.
fn summary(events: &[Value], performer: &str) -> Vec<String> {
    let mut lines = Vec::new();
    for kind in ["onset", "segment"] {
        for e in of(events, kind, performer) {
            lines.push(format!(
                "{kind} {} {} {} {}",
                e["action"], e["style"], e["start_frame"], e["end_frame"]
            ));
        }
    }
    let c = of(events, "counters", performer)[0];
    lines.push(format!(
        "received {} dropped {}",
        c["received"], c["dropped"]
    ));
    lines
}

#[test]
fn threads_do_not_grow_with_performers_and_each_performers_frames_stay_in_order() {
    let Some((few_threads, few)) = run(2) else {
        println!("skipped: no /proc to count threads");
        return;
    };
    let (many_threads, many) = run(40).expect("/proc was there a moment ago");
    assert_eq!(
        few_threads, many_threads,
        "threads with 2 performers and with 40 differ"
    );
    let alone = summary(&few, "p00");
    assert!(
        alone.iter().any(|l| l.starts_with("segment \"walk\"")),
        "{alone:?}"
    );
    assert!(
        alone.contains(&"received 215 dropped 0".to_string()),
        "{alone:?}"
    );
    for p in 0..40 {
        let name = format!("p{p:02}");
        assert_eq!(summary(&many, &name), alone, "performer {name}");
    }
}
