//! The monitor page and the report's plots in real browsers: Debian's Chromium driven by
//! Playwright, and Debian's Firefox ESR driven by Puppeteer over WebDriver BiDi
//! (`tests/browser/check.mjs`; `.ci/run` installs them all). Skipped with a printed reason when
//! one is missing, unless `MOTIF_REQUIRE_BROWSER=1`. Screenshots are left in `target/browser/`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// A browser `check.mjs` can drive.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Browser {
    Chromium,
    Firefox,
}

impl Browser {
    fn name(self) -> &'static str {
        match self {
            Browser::Chromium => "chromium",
            Browser::Firefox => "firefox",
        }
    }
}

/// The script, when the browser, node and its driver are here; else why not.
fn browser(kind: Browser) -> Option<PathBuf> {
    let (variable, default, driver) = match kind {
        Browser::Chromium => ("CHROMIUM", "/usr/bin/chromium", "playwright-core"),
        Browser::Firefox => ("FIREFOX", "/usr/bin/firefox-esr", "puppeteer-core"),
    };
    let executable =
        std::env::var_os(variable).map_or_else(|| PathBuf::from(default), PathBuf::from);
    let script = common::repo().join("tests/browser/check.mjs");
    let node = Command::new("node").arg("--version").output();
    let missing = if !executable.is_file() {
        format!("no {} at {}", kind.name(), executable.display())
    } else if !node.is_ok_and(|o| o.status.success()) {
        "no node on PATH".to_string()
    } else if !common::repo()
        .join("tests/browser/node_modules")
        .join(driver)
        .is_dir()
    {
        format!("no {driver} in tests/browser (npm ci --prefix tests/browser)")
    } else {
        return Some(script);
    };
    common::skip("MOTIF_REQUIRE_BROWSER", &missing)
}

/// Runs `check.mjs` with `args` in `kind`; its JSON report.
fn check(script: &Path, kind: Browser, args: &[&str]) -> Value {
    check_until(script, kind, args, "")
}

/// [`check`], the monitor watched until every action of `until` (comma-separated) has a
/// decided segment on the timeline.
fn check_until(script: &Path, kind: Browser, args: &[&str], until: &str) -> Value {
    let out = Command::new("node")
        .arg(script)
        .args(args)
        .env("BROWSER", kind.name())
        .env("MONITOR_UNTIL", until)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "check.mjs {args:?}: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn shots() -> PathBuf {
    let dir = common::repo().join("target/browser");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `motif demo --monitor` on a free port, killed when dropped.
struct Demo(Child);

impl Drop for Demo {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The demo's engine config in `dir`: the default model and skeleton, likelihoods every 12
/// frames, the WebSocket on a free port, JSON lines in `dir`, then `extra`.
/// The demo's engine config, `extra` appended. Silence is 5 s here, not 0.5: the demo
/// replays in real time on a machine shared with the browser, and a stall of its sender must
/// not settle a segment the page is waiting for.
fn demo_config(dir: &Path, extra: &str) -> PathBuf {
    let root = common::repo();
    let config = dir.join("demo.toml");
    std::fs::write(
        &config,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n\n[defaults]\nmodel = {:?}\nskeleton = {:?}\n\
             fps = \"auto\"\n\n[output]\njsonl = {:?}\nlikelihoods_every = 12\n\n\
             [websocket]\nbind = \"127.0.0.1:0\"\n\n\
             [limits]\nsilence_s = 5.0\nperformer_idle_s = 60.0\n\n{extra}",
            root.join("models/default.motif"),
            root.join(common::engine::WALK),
            dir.join("events.jsonl"),
        ),
    )
    .unwrap();
    config
}

fn demo(config: &Path, port_file: &Path, extra: &[&str]) -> (Demo, u16) {
    let child = Command::new(env!("CARGO_BIN_EXE_motif"))
        .args(["demo", "--monitor", "127.0.0.1:0", "--loop", "--config"])
        .arg(config)
        .args(extra)
        .arg("--port-file")
        .arg(port_file)
        .current_dir(common::repo())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let child = Demo(child);
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        if let Ok(t) = std::fs::read_to_string(port_file)
            && let Ok(port) = t.trim().parse()
        {
            return (child, port);
        }
        assert!(Instant::now() < deadline, "motif demo did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The demo session with live re-stylisation on, watched in the browser: the walk and then
/// the run appear on the timeline as decided segments with their styles, the likelihood bars
/// move (walk leads, then run does), dragging across the figure turns it, the figure is drawn from `pose` events, and a style request
/// from the page's form is answered and brings restyled poses.
#[test]
fn the_monitor_shows_the_demo_and_takes_a_style_request_in_chromium() {
    monitor_in(Browser::Chromium);
}

/// The same in Firefox.
#[test]
fn the_monitor_shows_the_demo_and_takes_a_style_request_in_firefox() {
    monitor_in(Browser::Firefox);
}

fn monitor_in(kind: Browser) {
    let Some(script) = browser(kind) else { return };
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path(), "[restyle]\n");
    let (_demo, port) = demo(&config, &dir.path().join("port"), &[]);
    let shot = shots().join(format!("monitor-{}.png", kind.name()));
    let request = r#"{"from":"masculine","to":"feminine","weight":1}"#;
    // The demo loops walk, run, walk; the browser connects somewhere in the loop, so it is
    // watched until it has shown a decided walk and a decided run (whatever came first).
    let seen = check_until(
        &script,
        kind,
        &[
            "monitor",
            &format!("http://127.0.0.1:{port}/"),
            shot.to_str().unwrap(),
            request,
        ],
        "walk,run",
    );
    println!("{seen}");
    assert_eq!(seen["errors"], serde_json::json!([]), "{seen}");
    assert_eq!(seen["connection"], "open");
    let segments = seen["segments"].as_array().unwrap();
    let actions: Vec<&str> = segments
        .iter()
        .filter_map(|s| s["action"].as_str())
        .collect();
    // Consecutive decided segments of the looped session: both actions, never two runs in a row.
    assert!(
        actions.contains(&"walk") && actions.contains(&"run"),
        "{seen}"
    );
    assert!(!actions.windows(2).any(|w| w == ["run", "run"]), "{seen}");
    for s in segments {
        assert!(s["style"].is_string(), "{s}");
        assert!(s["width"].as_f64().unwrap() > 10.0, "{s} in {segments:?}");
        // The demo's walk and run are like their styles' training clips: shown plainly.
        assert!(s["style_familiarity"].as_f64().unwrap() >= 0.01, "{s}");
        assert_eq!(s["unfamiliar"], false, "{s}");
    }
    // The bars as sampled: walk leads, and run leads (in whichever order the loop gave them).
    let samples = seen["samples"].as_array().unwrap();
    let leads = |s: &Value, class: &str| s[class].as_f64().is_some_and(|p| p > 0.5);
    let walk = samples.iter().position(|s| leads(s, "walk"));
    let run = samples.iter().position(|s| leads(s, "run"));
    assert!(
        walk.is_some() && run.is_some(),
        "the bars did not show both walk and run: {samples:?}"
    );
    assert!(!leads(&samples[run.unwrap()], "walk"));
    assert!(seen["poses"].as_u64().unwrap() > 10, "{seen}");
    let received: u64 = seen["counters"]["received"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(received > 100, "{seen}");
    // At least the run's onset (the page may connect after the first walk's).
    let onsets: u64 = seen["counters"]["onsets"]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    assert!(onsets >= 1, "{seen}");
    assert_eq!(seen["restyle_shown"], true);
    // Dragging 100 px across the figure turns it by 1 radian.
    let turned = seen["yaw_after"].as_f64().unwrap() - seen["yaw_before"].as_f64().unwrap();
    assert!((turned - 1.0).abs() < 0.05, "{seen}");
    assert_eq!(seen["answer"], "masculine → feminine at 1", "{seen}");
    assert!(seen["restyled_poses"].as_u64().unwrap() > 5, "{seen}");
    assert!(shot.is_file());
}

/// A session of the shipped tired run after 4 s held still in its first pose (`motif demo
/// --session`, looped): the segmenter takes the run's first second for a run, then a walk, then
/// a run again, so every pass cancels two onsets (the first pass before the page has connected,
/// perhaps), and the page counts them and shows the runs decided.
#[test]
fn the_monitor_counts_a_cancelled_onset_in_chromium() {
    let Some(script) = browser(Browser::Chromium) else {
        return;
    };
    let run = motif::clip::Clip::read(
        common::repo().join("replay/bandai/dataset-1_run_tired_001.bvh.gz"),
    )
    .unwrap();
    let motion = &run.motion;
    let hold = (4.0 * motion.fps()).round() as usize;
    let mut values: Vec<f64> = motion
        .frame(0)
        .iter()
        .copied()
        .cycle()
        .take(hold * motion.channels())
        .collect();
    values.extend_from_slice(motion.values());
    let held = motif::clip::Clip {
        skeleton: run.skeleton.clone(),
        motion: motif::frame::Motion::new(motion.frame_time(), motion.channels(), values).unwrap(),
        source: None,
        warnings: Vec::new(),
    };
    let seen = watch_session(&script, &held, "cancel");
    let actions: Vec<&str> = seen["segments"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["action"].as_str())
        .collect();
    assert_eq!(actions, ["run", "run"], "{seen}");
    let count = |key: &str| -> u64 { seen["counters"][key].as_str().unwrap().parse().unwrap() };
    assert!(count("cancelled") >= 1, "{seen}");
    assert!(count("onsets") > count("cancelled"), "{seen}");
}

/// A session of the shipped walk with its arm swing doubled (looped): the page shows each walk
/// segment's style dashed and with a question mark, because its familiarity is below 1%; the
/// demo session's segments (the test above) are shown plainly.
#[test]
fn the_monitor_marks_a_style_unlike_its_training_clips_in_chromium() {
    let Some(script) = browser(Browser::Chromium) else {
        return;
    };
    let seen = watch_session(
        &script,
        &common::walk_with_doubled_arm_swing(),
        "unfamiliar",
    );
    let segments = seen["segments"].as_array().unwrap();
    assert!(segments.len() >= 2, "{seen}");
    for s in segments {
        assert_eq!(s["action"], "walk", "{s}");
        assert!(s["style_familiarity"].as_f64().unwrap() < 0.01, "{s}");
        assert_eq!(s["unfamiliar"], true, "{s}");
        assert!(s["text"].as_str().unwrap().ends_with('?'), "{s}");
    }
}

/// Plays `clip` through `motif demo --monitor --session` (looped) and watches the page in
/// Chromium until two segments are decided; the page saw no script error.
fn watch_session(script: &Path, clip: &motif::clip::Clip, name: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let config = demo_config(dir.path(), "");
    let session = dir.path().join(format!("{name}.bvh"));
    clip.write(
        std::fs::File::create(&session).unwrap(),
        &Default::default(),
    )
    .unwrap();
    let (_demo, port) = demo(
        &config,
        &dir.path().join("port"),
        &["--session", session.to_str().unwrap()],
    );
    let shot = shots().join(format!("monitor-{name}-chromium.png"));
    let seen = check(
        script,
        Browser::Chromium,
        &[
            "monitor",
            &format!("http://127.0.0.1:{port}/"),
            shot.to_str().unwrap(),
        ],
    );
    println!("{seen}");
    assert_eq!(seen["errors"], serde_json::json!([]), "{seen}");
    seen
}

/// Runs `motif eval ARGS --report DIR` and opens the report in the browser: every image
/// loads and has a size, one per SVG written, and the Markdown has `table_head`.
fn check_report(script: &Path, name: &str, args: &[&str], table_head: &str, min_plots: usize) {
    let dir = shots().join(format!("report-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_motif"))
        .arg("eval")
        .args(args)
        .arg("--report")
        .arg(&dir)
        .current_dir(common::repo())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let index = dir.join("index.html");
    let shot = shots().join(format!("report-{name}.png"));
    let seen = check(
        script,
        Browser::Chromium,
        &[
            "report",
            &format!("file://{}", index.display()),
            shot.to_str().unwrap(),
        ],
    );
    assert_eq!(seen["errors"], serde_json::json!([]), "{seen}");
    let images = seen["images"].as_array().unwrap();
    let svgs = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert!(images.len() >= min_plots, "{name}: {seen}");
    assert_eq!(images.len(), svgs, "{name}: {seen}");
    for i in images {
        assert_eq!(i["complete"], true, "{name}: {i}");
        assert!(
            i["width"].as_u64().unwrap() > 100,
            "{name}: did not render: {i}"
        );
    }
    assert!(seen["tables"].as_u64().unwrap() >= 1, "{name}: {seen}");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains(table_head), "{name}: {md}");
}

/// `motif eval classify --report` on the default model's validation clips (the shipped clips
/// when the shared data is absent) writes a report whose every plot opens in the browser: two
/// confusion matrices, the accuracy bars, and a likelihood plot per (action, style) shown.
/// With the shared data, the segmentation and re-stylisation reports too.
#[test]
fn the_reports_open_in_the_browser_with_every_plot() {
    let Some(script) = browser(Browser::Chromium) else {
        return;
    };
    let model = "models/default.motif";
    let Some(data) = common::shared_data().map(|d| d.join("bandai-namco-research-motiondataset"))
    else {
        let args = ["classify", "--model", model, "--data", "replay/bandai"];
        check_report(&script, "classify", &args, "| action | style | clips |", 5);
        return;
    };
    let data = data.to_str().unwrap();
    let args = ["classify", "--model", model, "--data", data, "--validation"];
    check_report(&script, "classify", &args, "| action | style | clips |", 5);
    // Four padded streams drawn in full.
    let args = ["segment", "--model", model, "--data", data];
    check_report(
        &script,
        "segment",
        &args,
        "| action | style | clips | detected |",
        4,
    );
    // Joint curves for four transformations.
    let args = [
        "restyle", "--model", model, "--data", data, "--space", "rotation",
    ];
    check_report(
        &script,
        "restyle",
        &args,
        "| action | transformation | takes | PCC |",
        4,
    );
}
