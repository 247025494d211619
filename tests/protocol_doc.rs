//! Every example of `docs/PROTOCOL.md` against what the engine sends: the session the page names
//! is replayed into `motif run` with the WebSocket, OSC out and (when mosquitto is installed)
//! MQTT on, and each example must parse and match, key for key, the message that engine sent on
//! that socket (numbers to the three decimals the page rounds them to).

mod common;

use std::io::BufRead;
use std::net::UdpSocket;
use std::time::Duration;

use common::engine::{replay, start_with};
use serde_json::Value;

const SESSION: &str = "replay/sessions/walk-run-dash-walk.bvh.gz";
const TIRED_RUN: &str = "replay/bandai/dataset-1_run_tired_001.bvh.gz";

/// The page's fenced blocks: (info string, lines).
fn blocks(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    let mut open: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        let trimmed = line.trim();
        match (&mut open, trimmed.strip_prefix("```")) {
            (None, Some(info)) => open = Some((info.to_string(), Vec::new())),
            (Some(_), Some("")) => out.push(open.take().unwrap()),
            (Some((_, lines)), _) => lines.push(trimmed.to_string()),
            (None, None) => {}
        }
    }
    assert!(open.is_none(), "an unclosed code block");
    out
}

/// Whether `doc` is `real` to the page's rounding: the same keys, the same strings, numbers
/// within 5e-4.
fn same(doc: &Value, real: &Value) -> Result<(), String> {
    match (doc, real) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            ((a - b).abs() <= 5e-4)
                .then_some(())
                .ok_or(format!("{a} is not {b}"))
        }
        (Value::Object(a), Value::Object(b)) => {
            let (ka, kb): (Vec<_>, Vec<_>) = (a.keys().collect(), b.keys().collect());
            if ka != kb {
                return Err(format!("keys {ka:?} are not {kb:?}"));
            }
            a.iter()
                .try_for_each(|(k, v)| same(v, &b[k]).map_err(|e| format!("{k}: {e}")))
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            a.iter().zip(b).try_for_each(|(x, y)| same(x, y))
        }
        _ => (doc == real)
            .then_some(())
            .ok_or(format!("{doc} is not {real}")),
    }
}

/// [`same`], without comparing the values under `latency_us` (they differ from run to run).
fn same_but_latency(doc: &Value, real: &Value) -> Result<(), String> {
    let strip = |v: &Value| {
        let mut v = v.clone();
        if let Some(l) = v.get_mut("latency_us").and_then(Value::as_object_mut) {
            l.values_mut().for_each(|x| *x = Value::Null);
        }
        v
    };
    same(&strip(doc), &strip(real))
}

/// [`same`] for an example whose `joints` and `parents` are the real ones' first few.
fn same_shortened(doc: &Value, real: &Value) -> Result<(), String> {
    let mut real = real.clone();
    for key in ["joints", "parents"] {
        let n = doc[key].as_array().map_or(0, Vec::len);
        if let Some(list) = real[key].as_array_mut() {
            list.truncate(n);
        }
    }
    same(doc, &real)
}

/// An OSC argument as python-osc shows it in a tuple.
fn python(arg: &rosc::OscType) -> Value {
    match arg {
        rosc::OscType::String(s) => Value::String(s.clone()),
        rosc::OscType::Int(i) => (*i).into(),
        rosc::OscType::Float(f) => (*f as f64).into(),
        other => panic!("unexpected OSC argument {other:?}"),
    }
}

/// `/address ('a', 1, 2.0)` as the address and the arguments.
fn parse_osc_line(line: &str) -> (String, Vec<Value>) {
    let (address, rest) = line.split_once(' ').unwrap();
    let inner = rest
        .trim()
        .strip_prefix('(')
        .unwrap()
        .strip_suffix(')')
        .unwrap();
    let args = inner
        .split(", ")
        .map(|a| match a.strip_prefix('\'') {
            Some(s) => Value::String(s.strip_suffix('\'').unwrap().to_string()),
            None => serde_json::from_str(a).unwrap(),
        })
        .collect();
    (address.to_string(), args)
}

/// The body of a GET.
fn http_get(port: u16, path: &str) -> String {
    let text = common::engine::http_get(port, path);
    text.split_once("\r\n\r\n").unwrap().1.to_string()
}

/// The real `/metrics` sample for `name{labels}`, if any.
fn sample<'a>(metrics: &'a str, key: &str) -> Option<&'a str> {
    metrics
        .lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(' '))
}

#[test]
fn every_example_in_the_protocol_page_is_what_the_engine_sends() {
    let page = std::fs::read_to_string(common::repo().join("docs/PROTOCOL.md")).unwrap();
    let blocks = blocks(&page);

    // The config block of the MQTT section is a valid `[mqtt]` table.
    let toml = blocks.iter().find(|(info, _)| info == "toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("engine.toml");
    std::fs::write(
        &config,
        format!(
            "[osc]\nbind = \"127.0.0.1:0\"\n[defaults]\nmodel = {:?}\nskeleton = {:?}\n{}\n",
            common::repo().join("models/default.motif"),
            common::repo().join(common::engine::WALK),
            toml.1.join("\n")
        ),
    )
    .unwrap();
    let loaded = motif::engine::config::EngineConfig::load(&config).unwrap();
    assert_eq!(loaded.mqtt.unwrap().types.len(), 5);

    // The run the page describes, with every sink on.
    let broker = common::broker::start();
    let osc = UdpSocket::bind("127.0.0.1:0").unwrap();
    osc.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mqtt = broker.as_ref().map_or(String::new(), |b| {
        format!("[mqtt]\nbroker = \"127.0.0.1:{}\"\n", b.port)
    });
    let mut sub = broker
        .as_ref()
        .map(|b| common::broker::subscribe(b, "motif/#", None));
    let engine = start_with(
        &format!(
            "likelihoods_every = 30\nosc = [\"{}\"]\n",
            osc.local_addr().unwrap()
        ),
        &format!("[websocket]\nbind = \"127.0.0.1:0\"\n{mqtt}"),
    );
    let port = engine.websocket.unwrap();
    let (mut ws, _) = tungstenite::connect(format!("ws://127.0.0.1:{port}/events")).unwrap();
    let hello: Value = serde_json::from_str(ws.read().unwrap().to_text().unwrap()).unwrap();
    let reader = std::thread::spawn(move || {
        let mut got = Vec::new();
        while let Ok(m) = ws.read() {
            if let tungstenite::Message::Text(t) = m {
                got.push(serde_json::from_str::<Value>(&t).unwrap());
            }
        }
        got
    });
    // The monitor's subscription: poses only.
    let (mut poses_ws, _) =
        tungstenite::connect(format!("ws://127.0.0.1:{port}/events?types=pose")).unwrap();
    poses_ws.read().unwrap();
    let poses_reader = std::thread::spawn(move || {
        let mut got = Vec::new();
        while let Ok(m) = poses_ws.read() {
            if let tungstenite::Message::Text(t) = m {
                let pose: Value = serde_json::from_str(&t).unwrap();
                got.push(pose);
                // Enough: the example's frame is 480 (4 s in).
                if got.len() > 150 {
                    let _ = poses_ws.close(None);
                }
            }
        }
        got
    });
    let garbage = UdpSocket::bind("127.0.0.1:0").unwrap();
    for _ in 0..3 {
        garbage
            .send_to(b"not OSC", ("127.0.0.1", engine.port))
            .unwrap();
    }
    replay(
        engine.port,
        &common::repo().join(SESSION),
        &["--fps", "120", "--speed", "8", "--performer", "demo"],
    );
    let poses = poses_reader.join().unwrap();
    assert!(poses.iter().all(|p| p["event"] == "pose"));
    // The engine brings /metrics up to date once the stream goes quiet: wait until every
    // sample the page shows is there with the page's value (the comparison below says which
    // one differs if the deadline passes).
    let expected: Vec<(String, String)> = blocks
        .iter()
        .filter(|(info, _)| info == "prometheus")
        .flat_map(|(_, lines)| lines.iter())
        .filter_map(|l| l.rsplit_once(' '))
        .filter(|(key, _)| broker.is_some() || !key.starts_with("motif_mqtt_"))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let settled = |metrics: &str| {
        expected
            .iter()
            .all(|(key, value)| sample(metrics, key) == Some(value.as_str()))
    };
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while !settled(&http_get(port, "/metrics")) && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let health: Value = serde_json::from_str(&http_get(port, "/health")).unwrap();
    let status: Value = serde_json::from_str(&http_get(port, "/status")).unwrap();
    let metrics = http_get(port, "/metrics");
    let events = engine.stop();
    let sent_ws = reader.join().unwrap();
    println!("/health: {health}\n/metrics:\n{metrics}");
    assert_eq!(
        sent_ws, events,
        "the WebSocket sends what the JSON lines hold"
    );
    let mut osc_sent = Vec::new();
    let mut buf = [0u8; 65536];
    while let Ok(n) = osc.recv(&mut buf) {
        if let Ok((_, rosc::OscPacket::Message(m))) = rosc::decoder::decode_udp(&buf[..n]) {
            osc_sent.push(m);
        }
    }
    let mqtt_sent: Option<Vec<(String, Value)>> = sub.as_mut().map(|(child, out)| {
        let mut got = Vec::new();
        loop {
            let mut line = String::new();
            assert!(out.read_line(&mut line).unwrap() > 0, "{got:?}");
            let (topic, payload) = line.trim().split_once(' ').unwrap();
            got.push((topic.to_string(), serde_json::from_str(payload).unwrap()));
            if topic == "motif/engine/source" {
                break;
            }
        }
        let _ = child.kill();
        let _ = child.wait();
        got
    });

    let find = |doc: &Value| -> &Value {
        let kind = doc["event"].as_str().unwrap();
        let key = match kind {
            "likelihoods" => "frame",
            "onset" | "segment" => "start_frame",
            _ => "event",
        };
        events
            .iter()
            .find(|e| e["event"] == kind && e[key] == doc[key])
            .unwrap_or_else(|| panic!("the engine sent no {kind} like {doc}"))
    };
    let mut checked = 0;
    for (info, lines) in &blocks {
        for line in lines {
            match info.as_str() {
                "json" => {
                    let doc: Value =
                        serde_json::from_str(line).unwrap_or_else(|e| panic!("{line}: {e}"));
                    let outcome = match doc["event"].as_str() {
                        Some("hello") => same(&doc, &hello),
                        Some("disconnect") => {
                            same(&doc, &motif::sinks::ws::disconnect_notice(1024))
                        }
                        Some("counters") => same_but_latency(&doc, find(&doc)),
                        Some("pose") => {
                            let real = poses
                                .iter()
                                .find(|p| p["frame"] == doc["frame"])
                                .unwrap_or_else(|| panic!("no pose of frame {}", doc["frame"]));
                            same_shortened(&doc, real)
                        }
                        Some(_) => {
                            let real = find(&doc);
                            same(&doc, real).map_err(|e| format!("{e}\nthe engine sent: {real}"))
                        }
                        None if doc["status"].is_string() => same(&doc, &health),
                        None => same(&doc, &status),
                    };
                    outcome.unwrap_or_else(|e| panic!("{line}: {e}"));
                }
                "prometheus" => {
                    let (key, value) = line.rsplit_once(' ').unwrap();
                    if key.starts_with("motif_mqtt_") && broker.is_none() {
                        println!("not checked without a broker: {line}");
                        continue;
                    }
                    let real = sample(&metrics, key)
                        .unwrap_or_else(|| panic!("/metrics has no {key}:\n{metrics}"));
                    assert_eq!(value, real, "{key}");
                }
                "osc" => {
                    let (address, args) = parse_osc_line(line);
                    let sent = osc_sent
                        .iter()
                        .find(|m| {
                            m.addr == address
                                && same(
                                    &Value::Array(args.clone()),
                                    &Value::Array(m.args.iter().map(python).collect()),
                                )
                                .is_ok()
                        })
                        .is_some();
                    assert!(sent, "no OSC message like {line} in {osc_sent:?}");
                }
                "mqtt" => {
                    let (topic, payload) = line.split_once(' ').unwrap();
                    let doc: Value = serde_json::from_str(payload).unwrap();
                    let real = find(&doc);
                    same(&doc, real).unwrap_or_else(|e| panic!("{line}: {e}"));
                    assert_eq!(
                        motif::sinks::mqtt::topic(
                            "motif",
                            real["event"].as_str().unwrap(),
                            real["performer"].as_str()
                        ),
                        topic
                    );
                    if let Some(sent) = &mqtt_sent {
                        assert!(
                            sent.iter().any(|(t, v)| t == topic && v == real),
                            "the broker did not pass on {line}"
                        );
                    }
                }
                _ => continue,
            }
            checked += 1;
        }
    }
    println!("{checked} examples checked");
    assert!(checked >= 30, "{checked} examples");
}

/// The `cancel` examples (blocks marked `json cancel` and `osc cancel`; the shipped session has
/// no cancelled onset) against a shipped run whose runner the segmenter loses for half a
/// second: an onset there is replaced by a later one, which cancels it.
#[test]
fn the_cancel_examples_are_what_the_engine_sends_for_the_tired_run() {
    let page = std::fs::read_to_string(common::repo().join("docs/PROTOCOL.md")).unwrap();
    let osc = UdpSocket::bind("127.0.0.1:0").unwrap();
    osc.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let engine = start_with(&format!("osc = [\"{}\"]\n", osc.local_addr().unwrap()), "");
    replay(
        engine.port,
        &common::repo().join(TIRED_RUN),
        &["--fps", "120", "--speed", "8", "--performer", "demo"],
    );
    // The cancel is decided in the run's first second: wait until the JSON lines hold one.
    common::engine::wait_until(
        "a cancel event in the JSON lines",
        Duration::from_secs(30),
        || std::fs::read_to_string(&engine.events).is_ok_and(|t| t.contains(r#""event":"cancel""#)),
    );
    let events = engine.stop();
    let mut osc_sent = Vec::new();
    let mut buf = [0u8; 65536];
    while let Ok(n) = osc.recv(&mut buf) {
        if let Ok((_, rosc::OscPacket::Message(m))) = rosc::decoder::decode_udp(&buf[..n]) {
            osc_sent.push(m);
        }
    }
    let cancels: Vec<&Value> = events.iter().filter(|e| e["event"] == "cancel").collect();
    println!("{cancels:?}");
    let mut checked = 0;
    for (info, lines) in blocks(&page) {
        for line in &lines {
            match info.as_str() {
                "json cancel" => {
                    let doc: Value = serde_json::from_str(line).unwrap();
                    let real = cancels
                        .iter()
                        .find(|e| e["start_frame"] == doc["start_frame"])
                        .unwrap_or_else(|| panic!("no cancel like {line} in {cancels:?}"));
                    same(&doc, real).unwrap_or_else(|e| panic!("{line}: {e}\nsent: {real}"));
                    // The onset it cancels was sent before it.
                    assert!(events.iter().any(|e| e["event"] == "onset"
                        && e["start_frame"] == doc["start_frame"]
                        && e["frame"].as_u64() <= doc["frame"].as_u64()));
                }
                "osc cancel" => {
                    let (address, args) = parse_osc_line(line);
                    assert!(
                        osc_sent.iter().any(|m| m.addr == address
                            && same(
                                &Value::Array(args.clone()),
                                &Value::Array(m.args.iter().map(python).collect()),
                            )
                            .is_ok()),
                        "no OSC message like {line} in {osc_sent:?}"
                    );
                }
                _ => continue,
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2, "one JSON and one OSC example of cancel");
}
