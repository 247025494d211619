//! Running `motif run` from the integration tests: a config in a temporary folder, the ports
//! it reports, `motif replay` into it, and the events of its JSON-lines file.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::repo;

pub const WALK: &str = "replay/bandai/dataset-2_walk_masculine_002.bvh.gz";

/// How long [`Running::stop`] waits for the engine to exit after SIGTERM.
pub const STOP_DEADLINE: Duration = Duration::from_secs(60);

/// Polls `condition` every 20 ms until it holds; fails the test with `what` if it still does not
/// after `deadline` (generous: it bounds a hang, the benches measure speed).
pub fn wait_until(what: &str, deadline: Duration, mut condition: impl FnMut() -> bool) {
    let end = Instant::now() + deadline;
    while !condition() {
        assert!(Instant::now() < end, "{what}: not within {deadline:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A running `motif run` with its config in a temporary folder.
pub struct Running {
    pub child: Child,
    pub port: u16,
    /// The Vicon port, when the config has a `[vicon]` source.
    pub vicon: Option<u16>,
    /// The WebSocket port, when the config has a `[websocket]` sink.
    pub websocket: Option<u16>,
    pub events: PathBuf,
    _dir: tempfile::TempDir,
}

/// Starts `motif run` with `extra` TOML after the shared settings; waits for its port.
pub fn start(extra: &str) -> Running {
    start_with("", extra)
}

/// [`start`] with `output` lines added to the `[output]` table.
pub fn start_with(output: &str, extra: &str) -> Running {
    launch(output, extra, None)
}

/// [`start`] in a process that may hold at most `open_files` file descriptors.
pub fn start_limited(extra: &str, open_files: u32) -> Running {
    launch("", extra, Some(open_files))
}

fn launch(output: &str, extra: &str, open_files: Option<u32>) -> Running {
    let dir = tempfile::tempdir().unwrap();
    let root = repo();
    let events = dir.path().join("events.jsonl");
    let config = format!(
        "[osc]\nbind = \"127.0.0.1:0\"\n\n[defaults]\nmodel = {:?}\nskeleton = {:?}\nfps = \"auto\"\n\n\
         [output]\njsonl = {:?}\n{output}\n{extra}",
        root.join("models/default.motif"),
        root.join(WALK),
        events,
    );
    let path = dir.path().join("engine.toml");
    std::fs::write(&path, config).unwrap();
    let port_file = dir.path().join("port");
    let mut command = match open_files {
        None => Command::new(env!("CARGO_BIN_EXE_motif")),
        Some(n) => {
            let mut c = Command::new("sh");
            c.args(["-c", &format!("ulimit -n {n} && exec \"$0\" \"$@\"")])
                .arg(env!("CARGO_BIN_EXE_motif"));
            c
        }
    };
    let child = command
        .args(["run", "--config"])
        .arg(&path)
        .arg("--port-file")
        .arg(&port_file)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    let text = loop {
        if let Ok(t) = std::fs::read_to_string(&port_file)
            && t.ends_with('\n')
        {
            break t;
        }
        assert!(Instant::now() < deadline, "motif run did not start");
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut lines = text.lines();
    let port = lines.next().unwrap().parse().unwrap();
    let others: std::collections::HashMap<&str, u16> = lines
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k, v.parse().unwrap()))
        .collect();
    Running {
        child,
        port,
        vicon: others.get("vicon").copied(),
        websocket: others.get("websocket").copied(),
        events,
        _dir: dir,
    }
}

impl Running {
    /// SIGTERM, wait, and the events written. Fails (after killing it) if the engine has not
    /// exited within [`STOP_DEADLINE`]: a generous bound that catches a hang, not a speed.
    pub fn stop(self) -> Vec<Value> {
        self.stop_logged().0
    }

    /// [`Running::stop`], with what the engine wrote on stderr.
    pub fn stop_logged(self) -> (Vec<Value>, String) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        self.finish()
    }

    /// Waits for the engine, stopped by other means, to exit; what [`Running::stop_logged`]
    /// gives.
    pub fn finish(mut self) -> (Vec<Value>, String) {
        let deadline = Instant::now() + STOP_DEADLINE;
        while self.child.try_wait().unwrap().is_none() {
            if Instant::now() >= deadline {
                let _ = self.child.kill();
                panic!("motif run did not stop within {STOP_DEADLINE:?} of SIGTERM");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut log = String::new();
        if let Some(mut stderr) = self.child.stderr.take() {
            std::io::Read::read_to_string(&mut stderr, &mut log).unwrap();
        }
        let status = self.child.wait().unwrap();
        assert!(status.success(), "motif run: {log}");
        let events = std::fs::read_to_string(&self.events)
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        (events, log)
    }
}

/// A test that fails before [`Running::stop`] leaves no engine behind (it would hold the
/// test runner's output open).
impl Drop for Running {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

pub fn of<'a>(events: &'a [Value], kind: &str, performer: &str) -> Vec<&'a Value> {
    events
        .iter()
        .filter(|e| e["event"] == kind && e["performer"] == performer)
        .collect()
}

/// Checks that `performer` gave exactly one segment, a masculine walk, and received `frames`
/// frames; returns the segment.
pub fn one_masculine_walk<'a>(events: &'a [Value], performer: &str, frames: usize) -> &'a Value {
    let segments = of(events, "segment", performer);
    assert_eq!(segments.len(), 1, "{events:?}");
    assert_eq!(segments[0]["action"], "walk");
    assert_eq!(segments[0]["style"], "masculine");
    let c = of(events, "counters", performer)[0];
    assert_eq!(c["received"].as_u64(), Some(frames as u64), "{c}");
    segments[0]
}

/// The `source` event's count of rejections for `reason` (0 when none).
pub fn rejected(events: &[Value], reason: &str) -> u64 {
    let source = events.iter().find(|e| e["event"] == "source").unwrap();
    source["rejected"][reason].as_u64().unwrap_or(0)
}

pub fn replay(port: u16, file: &Path, extra: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_motif"))
        .arg("replay")
        .arg(file)
        .args(extra)
        .args(["--to", &format!("127.0.0.1:{port}")])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A plain HTTP/1.1 GET to 127.0.0.1:`port`: the whole response, status line and headers
/// included.
pub fn http_get(port: u16, path: &str) -> String {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    std::io::Write::write_all(
        &mut stream,
        format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").as_bytes(),
    )
    .unwrap();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut stream, &mut text).unwrap();
    text
}

/// The walk as Vicon Tracker packets: one object per joint, global rotations and positions
/// from forward kinematics, in Tracker's layout.
pub struct ViconWalk {
    pub clip: motif::clip::Clip,
    fk: motif::skeleton::kinematics::ForwardKinematics,
    pose: motif::skeleton::kinematics::Pose,
}

impl ViconWalk {
    pub fn new() -> ViconWalk {
        let clip = motif::clip::Clip::read(super::repo().join(WALK)).unwrap();
        let fk = motif::skeleton::kinematics::ForwardKinematics::new(&clip.skeleton);
        let pose = fk.new_pose();
        ViconWalk { clip, fk, pose }
    }

    /// The packet of the walk's frame `t`, numbered `number`.
    pub fn packet(&mut self, t: usize, number: u32) -> Vec<u8> {
        use motif::codec::vicon::{ViconObject, encode};
        use motif::skeleton::Axis;
        self.fk.solve(self.clip.motion.frame(t), &mut self.pose);
        let objects = self
            .clip
            .skeleton
            .joints()
            .iter()
            .enumerate()
            .map(|(i, j)| ViconObject {
                id: i as u8,
                name: j.name.as_bytes(),
                translation_mm: (self.pose.positions[i] * 10.0).into(),
                rotation_rad: motif::skeleton::euler::from_matrix(
                    &[Axis::X, Axis::Y, Axis::Z],
                    &self.pose.rotations[i],
                )
                .map(f64::to_radians),
            })
            .collect::<Vec<_>>();
        encode(number, &objects)
    }
}
