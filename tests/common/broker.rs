//! A real MQTT broker for the tests: Debian's mosquitto on a free loopback port.

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A mosquitto broker on a free loopback port, stopped on drop.
pub struct Broker {
    child: Child,
    /// The port it listens on, on 127.0.0.1.
    pub port: u16,
    _dir: tempfile::TempDir,
}

impl Drop for Broker {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Debian's `mosquitto` binary, if installed (`.ci/run` installs it).
fn mosquitto() -> Option<PathBuf> {
    ["/usr/sbin/mosquitto", "/usr/bin/mosquitto"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.is_file())
        .or_else(|| {
            super::skip(
                "MOTIF_REQUIRE_REFERENCE",
                "no mosquitto broker (apt-get install mosquitto mosquitto-clients)",
            )
        })
}

/// A new broker, or `None` (skipped, with the reason printed) when mosquitto is not installed.
pub fn start() -> Option<Broker> {
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    start_on(port)
}

/// [`start`] on `port` (a broker restarted where the last one was).
pub fn start_on(port: u16) -> Option<Broker> {
    let binary = mosquitto()?;
    let dir = tempfile::tempdir().unwrap();
    let conf = dir.path().join("mosquitto.conf");
    std::fs::write(
        &conf,
        // `sys_interval 1`: the broker's client count under `$SYS` is fresh every second,
        // so a test can wait for a client to connect (see [`wait_for_clients`]).
        format!(
            "listener {port} 127.0.0.1\nallow_anonymous true\npersistence false\nsys_interval 1\n"
        ),
    )
    .unwrap();
    let child = Command::new(binary)
        .arg("-c")
        .arg(&conf)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "mosquitto did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    // Retained once: every subscriber gets it first, so it shows when a subscription is live.
    let status = Command::new("mosquitto_pub")
        .args([
            "-h",
            "127.0.0.1",
            "-p",
            &port.to_string(),
            "-t",
            "test/ready",
            "-r",
        ])
        .args(["-m", "ready"])
        .status()
        .unwrap();
    assert!(status.success());
    Some(Broker {
        child,
        port,
        _dir: dir,
    })
}

/// A `mosquitto_sub -v` on `topic` (stopping after `count` messages, the readiness one
/// included, when given), returned once its subscription is in place: the retained
/// `test/ready` message [`start`] published is the first line it prints.
pub fn subscribe(
    broker: &Broker,
    topic: &str,
    count: Option<usize>,
) -> (Child, std::io::BufReader<std::process::ChildStdout>) {
    use std::io::BufRead;
    let port = broker.port.to_string();
    let mut command = Command::new("mosquitto_sub");
    command
        .args(["-h", "127.0.0.1", "-p", &port, "-v", "-W", "60"])
        .args(["-t", "test/ready", "-t", topic]);
    if let Some(n) = count {
        command.args(["-C", &n.to_string()]);
    }
    let mut child = command.stdout(Stdio::piped()).spawn().unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert_eq!(line.trim(), "test/ready ready");
    (child, out)
}

/// Waits until `broker` counts at least `clients` connected clients (the `mosquitto_sub` that
/// reads the count is one of them); fails the test after `deadline`.
pub fn wait_for_clients(broker: &Broker, clients: u64, deadline: Duration) {
    use std::io::BufRead;
    let mut child = Command::new("mosquitto_sub")
        .args(["-h", "127.0.0.1", "-p", &broker.port.to_string()])
        .args(["-t", "$SYS/broker/clients/connected"])
        .args(["-W", &deadline.as_secs().max(1).to_string()])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut seen = Vec::new();
    for line in out.lines() {
        let Ok(line) = line else { break };
        let count: u64 = line.trim().parse().unwrap_or(0);
        seen.push(count);
        if count >= clients {
            let _ = child.kill();
            let _ = child.wait();
            return;
        }
    }
    let _ = child.wait();
    panic!("the broker never counted {clients} clients within {deadline:?}: {seen:?}");
}
