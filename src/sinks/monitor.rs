//! The monitor page, served by the engine's HTTP port at `/`: per performer, a stick figure of
//! the incoming (and restyled) skeleton, the class likelihoods, the phase, a scrolling timeline
//! of segments, the counters, and the re-stylisation controls.
//!
//! Plain HTML, CSS and JavaScript with no build step and nothing fetched from elsewhere, embedded
//! in the binary. The page reads `ws://HOST:PORT/events?types=...` (segments, onsets,
//! likelihoods, poses, style answers) and polls `GET /status` once a second for the counters;
//! it sends style requests on the same WebSocket. The 3-D figure is drawn on a 2-D canvas, an
//! orthographic view that follows the body (from the front-right at first; dragging turns it),
//! so it needs no WebGL.

use axum::http::header;
use axum::response::{IntoResponse, Response};

const INDEX: &str = include_str!("monitor/index.html");
const SCRIPT: &str = include_str!("monitor/monitor.js");
const STYLE: &str = include_str!("monitor/monitor.css");

/// `GET /`: the page.
pub async fn index() -> Response {
    asset("text/html; charset=utf-8", INDEX)
}

/// `GET /monitor.js`.
pub async fn script() -> Response {
    asset("text/javascript; charset=utf-8", SCRIPT)
}

/// `GET /monitor.css`.
pub async fn style() -> Response {
    asset("text/css; charset=utf-8", STYLE)
}

/// `GET /favicon.ico`: the page's icon (a dot), so browsers log no missing file.
pub async fn icon() -> Response {
    asset(
        "image/svg+xml",
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 16 16\">\
         <circle cx=\"8\" cy=\"8\" r=\"6\" fill=\"#35608f\"/></svg>",
    )
}

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
        .into_response()
}
