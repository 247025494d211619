//! Soak: N performers (default 16) streaming at 120 fps over loopback OSC into `motif run` for
//! S seconds (default 600: ten minutes), sent by up to 8 sender threads (each sends its share
//! of the performers' frames at every frame time). Reports frames sent and received, dropped
//! frames, the time from a frame's arrival to the end of its processing (p50 / p99 / max, from
//! the engine's own counters), the engine's CPU use, its threads, its resident memory before
//! any frame, every 10 s and at the end, and the share of the machine's CPU time that the
//! hypervisor gave other guests (`steal` in /proc/stat), overall and every 10 s: on a shared
//! virtual machine the tail moves with it; and the senders' own CPU, on the same cores.
//! Baseline in the same run: the one-way loopback UDP latency of a datagram of the same size
//! (ping-pong / 2).
//!
//! `cargo bench --bench soak`; `MOTIF_SOAK_SECONDS`, `MOTIF_SOAK_PERFORMERS` and
//! `MOTIF_SOAK_WORKERS` (the engine's `limits.workers`, 0: one per core) change the defaults,
//! and `MOTIF_SOAK_BIN` soaks another build's `motif` with the same senders. Not part of the
//! test suite (it takes ten minutes). Ends with a verdict: no frame dropped or lost, the worst
//! performer's p99 within `MOTIF_SOAK_P99_MS` (default 2 ms up to 16 performers, 5 ms above),
//! the thread count the same at the end as before any frame, and resident memory flat after
//! the first minute (exit status 1 if not).

use std::net::UdpSocket;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use motif::clip::Clip;
use motif::codec::osc::{encode_frame, encode_frame_into};
use motif::transforms::resample;

fn env(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Threads of a process, from /proc.
fn threads(pid: u32) -> usize {
    std::fs::read_dir(format!("/proc/{pid}/task")).map_or(0, |d| d.count())
}

/// (utime + stime in seconds, RSS in KiB) of a process, from /proc.
fn usage(pid: u32) -> (f64, u64) {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    let fields: Vec<&str> = stat
        .rsplit(')')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // Fields 14 and 15 of stat (utime, stime), counted after the ")" that ends the name.
    let cpu = (ticks(11) + ticks(12)) / 100.0;
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let rss = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    (cpu, rss)
}

/// The machine's CPU time so far, from /proc/stat: (stolen by the hypervisor, all), in ticks.
fn machine_ticks() -> (u64, u64) {
    let stat = std::fs::read_to_string("/proc/stat").unwrap_or_default();
    let line = stat.lines().find(|l| l.starts_with("cpu ")).unwrap_or("");
    // user nice system idle iowait irq softirq steal (guest time is counted in user).
    let ticks: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .take(8)
        .filter_map(|v| v.parse().ok())
        .collect();
    (ticks.get(7).copied().unwrap_or(0), ticks.iter().sum())
}

/// Percent of the machine's time stolen between two [`machine_ticks`] readings.
fn steal_percent(from: (u64, u64), to: (u64, u64)) -> f64 {
    100.0 * (to.0 - from.0) as f64 / (to.1 - from.1).max(1) as f64
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// One-way loopback latency of `size`-byte datagrams, microseconds (p50, p99).
fn loopback_baseline(size: usize) -> (f64, f64) {
    let a = UdpSocket::bind("127.0.0.1:0").unwrap();
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    let payload = vec![7u8; size];
    let mut buffer = vec![0u8; size + 16];
    let mut times = Vec::new();
    for _ in 0..5_000 {
        let t = Instant::now();
        a.send_to(&payload, b.local_addr().unwrap()).unwrap();
        let (_, from) = b.recv_from(&mut buffer).unwrap();
        b.send_to(&payload, from).unwrap();
        a.recv_from(&mut buffer).unwrap();
        times.push(t.elapsed().as_secs_f64() * 1e6 / 2.0);
    }
    (percentile(&mut times, 0.5), percentile(&mut times, 0.99))
}

fn main() {
    let seconds = env("MOTIF_SOAK_SECONDS", 600);
    let performers = env("MOTIF_SOAK_PERFORMERS", 16);
    // The engine's worker threads (0, the engine's default: one per core).
    let workers = env("MOTIF_SOAK_WORKERS", 0);
    let fps = 120.0;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let clip = Clip::read(root.join("replay/sessions/walk-run-dash-walk.bvh.gz")).unwrap();
    let motion = resample::resample(&clip.skeleton, &clip.motion, fps).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let events = dir.path().join("events.jsonl");
    let config = dir.path().join("soak.toml");
    std::fs::write(
        &config,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\nfps = 120\n\
             [output]\njsonl = {:?}\n[limits]\nreport_every_s = 0\nmax_performers = {performers}\n\
             workers = {workers}\n",
            root.join("models/default.motif"),
            root.join("replay/bandai/dataset-2_walk_masculine_002.bvh.gz"),
            events
        ),
    )
    .unwrap();
    let port_file = dir.path().join("port");
    // MOTIF_SOAK_BIN: another build's `motif` to soak with the same senders (an A/B run).
    let bin = std::env::var("MOTIF_SOAK_BIN").unwrap_or(env!("CARGO_BIN_EXE_motif").into());
    let mut child = Command::new(bin)
        .args(["run", "--config"])
        .arg(&config)
        .arg("--port-file")
        .arg(&port_file)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let port: u16 = loop {
        if let Some(p) = std::fs::read_to_string(&port_file)
            .ok()
            .and_then(|t| t.trim().parse().ok())
        {
            break p;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let size = encode_frame("performer-00", 0, motion.frame(0), Some(0.0)).len();
    let (base50, base99) = loopback_baseline(size);
    let (cpu0, rss0) = usage(child.id());
    let threads0 = threads(child.id());
    let machine0 = machine_ticks();
    let (senders_cpu0, _) = usage(std::process::id());
    let start = Instant::now();
    let unix = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    let total = (seconds as f64 * fps) as u64;
    let (mut rss_series, mut steal_series): (Vec<u64>, Vec<String>) = (Vec::new(), Vec::new());
    let senders = performers.min(8);
    let sent: u64 = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..senders)
            .map(|s| {
                let motion = &motion;
                scope.spawn(move || {
                    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
                    let to = std::net::SocketAddr::from(([127, 0, 0, 1], port));
                    // One datagram buffer, reused: the senders share the engine's two cores.
                    let mut bytes = Vec::new();
                    let names: Vec<String> = (s..performers)
                        .step_by(senders as usize)
                        .map(|p| format!("performer-{p:02}"))
                        .collect();
                    // Spread the senders over one frame period.
                    let offset = s as f64 / (senders as f64 * fps);
                    for n in 0..total {
                        let t = n as f64 / fps + offset;
                        let due = start + Duration::from_secs_f64(t);
                        let now = Instant::now();
                        if due > now {
                            std::thread::sleep(due - now);
                        }
                        let frame = motion.frame((n % motion.len() as u64) as usize);
                        for name in &names {
                            encode_frame_into(&mut bytes, name, n, frame, Some(unix + t));
                            socket.send_to(&bytes, to).unwrap();
                        }
                    }
                    total * names.len() as u64
                })
            })
            .collect();
        // Resident memory and the time stolen from the machine every 10 s while the senders run.
        let mut machine = machine0;
        while start.elapsed().as_secs_f64() + 10.0 < seconds as f64 {
            std::thread::sleep(Duration::from_secs(10));
            rss_series.push(usage(child.id()).1);
            let now = machine_ticks();
            steal_series.push(format!("{:.0}", steal_percent(machine, now)));
            machine = now;
        }
        handles.into_iter().map(|h| h.join().unwrap()).sum()
    });
    let wall = start.elapsed().as_secs_f64();
    let steal = steal_percent(machine0, machine_ticks());
    let senders_cpu = usage(std::process::id()).0 - senders_cpu0;
    let (cpu1, rss1) = usage(child.id());
    let threads1 = threads(child.id());
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    child.wait().unwrap();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&events)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let counters: Vec<&serde_json::Value> =
        lines.iter().filter(|e| e["event"] == "counters").collect();
    let sum = |key: &str| {
        counters
            .iter()
            .map(|c| c[key].as_u64().unwrap_or(0))
            .sum::<u64>()
    };
    let worst = |key: &str| {
        counters
            .iter()
            .map(|c| c["latency_us"][key].as_u64().unwrap_or(0))
            .max()
            .unwrap_or(0)
    };
    let segments = lines.iter().filter(|e| e["event"] == "segment").count();
    println!(
        "soak: {performers} performers × {fps} fps × {seconds} s over loopback OSC ({size}-byte datagrams)"
    );
    println!(
        "  frames sent {sent}, received {}, dropped in the engine {}",
        sum("received"),
        sum("dropped")
    );
    println!(
        "  lost before the engine (kernel / socket) {}",
        sent.saturating_sub(sum("received") + sum("dropped"))
    );
    println!("  segments {segments}");
    println!(
        "  arrival → processed, worst performer: p50 {} µs, p99 {} µs, max {} µs",
        worst("p50"),
        worst("p99"),
        worst("max")
    );
    println!("  baseline, loopback UDP one way: p50 {base50:.1} µs, p99 {base99:.1} µs");
    println!(
        "  engine CPU {:.1}% of one core over {wall:.1} s",
        100.0 * (cpu1 - cpu0) / wall
    );
    println!(
        "  senders' CPU (this process, on the same cores) {:.1}% of one core",
        100.0 * senders_cpu / wall
    );
    println!(
        "  machine: {steal:.1}% of its CPU time stolen by the hypervisor (every 10 s: {}%)",
        steal_series.join(", ")
    );
    println!("  engine threads: {threads0} before any frame, {threads1} at the end");
    println!("  RSS (KiB): {rss0} before any frame, every 10 s {rss_series:?}, {rss1} at the end");
    // The verdict: nothing dropped or lost, the p99 within its bound, no thread more for the
    // performers, and memory flat once the rings have filled (after 60 s): at most 8 MiB more.
    let settled = rss_series.get(5).copied().unwrap_or(rss1);
    let bound = settled + 8 * 1024;
    let lost = sent.saturating_sub(sum("received"));
    let p99_ms = env("MOTIF_SOAK_P99_MS", if performers <= 16 { 2 } else { 5 });
    let p99 = worst("p99");
    let ok = lost == 0 && rss1 <= bound && p99 <= p99_ms * 1000 && threads1 == threads0;
    println!(
        "  verdict: {} (dropped or lost {lost}; p99 {p99} µs, bound {p99_ms} ms; threads \
         {threads0} → {threads1}; RSS at the end {rss1} KiB, bound {bound} KiB = {settled} at \
         60 s + 8192)",
        if ok { "held" } else { "FAILED" }
    );
    if !ok {
        std::process::exit(1);
    }
}
