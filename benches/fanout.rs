//! WebSocket fan-out: what one `segment` event costs the engine with 1, 10 and 100 subscribers
//! connected over loopback.
//!
//! - `publish/N`: `Hub::publish` alone, the part the sink thread pays for the subscribers (a
//!   push of the event's text, written once for the JSON lines, onto each subscriber's queue).
//! - `delivered/N`: from publishing a burst of events until every subscriber has read every one
//!   (tungstenite clients, one thread each), per event.
//!
//! Baseline in the same run: serialising the event to JSON (`serialise`), which the sink does
//! once whatever the number of subscribers; beside it, writing the same event from a
//! `serde_json::Value` (`serialise_json_value`, the engine's internal bus before typed events).
//! `cargo bench --bench fanout`.

use std::hint::black_box;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use motif::pipeline::event::{Classes, Event, Segment};
use motif::sinks::http::router;
use motif::sinks::ws::{Hub, Metrics, listen};
use serde_json::json;

/// A segment of the default model's shape: two actions, seven styles.
fn segment() -> Event {
    let names = |list: &[&str]| list.iter().map(|&n| Arc::from(n)).collect::<Vec<_>>();
    let styles = names(&[
        "energetic",
        "feminine",
        "masculine",
        "neutral",
        "old",
        "tired",
        "young",
    ]);
    Event::Segment(Segment {
        performer: Some(Arc::from("demo")),
        classes: Arc::new(Classes {
            actions: names(&["background", "run", "walk"]),
            styles: vec![vec![], styles.clone(), styles],
        }),
        action: 2,
        style: Some(2),
        start_frame: 4,
        end_frame: 860,
        start_time: 0.033,
        end_time: 7.167,
        confidence: 1.0,
        style_confidence: Some(1.0),
        familiarity: Some(0.5),
        style_familiarity: Some(0.5),
        action_scores: Arc::new(vec![-67.939, -42.963]),
        style_scores: Arc::new(vec![
            -73.716, -98.726, -7.607, -50.485, -271.921, -47.179, -75.581,
        ]),
        decided_frame: 896,
        latency_s: 0.3,
    })
}

/// A hub served on loopback with `n` reading subscribers; the count of messages they received.
fn serve(runtime: &tokio::runtime::Runtime, n: usize) -> (Arc<Hub>, Arc<AtomicU64>) {
    let hub = Arc::new(Hub::new(
        1_000_000,
        1_000,
        json!({}),
        Arc::new(Metrics::default()),
    ));
    let listener = listen("127.0.0.1:0", 256 * 1024).unwrap();
    let address = listener.local_addr().unwrap();
    let app = router(hub.clone());
    runtime.spawn(async move {
        let listener = tokio::net::TcpListener::from_std(listener).unwrap();
        axum::serve(listener, app).await.unwrap();
    });
    let received = Arc::new(AtomicU64::new(0));
    for _ in 0..n {
        let (mut client, _) = tungstenite::connect(format!("ws://{address}/events")).unwrap();
        client.read().unwrap(); // hello
        let count = received.clone();
        std::thread::spawn(move || {
            while client.read().is_ok() {
                count.fetch_add(1, Ordering::Relaxed);
            }
        });
    }
    while hub.len() < n {
        std::thread::sleep(Duration::from_millis(5));
    }
    (hub, received)
}

fn fanout(c: &mut Criterion) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let event = segment();
    let text = serde_json::to_string(&event).unwrap();
    let mut group = c.benchmark_group("fanout");
    group.bench_function("serialise", |b| {
        b.iter(|| serde_json::to_string(black_box(&event)).unwrap())
    });
    // The same event as the JSON value the engine used to pass from its performers to its
    // sink, written as text there: what `serialise` replaces.
    let value = serde_json::to_value(&event).unwrap();
    group.bench_function("serialise_json_value", |b| {
        b.iter(|| black_box(&value).to_string())
    });
    for n in [1usize, 10, 100] {
        let (hub, received) = serve(&runtime, n);
        // Each sample's events are delivered (untimed) before the next: without the wait,
        // publishing outruns the subscribers and their queues overflow.
        group.bench_function(format!("publish/{n}"), |b| {
            b.iter_custom(|iters| {
                let target = received.load(Ordering::Relaxed) + iters * n as u64;
                let start = Instant::now();
                for _ in 0..iters {
                    hub.publish(black_box(&event), &text);
                }
                let took = start.elapsed();
                while received.load(Ordering::Relaxed) < target {
                    std::thread::sleep(Duration::from_millis(1));
                }
                took
            })
        });
        group.bench_function(format!("delivered/{n}"), |b| {
            b.iter_custom(|iters| {
                let target = received.load(Ordering::Relaxed) + iters * n as u64;
                let start = Instant::now();
                for _ in 0..iters {
                    hub.publish(&event, &text);
                }
                while received.load(Ordering::Relaxed) < target {
                    std::hint::spin_loop();
                }
                start.elapsed()
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    targets = fanout
}
criterion_main!(benches);
