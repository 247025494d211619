//! Style requests to the running engine (`docs/PROTOCOL.md`, "Style requests"): over OSC and
//! the WebSocket, applied or refused with a reason, each answered by a `style` event. The
//! restyled frames themselves are `tests/live_restyle.rs`.

mod common;

use common::target::{Target, lock_step};
use motif::clip::Clip;

const WALK: &str = "replay/bandai/dataset-2_walk_masculine_002.bvh.gz";

/// Degrees between two angles, wrapped.
fn angle(a: f64, b: f64) -> f64 {
    ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs()
}

/// Style requests over OSC and the WebSocket take effect and are answered; bad ones are
/// answered with the reason (or counted, for a malformed OSC message), and none stops the
/// stream.
#[test]
fn style_requests_over_osc_and_the_websocket_are_applied_or_refused_with_a_reason() {
    let clip = Clip::read(common::repo().join(WALK)).unwrap();
    let target = Target::bind();
    let engine = common::engine::start(&format!(
        "[[performers]]\nname = \"p1\"\nfps = 30\n\n[websocket]\nbind = \"127.0.0.1:0\"\n\n\
         [restyle]\ntarget = \"127.0.0.1:{}\"\n",
        target.port()
    ));
    let port = engine.websocket.unwrap();
    let (mut ws, _) = tungstenite::connect(format!("ws://127.0.0.1:{port}/events")).unwrap();
    let next_event = |ws: &mut tungstenite::WebSocket<_>, kind: &str| loop {
        if let tungstenite::Message::Text(t) = ws.read().unwrap() {
            let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap();
            if v["event"] == kind {
                return v;
            }
        }
    };
    next_event(&mut ws, "hello");
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let osc_style = |from: &str, to: &str, weight: f64| {
        let command = motif::codec::osc::StyleCommand {
            performer: "p1".into(),
            from: from.into(),
            to: to.into(),
            weight,
        };
        let bytes = motif::codec::osc::encode_style(&command);
        socket.send_to(&bytes, ("127.0.0.1", engine.port)).unwrap();
    };
    let frames: Vec<Vec<f64>> = clip.motion.frames().map(|f| f.to_vec()).collect();
    let rotations = clip
        .skeleton
        .rotation_channels_of(&(0..clip.skeleton.len()).collect::<Vec<_>>());
    let unchanged = |out: &[f64], f: &[f64]| rotations.iter().all(|&c| angle(out[c], f[c]) < 1e-3);
    let mut number = 0u64;
    let run = |from: usize, to: usize, number: &mut u64| -> Vec<Vec<f64>> {
        (from..to)
            .map(|t| {
                *number += 1;
                lock_step(&socket, engine.port, &target, "p1", *number, &frames[t])
            })
            .collect()
    };
    // No style yet: frames pass through.
    let out = run(0, 40, &mut number);
    assert!(out.iter().zip(&frames).all(|(o, f)| unchanged(o, f)));

    // Over OSC: masculine → feminine at full weight, answered by a `style` event.
    osc_style("masculine", "feminine", 1.0);
    let answer = next_event(&mut ws, "style");
    let mut answers = vec![answer.clone()];
    assert_eq!(
        (&answer["performer"], &answer["to"], &answer["weight"]),
        (&"p1".into(), &"feminine".into(), &1.0.into())
    );
    let out = run(40, 170, &mut number);
    let changed = out
        .iter()
        .zip(&frames[40..170])
        .filter(|(o, f)| !unchanged(o, f))
        .count();
    assert!(changed > 60, "{changed} frames restyled");

    // Over the WebSocket: the weight to 0; after the ramp, frames pass through again.
    ws.send(tungstenite::Message::Text(
        r#"{"command":"style","performer":"p1","from":"masculine","to":"feminine","weight":0}"#
            .into(),
    ))
    .unwrap();
    assert_eq!(next_event(&mut ws, "style")["weight"], 0.0);
    let out = run(170, frames.len(), &mut number);
    assert!(
        out[10..]
            .iter()
            .zip(&frames[180..])
            .all(|(o, f)| unchanged(o, f))
    );

    // Refusals, each with its reason.
    osc_style("masculine", "zombie", 1.0);
    let refused = next_event(&mut ws, "style_refused");
    answers.push(refused.clone());
    assert!(
        refused["reason"]
            .as_str()
            .unwrap()
            .contains("masculine → feminine"),
        "{refused}"
    );
    for (request, reason) in [
        (r#"{"command":"dance"}"#, "bad request"),
        (
            r#"{"command":"style","performer":"nobody","from":"a","to":"b","weight":1}"#,
            "no performer named \"nobody\"",
        ),
        (r#"not json"#, "bad request"),
    ] {
        ws.send(tungstenite::Message::Text(request.into())).unwrap();
        let e = next_event(&mut ws, "error");
        assert!(e["message"].as_str().unwrap().contains(reason), "{e}");
        assert_eq!(e["request"], request);
        answers.push(e);
    }
    socket
        .send_to(
            &rosc::encoder::encode(&rosc::OscPacket::Message(rosc::OscMessage {
                addr: "/motif/style".into(),
                args: vec![rosc::OscType::String("p1".into())],
            }))
            .unwrap(),
            ("127.0.0.1", engine.port),
        )
        .unwrap();
    // The stream goes on.
    run(0, 5, &mut number);
    drop(ws);
    let events = engine.stop();
    assert_eq!(common::engine::rejected(&events, "bad_style_request"), 1);
    // The answers on every sink: the JSON lines hold the performer's too.
    assert!(common::engine::of(&events, "style", "p1").len() == 2);
    assert!(common::engine::of(&events, "style_refused", "p1").len() == 1);

    // The examples of docs/PROTOCOL.md's re-stylisation section are these answers.
    let page = std::fs::read_to_string(common::repo().join("docs/PROTOCOL.md")).unwrap();
    let section = page
        .split("```json restyle")
        .nth(1)
        .expect("the section's examples");
    let examples: Vec<serde_json::Value> = section
        .split("```")
        .next()
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect();
    assert_eq!(examples.len(), 3);
    for example in &examples {
        assert!(
            answers.iter().any(|a| a == example),
            "no answer like {example} in {answers:?}"
        );
    }
    let c = common::engine::of(&events, "counters", "p1")[0];
    assert_eq!(c["received"].as_u64(), Some(number), "{c}");
}
