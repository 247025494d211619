//! Faults outside the engine while a session streams, on real sockets: the MQTT broker going
//! away and coming back, and the OSC socket failing to receive. The faults of the stream itself
//! are `tests/faults.rs`.

mod common;

use std::net::UdpSocket;
use std::time::Duration;

use common::engine::{WALK, of, start};
use motif::clip::Clip;
use motif::codec::osc::encode_frame;
use serde_json::Value;

const SESSION: &str = "replay/sessions/walk-run-dash-walk.bvh.gz";

fn count(c: &Value, key: &str) -> u64 {
    c[key].as_u64().unwrap_or_else(|| panic!("{key} in {c}"))
}

/// The MQTT broker goes away and a new one comes up on its port: the engine keeps scoring
/// (every event in the JSON lines), reconnects (it retries once a second), and the segment
/// decided after the restart reaches a subscriber of the new broker.
#[test]
fn a_broker_that_goes_away_and_comes_back_gets_the_later_segment() {
    let Some(first) = common::broker::start() else {
        return;
    };
    let port = first.port;
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let n = clip.motion.len() as u64;
    let engine = start(&format!(
        "[[performers]]\nname = \"p\"\nfps = 30\n\n[mqtt]\nbroker = \"127.0.0.1:{port}\"\n"
    ));
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let send = |number: u64, t: u64| {
        let bytes = encode_frame("p", number, clip.motion.frame(t as usize), None);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
        std::thread::sleep(Duration::from_micros(500));
    };
    // The first walk, then a frame far on: the gap decides the first walk's segment.
    for t in 0..n {
        send(t, t);
    }
    let later = n + 1_000;
    send(later, 0);
    common::engine::wait_until("the first walk's segment", Duration::from_secs(30), || {
        std::fs::read_to_string(&engine.events).is_ok_and(|t| t.contains(r#""event":"segment""#))
    });
    drop(first);
    // A new broker on the same port, and a subscriber there for the next segment.
    let second = common::broker::start_on(port).unwrap();
    let (mut sub, mut out) = common::broker::subscribe(&second, "motif/p/segment", Some(2));
    // The engine retries once a second: wait until it is back (it, the subscriber and the
    // count's reader make three clients).
    common::broker::wait_for_clients(&second, 3, Duration::from_secs(30));
    for t in 1..n {
        send(later + t, t);
    }
    let events = engine.stop();
    let segments = of(&events, "segment", "p");
    assert_eq!(segments.len(), 2, "{segments:?}");
    let mut line = String::new();
    std::io::BufRead::read_line(&mut out, &mut line).unwrap();
    assert!(sub.wait().unwrap().success());
    let (topic, payload) = line.trim().split_once(' ').unwrap();
    assert_eq!(topic, "motif/p/segment");
    let got: Value = serde_json::from_str(payload).unwrap();
    assert_eq!(&got, segments[1]);
    assert!(count(&got, "start_frame") >= later, "{got}");
}

/// Runs an in-process engine for `config` over `socket` on its own thread until `stop` fires;
/// returns the thread, which gives the report and the events written.
fn in_process(
    config: &str,
    socket: std::net::UdpSocket,
    stop: tokio::sync::oneshot::Receiver<()>,
) -> (
    std::sync::Arc<motif::sinks::ws::Metrics>,
    std::thread::JoinHandle<(motif::engine::Report, Vec<Value>)>,
) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("engine.toml");
    let events = dir.path().join("events.jsonl");
    let root = common::repo();
    let text = format!(
        "[osc]\nbind = \"127.0.0.1:0\"\n\n[defaults]\nmodel = {:?}\nskeleton = {:?}\nfps = \"auto\"\n\n\
         [output]\njsonl = {events:?}\n\n{config}",
        root.join("models/default.motif"),
        root.join(WALK),
    );
    std::fs::write(&path, text).unwrap();
    let config = motif::engine::config::EngineConfig::load(&path).unwrap();
    let out = std::io::BufWriter::new(std::fs::File::create(&events).unwrap());
    let engine = motif::engine::Engine::new(config, Box::new(out)).unwrap();
    let metrics = engine.metrics();
    let thread = std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        socket.set_nonblocking(true).unwrap();
        let sockets = motif::engine::run::Sockets {
            osc: socket,
            vicon: None,
            web: None,
        };
        let report = runtime
            .block_on(motif::engine::run::run(engine, sockets, async {
                let _ = stop.await;
            }))
            .unwrap();
        let lines = std::fs::read_to_string(&events).unwrap();
        drop(dir);
        let events = lines.lines().map(|l| serde_json::from_str(l).unwrap());
        (report, events.collect())
    });
    (metrics, thread)
}

/// Waits up to 10 s for `counter` to reach `value`.
fn wait_for(counter: &std::sync::atomic::AtomicU64, value: u64, what: &str) {
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    while counter.load(std::sync::atomic::Ordering::Relaxed) < value {
        assert!(
            std::time::Instant::now() < deadline,
            "{what}: {} of {value}",
            counter.load(std::sync::atomic::Ordering::Relaxed)
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// The engine's OSC socket fails to receive, again and again, while a session streams: real
/// kernel errors, not injected ones. With `IP_RECVERR` set, the ICMP "port unreachable" that
/// comes back for a datagram sent from the socket to a closed port makes its next receive
/// fail with `ECONNREFUSED`. Every error is counted, and the stream around them gives the
/// same segments as the same datagrams handed straight to an engine: no frame is lost.
#[cfg(target_os = "linux")]
#[test]
fn receive_errors_on_the_source_socket_are_counted_and_lose_no_frame() {
    use std::os::fd::AsRawFd;
    let clip = Clip::read(common::repo().join(SESSION)).unwrap();
    let n = clip.motion.len();
    let config = "[[performers]]\nname = \"p\"\nfps = 30\n";
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let one: libc::c_int = 1;
    // SAFETY: the descriptor is open for the call, and the option value is a live c_int of
    // the length given.
    let set = unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::IPPROTO_IP,
            libc::IP_RECVERR,
            (&one as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    assert_eq!(set, 0, "IP_RECVERR: {}", std::io::Error::last_os_error());
    let address = socket.local_addr().unwrap();
    let prober = socket.try_clone().unwrap();
    let closed = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel();
    let (metrics, engine) = in_process(config, socket, stopped);
    let sender = UdpSocket::bind("127.0.0.1:0").unwrap();
    let datagrams: Vec<Vec<u8>> = (0..n)
        .map(|t| encode_frame("p", t as u64, clip.motion.frame(t), None))
        .collect();
    let mut probes = 0;
    for (t, bytes) in datagrams.iter().enumerate() {
        // Bursts of errors: one every 7 frames, and 100 in a row (past the back-off's
        // threshold) a third of the way in.
        let burst = if t == n / 3 {
            100
        } else {
            usize::from(t % 7 == 3)
        };
        for _ in 0..burst {
            prober.send_to(b"probe", closed).unwrap();
            probes += 1;
            // Each error is taken by the engine's next receive before the next probe, so
            // none is folded into another (the socket holds one pending error).
            wait_for(&metrics.source_errors, probes, "receive errors");
        }
        sender.send_to(bytes, address).unwrap();
        std::thread::sleep(Duration::from_micros(300));
    }
    wait_for(&metrics.frames, n as u64, "frames routed");
    stop.send(()).unwrap();
    let (report, events) = engine.join().unwrap();
    assert_eq!(report.source_errors, probes, "{report:?}");
    assert_eq!((report.datagrams, report.frames), (n as u64, n as u64));
    assert!(report.rejected.is_empty(), "{report:?}");
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    assert_eq!(source["source_errors"].as_u64(), Some(probes), "{source}");
    let text = metrics.prometheus(0);
    assert!(
        text.contains(&format!("\nmotif_source_errors_total {probes}\n")),
        "{text}"
    );

    // The same datagrams, straight into an engine with no socket in the way.
    let quiet = UdpSocket::bind("127.0.0.1:0").unwrap();
    let quiet_address = quiet.local_addr().unwrap();
    let (stop, stopped) = tokio::sync::oneshot::channel();
    let (metrics, engine) = in_process(config, quiet, stopped);
    for bytes in &datagrams {
        sender.send_to(bytes, quiet_address).unwrap();
        std::thread::sleep(Duration::from_micros(300));
    }
    wait_for(&metrics.frames, n as u64, "frames routed (no errors)");
    stop.send(()).unwrap();
    let (clean, clean_events) = engine.join().unwrap();
    assert_eq!(clean.source_errors, 0);
    let key = |events: &[Value]| -> Vec<String> {
        of(events, "segment", "p")
            .iter()
            .map(|s| {
                format!(
                    "{} {} {}-{} {}",
                    s["action"], s["style"], s["start_frame"], s["end_frame"], s["confidence"]
                )
            })
            .collect()
    };
    let (found, expected) = (key(&events), key(&clean_events));
    assert_eq!(expected.len(), 3, "{expected:?}");
    assert_eq!(found, expected);
    let c = of(&events, "counters", "p")[0];
    assert_eq!(count(c, "received"), n as u64, "{c}");
    assert_eq!(count(c, "dropped"), 0, "{c}");
}
