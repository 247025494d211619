//! The WebSocket sink and the engine's HTTP endpoints (axum), on one port:
//!
//! - `ws://HOST:PORT/events[?performers=a,b&types=segment,onset]`: one JSON text message per
//!   event, after a `hello` (engine version, performers seen so far, model classes). Without a
//!   query, every performer and every event type.
//! - `GET /health`: 200 and `{"status":"ok",…}` while the engine runs.
//! - `GET /metrics`: the counters in Prometheus text format.
//!
//! Each subscriber has its own bounded queue (`websocket.queue` events), filled by the sink
//! thread without ever waiting: when it is full, the oldest queued `likelihoods` event is
//! dropped (and counted) to make room; when there is none to drop, the subscriber is sent a
//! final `{"event":"disconnect",…}` notice and closed. `segment`, `onset` and `cancel` events
//! are never dropped while the connection lives. A subscriber whose socket takes nothing for
//! `websocket.send_timeout_s` (it stopped reading and its TCP buffers are full) is closed
//! without a notice, which it would not read (counted as `motif_subscriber_stalled_total`). A
//! subscriber that stops reading therefore never stalls the engine or another subscriber, and
//! holds at most its queue's events in memory.

use std::collections::{BTreeSet, HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Query, State};
use axum::response::{IntoResponse, Response};
use serde_json::Value;

use crate::pipeline::event::Event;

pub use super::metrics::Metrics;
use crate::codec::osc::StyleCommand;

/// The model's actions and each one's styles, as the `hello` message gives them:
/// `{"actions": {"walk": ["feminine", ...], ...}}`.
pub fn classes(model: &crate::recognizer::Recognizer) -> Value {
    let classes: serde_json::Map<String, Value> = model
        .actions
        .iter()
        .map(|a| {
            let styles: Vec<&str> = model
                .style_classes()
                .get(&a.name)
                .map(|l| l.iter().map(|m| m.name.as_str()).collect())
                .unwrap_or_default();
            (a.name.clone(), styles.into())
        })
        .collect();
    serde_json::json!({ "actions": classes })
}

/// Where subscribers' style requests go (the engine's performers).
pub trait Requests: Send + Sync {
    /// Passes `command` on to its performer, or says why not.
    fn style(&self, command: StyleCommand) -> Result<(), String>;
}

/// What a subscriber asked for.
#[derive(Debug, Clone, Default)]
pub struct Filter {
    performers: Option<BTreeSet<String>>,
    types: Option<BTreeSet<String>>,
}

impl Filter {
    /// From `performers=a,b&types=segment,onset` (either may be absent).
    pub fn from_query(query: &HashMap<String, String>) -> Filter {
        let set = |key: &str| {
            query.get(key).map(|v| {
                v.split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect()
            })
        };
        Filter {
            performers: set("performers"),
            types: set("types"),
        }
    }

    /// Whether it asked for `pose` events (which no subscriber gets unasked).
    pub fn wants_poses(&self) -> bool {
        self.types.as_ref().is_some_and(|t| t.contains("pose"))
    }

    fn wants(&self, kind: &str, performer: Option<&str>) -> bool {
        let asked = match &self.types {
            Some(t) => t.contains(kind),
            None => kind != "pose",
        };
        asked
            && self
                .performers
                .as_ref()
                .is_none_or(|p| performer.is_none_or(|name| p.contains(name)))
    }
}

/// One connected subscriber.
struct Subscriber {
    filter: Filter,
    queue: Mutex<VecDeque<(bool, Arc<str>)>>,
    notify: tokio::sync::Notify,
    overflowed: AtomicBool,
    /// The engine is stopping: once its queue is sent, the connection closes with a close
    /// frame (1001, going away).
    closing: AtomicBool,
}

/// Every subscriber, and what `hello` says.
pub struct Hub {
    subscribers: Mutex<Vec<Arc<Subscriber>>>,
    limit: usize,
    max_subscribers: usize,
    send_timeout: std::time::Duration,
    classes: Value,
    performers: Mutex<BTreeSet<String>>,
    /// The shared counters.
    pub metrics: Arc<Metrics>,
    /// Where style requests from subscribers go.
    controls: Option<Arc<dyn Requests>>,
    /// Whether live re-stylisation is on (said in `hello`).
    restyle: bool,
    /// Connections admitted (counted before their upgrade completes, so a crowd of upgrades
    /// at once cannot pass `max_subscribers`).
    admitted: Arc<AtomicUsize>,
    /// The longest request taken, in bytes.
    max_request: usize,
}

/// The most of a refused request an `error` reply quotes, in bytes.
pub const QUOTED: usize = 200;

/// A connection's place under `max_subscribers`, given back when it ends (or when its
/// upgrade never completes).
struct Admission(Arc<AtomicUsize>);

impl Drop for Admission {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// `text` cut to at most [`QUOTED`] bytes (at a character boundary), `…` after it if cut.
fn quoted(text: &str) -> String {
    if text.len() <= QUOTED {
        return text.to_string();
    }
    let end = (0..=QUOTED)
        .rev()
        .find(|&i| text.is_char_boundary(i))
        .unwrap_or(0);
    format!("{}…", &text[..end])
}

impl Hub {
    /// A hub with per-subscriber queues of `limit` events; `classes` goes into `hello`.
    pub fn new(limit: usize, max_subscribers: usize, classes: Value, metrics: Arc<Metrics>) -> Hub {
        Hub {
            subscribers: Mutex::new(Vec::new()),
            limit: limit.max(1),
            max_subscribers,
            send_timeout: std::time::Duration::from_secs(5),
            classes,
            performers: Mutex::new(BTreeSet::new()),
            metrics,
            controls: None,
            restyle: false,
            admitted: Arc::new(AtomicUsize::new(0)),
            max_request: 64 * 1024,
        }
    }

    /// Closes a connection whose request is longer than `bytes`.
    pub fn with_max_request(mut self, bytes: usize) -> Hub {
        self.max_request = bytes;
        self
    }

    /// A place for one more connection, if `max_subscribers` leaves one.
    fn admit(&self) -> Option<Admission> {
        self.admitted
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < self.max_subscribers).then_some(n + 1)
            })
            .ok()
            .map(|_| Admission(self.admitted.clone()))
    }

    /// Takes style requests from subscribers and passes them to `controls`.
    pub fn with_controls(mut self, controls: Arc<dyn Requests>) -> Hub {
        self.controls = Some(controls);
        self
    }

    /// Passes on a subscriber's request; the error to answer it with, if any (an accepted
    /// request is answered by the performer's `style` or `style_refused` event).
    fn request(&self, text: &str) -> Option<Value> {
        let refused = |message: String| {
            Some(
                serde_json::json!({ "event": "error", "message": message, "request": quoted(text) }),
            )
        };
        let Some(controls) = &self.controls else {
            return refused("this engine takes no requests".into());
        };
        match StyleCommand::from_json(text) {
            Ok(command) => controls.style(command).err().and_then(refused),
            Err(e) => refused(e),
        }
    }

    /// Says in `hello` whether live re-stylisation is on.
    pub fn with_restyle(mut self, on: bool) -> Hub {
        self.restyle = on;
        self
    }

    /// Closes a subscriber whose socket takes nothing for `timeout`.
    pub fn with_send_timeout(mut self, timeout: std::time::Duration) -> Hub {
        self.send_timeout = timeout;
        self
    }

    /// Subscribers connected now.
    pub fn len(&self) -> usize {
        self.subscribers.lock().map_or(0, |s| s.len())
    }

    /// Events queued for subscribers and not sent yet.
    pub fn pending(&self) -> usize {
        self.subscribers.lock().map_or(0, |list| {
            list.iter()
                .filter(|s| !s.overflowed.load(Ordering::Relaxed))
                .map(|s| s.queue.lock().map_or(0, |q| q.len()))
                .sum()
        })
    }

    /// Asks every subscriber to close once what is queued for it is sent: a close frame
    /// (1001, "engine stopping"), so clients see an orderly end rather than a reset.
    pub fn close_all(&self) {
        if let Ok(list) = self.subscribers.lock() {
            for s in list.iter() {
                s.closing.store(true, Ordering::SeqCst);
                s.notify.notify_one();
            }
        }
    }

    /// Whether nobody is connected.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Queues `event` (written as `text`) for every subscriber that wants it; never waits.
    pub fn publish(&self, event: &Event, text: &str) {
        if let Some(p) = event.performer()
            && let Ok(mut set) = self.performers.lock()
            && !set.contains(p)
        {
            set.insert(p.to_string());
        }
        let Ok(list) = self.subscribers.lock() else {
            return;
        };
        if list.is_empty() {
            return;
        }
        let droppable = event.droppable();
        let text: Arc<str> = text.into();
        for s in list
            .iter()
            .filter(|s| s.filter.wants(event.kind(), event.performer()))
        {
            if s.overflowed.load(Ordering::Relaxed) {
                continue;
            }
            let Ok(mut q) = s.queue.lock() else { continue };
            if q.len() >= self.limit {
                if let Some(i) = q.iter().position(|(d, _)| *d) {
                    q.remove(i);
                    self.metrics
                        .dropped_for_subscribers
                        .fetch_add(1, Ordering::Relaxed);
                } else if droppable {
                    self.metrics
                        .dropped_for_subscribers
                        .fetch_add(1, Ordering::Relaxed);
                    continue;
                } else {
                    s.overflowed.store(true, Ordering::Relaxed);
                    self.metrics
                        .disconnected_slow
                        .fetch_add(1, Ordering::Relaxed);
                    s.notify.notify_one();
                    continue;
                }
            }
            q.push_back((droppable, text.clone()));
            drop(q);
            s.notify.notify_one();
        }
    }

    fn hello(&self) -> String {
        let performers: Vec<String> = self
            .performers
            .lock()
            .map(|p| p.iter().cloned().collect())
            .unwrap_or_default();
        serde_json::json!({
            "event": "hello", "engine": "motif", "version": env!("CARGO_PKG_VERSION"),
            "performers": performers, "classes": self.classes, "restyle": self.restyle,
        })
        .to_string()
    }
}

/// The listening socket for `bind`, with each connection's kernel send buffer fixed at
/// `send_buffer` bytes (inherited from the listener), so that a subscriber that stops reading
/// fills it, and is found stalled, after that many bytes rather than after the kernel's
/// autotuned megabytes.
pub fn listen(bind: &str, send_buffer: usize) -> std::io::Result<std::net::TcpListener> {
    let address: std::net::SocketAddr = bind
        .parse()
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
    let socket = socket2::Socket::new(
        socket2::Domain::for_address(address),
        socket2::Type::STREAM,
        None,
    )?;
    socket.set_reuse_address(true)?;
    socket.set_send_buffer_size(send_buffer)?;
    socket.bind(&address.into())?;
    socket.listen(1024)?;
    socket.set_nonblocking(true)?;
    Ok(socket.into())
}

/// The last message a subscriber gets when its queue is full of events it may not lose.
pub fn disconnect_notice(pending: usize) -> Value {
    serde_json::json!({"event": "disconnect",
        "reason": format!("queue full: {pending} events not read")})
}

/// `GET /events`: a WebSocket subscriber (refused with 503 past `max_subscribers`).
pub async fn events(
    State(hub): State<Arc<Hub>>,
    Query(query): Query<HashMap<String, String>>,
    upgrade: WebSocketUpgrade,
) -> Response {
    let Some(admission) = hub.admit() else {
        return (
            axum::http::StatusCode::SERVICE_UNAVAILABLE,
            "too many subscribers",
        )
            .into_response();
    };
    let filter = Filter::from_query(&query);
    let limit = hub.max_request;
    upgrade
        .max_message_size(limit)
        .max_frame_size(limit)
        .on_upgrade(move |socket| serve(hub, filter, socket, admission))
}

async fn serve(hub: Arc<Hub>, filter: Filter, mut socket: WebSocket, _admission: Admission) {
    let me = Arc::new(Subscriber {
        filter,
        queue: Mutex::new(VecDeque::new()),
        notify: tokio::sync::Notify::new(),
        overflowed: AtomicBool::new(false),
        closing: AtomicBool::new(false),
    });
    if socket
        .send(Message::Text(hub.hello().into()))
        .await
        .is_err()
    {
        return;
    }
    let poses = me.filter.wants_poses();
    if poses {
        hub.metrics.pose_subscribers.fetch_add(1, Ordering::Relaxed);
    }
    if let Ok(mut list) = hub.subscribers.lock() {
        list.push(me.clone());
    }
    'connection: loop {
        tokio::select! {
            _ = me.notify.notified() => {}
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Close(_))) | None | Some(Err(_)) => break 'connection,
                Some(Ok(Message::Text(text))) => {
                    // A request: an error goes back to this subscriber alone.
                    if let Some(answer) = hub.request(text.as_str())
                        && let Ok(mut q) = me.queue.lock()
                        && q.len() < hub.limit
                    {
                        q.push_back((false, answer.to_string().into()));
                    }
                }
                Some(Ok(_)) => continue,
            },
        }
        if me.overflowed.load(Ordering::Relaxed) {
            let notice = disconnect_notice(me.queue.lock().map_or(0, |q| q.len()));
            let limit = hub.send_timeout;
            let _ = tokio::time::timeout(limit, async {
                socket
                    .send(Message::Text(notice.to_string().into()))
                    .await?;
                socket.send(Message::Close(None)).await
            })
            .await;
            break;
        }
        loop {
            let next = me.queue.lock().ok().and_then(|mut q| q.pop_front());
            let Some((_, text)) = next else { break };
            match tokio::time::timeout(
                hub.send_timeout,
                socket.send(Message::Text(text.as_ref().into())),
            )
            .await
            {
                Ok(Ok(())) => {}
                Ok(Err(_)) => break 'connection,
                Err(_) => {
                    hub.metrics.stalled.fetch_add(1, Ordering::Relaxed);
                    tracing::warn!("closed a WebSocket subscriber that stopped reading");
                    break 'connection;
                }
            }
        }
        if me.closing.load(Ordering::SeqCst) {
            let frame = axum::extract::ws::CloseFrame {
                code: axum::extract::ws::close_code::AWAY,
                reason: "engine stopping".into(),
            };
            let _ = tokio::time::timeout(hub.send_timeout, async {
                socket.send(Message::Close(Some(frame))).await?;
                // The client's answering close (or its end of the stream) completes it.
                while let Some(Ok(m)) = socket.recv().await {
                    if matches!(m, Message::Close(_)) {
                        break;
                    }
                }
                Ok::<(), axum::Error>(())
            })
            .await;
            break;
        }
    }
    if let Ok(mut list) = hub.subscribers.lock() {
        list.retain(|s| !Arc::ptr_eq(s, &me));
    }
    if poses {
        hub.metrics.pose_subscribers.fetch_sub(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn query(pairs: &[(&str, &str)]) -> HashMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn poses_go_only_to_subscribers_that_ask_for_them() {
        let pose = ("pose", Some("a"));
        let segment = ("segment", Some("a"));
        let wants = |f: &Filter, (kind, performer): (&str, Option<&str>)| f.wants(kind, performer);
        let everything = Filter::from_query(&query(&[]));
        assert!(wants(&everything, segment) && !wants(&everything, pose));
        assert!(!everything.wants_poses());
        let monitor = Filter::from_query(&query(&[("types", "segment,pose")]));
        assert!(wants(&monitor, segment) && wants(&monitor, pose) && monitor.wants_poses());
        let other = Filter::from_query(&query(&[("types", "pose"), ("performers", "b")]));
        assert!(!wants(&other, pose));
    }
}
