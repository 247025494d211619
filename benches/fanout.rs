//! WebSocket fan-out: what one `segment` event costs the engine with 1, 10 and 100 subscribers
//! connected over loopback.
//!
//! - `publish/N`: `Hub::publish` alone, the part the sink thread pays (one JSON serialisation,
//!   then a push onto each subscriber's queue).
//! - `delivered/N`: from publishing a burst of events until every subscriber has read every one
//!   (tungstenite clients, one thread each), per event.
//!
//! Baseline in the same run: serialising the event to JSON (`serialise`), which `publish` does
//! once whatever the number of subscribers. `cargo bench --bench fanout`.

use std::hint::black_box;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use motif::engine::ws::{Hub, Metrics, listen, router};
use serde_json::{Value, json};

fn segment() -> Value {
    json!({"event":"segment","action":"walk","style":"masculine","start_frame":4,"end_frame":860,
        "start_time":0.033,"end_time":7.167,"confidence":1.0,"style_confidence":1.0,
        "action_scores":{"run":-67.939,"walk":-42.963},
        "style_scores":{"energetic":-73.716,"feminine":-98.726,"masculine":-7.607,"neutral":-50.485,
            "old":-271.921,"tired":-47.179,"young":-75.581},
        "decided_frame":896,"latency_s":0.3,"performer":"demo"})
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
    let mut group = c.benchmark_group("fanout");
    group.bench_function("serialise", |b| b.iter(|| black_box(&event).to_string()));
    for n in [1usize, 10, 100] {
        let (hub, received) = serve(&runtime, n);
        group.bench_function(format!("publish/{n}"), |b| {
            b.iter(|| hub.publish(black_box(&event)))
        });
        // Let the subscribers catch up before timing delivery.
        let mut seen = received.load(Ordering::Relaxed);
        loop {
            std::thread::sleep(Duration::from_millis(200));
            let now = received.load(Ordering::Relaxed);
            if now == seen && hub.pending() == 0 {
                break;
            }
            seen = now;
        }
        group.bench_function(format!("delivered/{n}"), |b| {
            b.iter_custom(|iters| {
                let target = received.load(Ordering::Relaxed) + iters * n as u64;
                let start = Instant::now();
                for _ in 0..iters {
                    hub.publish(&event);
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
