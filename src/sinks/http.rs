//! The HTTP side of the WebSocket sink's listener: the routes (`/events`, answered by
//! [`super::ws`], `/health`, `/metrics`, `/status` and the monitor page).

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde_json::Value;

use super::ws::{Hub, events};

/// The axum app: `/events`, `/health`, `/metrics`, `/status` and the monitor page (`/`).
pub fn router(hub: Arc<Hub>) -> axum::Router {
    axum::Router::new()
        .route("/", get(super::monitor::index))
        .route("/monitor.js", get(super::monitor::script))
        .route("/monitor.css", get(super::monitor::style))
        .route("/favicon.ico", get(super::monitor::icon))
        .route("/status", get(status))
        .route("/events", get(events))
        .route("/health", get(health))
        .route("/metrics", get(metrics))
        .with_state(hub)
}

async fn health(State(hub): State<Arc<Hub>>) -> Response {
    let body = serde_json::json!({"status": "ok", "subscribers": hub.len(),
        "datagrams": hub.metrics.datagrams.load(Ordering::Relaxed)});
    ([("content-type", "application/json")], body.to_string()).into_response()
}

/// `GET /status`: the counters as JSON (what the monitor page shows).
async fn status(State(hub): State<Arc<Hub>>) -> Response {
    let m = &hub.metrics;
    let performers: serde_json::Map<String, Value> = m.performers.lock().map_or_else(
        |_| serde_json::Map::new(),
        |p| {
            p.iter()
                .map(|(k, c)| (k.clone(), serde_json::to_value(c).unwrap_or(Value::Null)))
                .collect()
        },
    );
    let rejected = m
        .rejected
        .lock()
        .map_or(Value::Null, |r| serde_json::json!(*r));
    let body = serde_json::json!({
        "datagrams": m.datagrams.load(Ordering::Relaxed),
        "frames": m.frames.load(Ordering::Relaxed),
        "events": m.events.load(Ordering::Relaxed),
        "source_errors": m.source_errors.load(Ordering::Relaxed),
        "rejected": rejected,
        "subscribers": hub.len(),
        "performers": performers,
    });
    ([("content-type", "application/json")], body.to_string()).into_response()
}

async fn metrics(State(hub): State<Arc<Hub>>) -> Response {
    (
        [("content-type", "text/plain; version=0.0.4")],
        hub.metrics.prometheus(hub.len()),
    )
        .into_response()
}
