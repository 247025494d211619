// The motif monitor: reads the engine's WebSocket events and draws each performer.
// No dependencies and no build step; see src/engine/monitor.rs.
"use strict";

const TYPES = "segment,onset,cancel,likelihoods,pose,style,style_refused,cycle";
const WINDOW_S = 30; // seconds of timeline shown
const MAX_SEGMENTS = 200; // segments kept per performer
// Below this familiarity a style is unlike its class's training clips (recognizer::UNFAMILIAR).
const UNFAMILIAR = 0.01;
const PALETTE = ["#35608f", "#c0392b", "#2a7d3a", "#8e44ad", "#d35400", "#16a085",
  "#7f8c8d", "#b7950b"];

const state = {
  socket: null,
  classes: {}, // action -> [styles]
  restyle: false,
  performers: new Map(),
  colours: new Map(),
  retry: 500,
};

function colour(action) {
  if (action === "background") return "#aaa";
  if (!state.colours.has(action)) {
    state.colours.set(action, PALETTE[state.colours.size % PALETTE.length]);
  }
  return state.colours.get(action);
}

function el(parent, tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  parent.appendChild(node);
  return node;
}

// --- performers -------------------------------------------------------------------------

function performer(name) {
  let p = state.performers.get(name);
  if (p) return p;
  const waiting = document.getElementById("waiting");
  if (waiting) waiting.remove();
  const node = document.getElementById("performer-template").content.firstElementChild
    .cloneNode(true);
  node.dataset.performer = name;
  node.querySelector(".name").textContent = name;
  document.getElementById("performers").appendChild(node);
  p = {
    name,
    node,
    figure: node.querySelector(".figure"),
    bars: new Map(),
    segments: [],
    open: null,
    now: 0, // latest stream time seen, seconds
    fps: null, // stream frames per second, from frame and time
    pose: null,
    scale: null,
    received: null, // [count, at] for the fps counter
    onsets: 0, // onsets and cancels seen on this page
    cancels: 0,
    view: { yaw: YAW, pitch: PITCH },
  };
  orbit(p);
  setupRestyle(p);
  state.performers.set(name, p);
  return p;
}

function noteTime(p, event) {
  if (typeof event.time === "number" && typeof event.frame === "number" && event.time > 0) {
    p.fps = event.frame / event.time;
  }
  const t = event.end_time ?? event.time;
  if (typeof t === "number" && t > p.now) p.now = t;
}

function frameTime(p, frame) {
  return p.fps ? frame / p.fps : 0;
}

// --- likelihoods and phase --------------------------------------------------------------

function likelihoods(p, event) {
  const bars = p.node.querySelector(".bars");
  for (const [cls, value] of Object.entries(event.likelihoods || {})) {
    let bar = p.bars.get(cls);
    if (!bar) {
      const row = el(bars, "div", "bar");
      row.dataset.class = cls;
      el(row, "span", "label", cls);
      const track = el(row, "div", "track");
      const fill = el(track, "div", "fill");
      fill.style.background = colour(cls);
      bar = { row, fill, value: el(row, "span", "value") };
      p.bars.set(cls, bar);
    }
    bar.fill.style.width = `${(100 * value).toFixed(1)}%`;
    bar.row.dataset.value = value.toFixed(3);
    bar.value.textContent = value.toFixed(2);
  }
  const phase = typeof event.phase === "number" ? event.phase : null;
  p.node.querySelector(".phase-fill").style.width = phase === null ? "0" : `${100 * phase}%`;
  p.node.querySelector(".phase-value").textContent = phase === null ? "" : phase.toFixed(2);
  p.node.querySelector(".now").textContent = event.leader && event.leader !== "background"
    ? `· ${event.leader}` : "";
}

// --- timeline ---------------------------------------------------------------------------

function onset(p, event) {
  p.open = { action: event.action, start: frameTime(p, event.start_frame) };
  p.onsets += 1;
  p.node.querySelector('[data-counter="onsets"]').textContent = p.onsets;
  drawTimeline(p);
}

// An onset that will not become a segment: its open segment goes from the timeline.
function cancel(p, event) {
  p.cancels += 1;
  p.node.querySelector('[data-counter="cancelled"]').textContent = p.cancels;
  if (p.open && p.open.action === event.action && p.open.start === frameTime(p, event.start_frame)) {
    p.open = null;
    drawTimeline(p);
  }
}

function segment(p, event) {
  p.open = null;
  p.segments.push({
    action: event.action,
    style: event.style,
    start: event.start_time,
    end: event.end_time,
    confidence: event.confidence,
    familiarity: event.familiarity,
    styleFamiliarity: event.style_familiarity,
  });
  if (p.segments.length > MAX_SEGMENTS) p.segments.shift();
  drawTimeline(p);
}

function drawTimeline(p) {
  const track = p.node.querySelector(".timeline .track");
  const to = Math.max(p.now, WINDOW_S);
  const from = to - WINDOW_S;
  const x = (t) => `${(100 * (t - from) / WINDOW_S).toFixed(2)}%`;
  const shown = p.segments.filter((s) => s.end > from);
  track.replaceChildren();
  for (const s of shown) {
    // A style unlike its training clips (a performer the model never saw, say) is shown with a
    // question mark and dashed, so nobody takes it for a finding.
    const unlike = typeof s.styleFamiliarity === "number" && s.styleFamiliarity < UNFAMILIAR;
    const label = s.style ? `${s.action} · ${s.style}${unlike ? "?" : ""}` : s.action;
    const node = el(track, "div", unlike ? "segment unfamiliar" : "segment", label);
    node.dataset.action = s.action;
    if (s.style) node.dataset.style = s.style;
    if (typeof s.styleFamiliarity === "number") node.dataset.styleFamiliarity = s.styleFamiliarity;
    const percent = (f) => (typeof f === "number" ? `${(100 * f).toFixed(0)}%` : "-");
    node.title = `${s.action} ${s.style || ""} ${s.start.toFixed(2)}–${s.end.toFixed(2)} s` +
      ` (confidence ${s.confidence}; familiarity ${percent(s.familiarity)} /` +
      ` ${percent(s.styleFamiliarity)}${unlike ? ": style unlike its training clips" : ""})`;
    node.style.left = x(Math.max(s.start, from));
    node.style.width = `${(100 * (s.end - Math.max(s.start, from)) / WINDOW_S).toFixed(2)}%`;
    node.style.background = colour(s.action);
  }
  if (p.open && p.now > p.open.start) {
    const node = el(track, "div", "segment open", `${p.open.action}…`);
    node.dataset.action = p.open.action;
    node.style.left = x(Math.max(p.open.start, from));
    node.style.width = `${(100 * (p.now - Math.max(p.open.start, from)) / WINDOW_S).toFixed(2)}%`;
    node.style.background = colour(p.open.action);
  }
  p.node.querySelector(".axis .from").textContent = `${Math.max(from, 0).toFixed(1)} s`;
  p.node.querySelector(".axis .to").textContent = `${to.toFixed(1)} s`;
}

// --- the figure -------------------------------------------------------------------------

// The camera at start, radians: seen from the front-right, a little from above. Dragging on
// the figure turns it (each performer's on its own).
const YAW = -0.6;
const PITCH = 0.25;

function project(point, centre, scale, size, view) {
  const dx = point[0] - centre[0];
  const dy = point[1] - centre[1];
  const dz = point[2] - centre[2];
  const x = Math.cos(view.yaw) * dx - Math.sin(view.yaw) * dz;
  const depth = Math.sin(view.yaw) * dx + Math.cos(view.yaw) * dz;
  const y = dy * Math.cos(view.pitch) - depth * Math.sin(view.pitch);
  return [size / 2 + x * scale, size * 0.85 - y * scale];
}

function orbit(p) {
  let from = null;
  p.figure.addEventListener("pointerdown", (e) => {
    from = [e.clientX, e.clientY];
    p.figure.setPointerCapture(e.pointerId);
  });
  p.figure.addEventListener("pointermove", (e) => {
    if (!from) return;
    p.view.yaw += (e.clientX - from[0]) * 0.01;
    p.view.pitch = Math.max(-0.2, Math.min(1.2, p.view.pitch + (e.clientY - from[1]) * 0.01));
    from = [e.clientX, e.clientY];
    p.drawn = null;
  });
  p.figure.addEventListener("pointerup", () => { from = null; });
}

function distance(a, b) {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

function drawFigure(p) {
  const pose = p.pose;
  const canvas = p.figure;
  const g = canvas.getContext("2d");
  const size = canvas.width;
  g.clearRect(0, 0, size, size);
  if (!pose) return;
  const points = pose.joints;
  // The body: every point but the roots, which may be a reference joint left at the origin
  // (Bandai's joint_Root) while the hips travel; all points when all are roots (markers).
  const inner = points.filter((_, i) => pose.parents[i] >= 0);
  const body = inner.length > 0 ? inner : points;
  const ys = body.map((q) => q[1]);
  const floor = Math.min(...ys);
  const height = Math.max(...ys) - floor;
  // The scale follows the figure's height slowly, so it does not pump with each step.
  const wanted = height > 0 ? (0.7 * size) / (height * 1.15) : 1;
  p.scale = p.scale ? p.scale + 0.05 * (wanted - p.scale) : wanted;
  const mean = (pts, k) => pts.reduce((sum, q) => sum + q[k], 0) / pts.length;
  const root = [mean(body, 0), floor, mean(body, 2)];
  const centre = root;
  // The floor: a grid fixed in the world, sliding under the figure as it moves.
  const step = height > 0 ? Math.pow(10, Math.round(Math.log10(height / 3))) : 50;
  g.strokeStyle = "#e2e2df";
  g.lineWidth = 1;
  const reach = 2 * height;
  for (let k = -8; k <= 8; k++) {
    const gx = Math.round(root[0] / step) * step + k * step;
    const gz = Math.round(root[2] / step) * step + k * step;
    for (const [a, b] of [[[gx, floor, root[2] - reach], [gx, floor, root[2] + reach]],
      [[root[0] - reach, floor, gz], [root[0] + reach, floor, gz]]]) {
      const pa = project(a, centre, p.scale, size, p.view);
      const pb = project(b, centre, p.scale, size, p.view);
      g.beginPath();
      g.moveTo(pa[0], pa[1]);
      g.lineTo(pb[0], pb[1]);
      g.stroke();
    }
  }
  const css = getComputedStyle(document.documentElement);
  const skeleton = (pts, stroke, width, at) => {
    const screen = pts.map((q) => project(q, at, p.scale, size, p.view));
    g.strokeStyle = stroke;
    g.fillStyle = stroke;
    g.lineWidth = width;
    g.lineCap = "round";
    pose.parents.forEach((parent, i) => {
      if (parent < 0 || !screen[parent]) return;
      // A bone from a reference root far from the body is not drawn.
      if (pose.parents[parent] < 0 && distance(pts[parent], pts[i]) > 0.5 * height) return;
      g.beginPath();
      g.moveTo(screen[parent][0], screen[parent][1]);
      g.lineTo(screen[i][0], screen[i][1]);
      g.stroke();
    });
    for (const [i, [sx, sy]] of screen.entries()) {
      if (pose.parents[i] < 0 && inner.length > 0) continue;
      g.beginPath();
      g.arc(sx, sy, width * 0.9, 0, 2 * Math.PI);
      g.fill();
    }
  };
  skeleton(points, css.getPropertyValue("--input").trim() || "#35608f", 3, centre);
  if (Array.isArray(pose.restyled)) {
    // Overlaid on the received figure: the restyled root travels at the target style's speed,
    // so it drifts away over time; the pose is what is compared.
    const own = pose.restyled.filter((_, i) => pose.parents[i] >= 0);
    const its = own.length > 0 ? own : pose.restyled;
    const at = [mean(its, 0), floor, mean(its, 2)];
    g.globalAlpha = 0.8;
    skeleton(pose.restyled, css.getPropertyValue("--restyled").trim() || "#e07b22", 2, at);
    g.globalAlpha = 1;
    canvas.dataset.restyled = String(Number(canvas.dataset.restyled || 0) + 1);
  }
  canvas.dataset.poses = String(Number(canvas.dataset.poses || 0) + 1);
  canvas.dataset.frame = String(pose.frame);
  canvas.dataset.yaw = p.view.yaw.toFixed(2);
}

function poseEvent(p, event) {
  const first = !p.pose;
  p.pose = event;
  if (first) requestAnimationFrame(() => animate(p));
}

function animate(p) {
  if (p.drawn !== p.pose) {
    p.drawn = p.pose;
    drawFigure(p);
  }
  requestAnimationFrame(() => animate(p));
}

// --- re-stylisation ---------------------------------------------------------------------

function setupRestyle(p) {
  const form = p.node.querySelector("form.restyle");
  form.hidden = !state.restyle;
  const styles = [...new Set(Object.values(state.classes).flat())].sort();
  for (const name of ["from", "to"]) {
    const select = form.elements[name];
    select.replaceChildren();
    for (const s of styles) el(select, "option", "", s).value = s;
  }
  if (styles.includes("neutral")) form.elements.from.value = "neutral";
  const weight = form.elements.weight;
  const shown = form.elements["weight-value"];
  weight.oninput = () => { shown.value = Number(weight.value).toFixed(2); };
  form.onsubmit = (e) => {
    e.preventDefault();
    send({
      command: "style",
      performer: p.name,
      from: form.elements.from.value,
      to: form.elements.to.value,
      weight: Number(weight.value),
    });
  };
}

function styleAnswer(p, event) {
  const answer = p.node.querySelector(".restyle .answer");
  if (event.event === "style") {
    delete answer.dataset.refused;
    answer.textContent = `${event.from} → ${event.to} at ${event.weight}`;
  } else {
    answer.dataset.refused = "";
    answer.textContent = `refused: ${event.reason}`;
  }
}

function send(request) {
  if (state.socket && state.socket.readyState === WebSocket.OPEN) {
    state.socket.send(JSON.stringify(request));
  }
}

// --- the connection ---------------------------------------------------------------------

function handle(event) {
  if (event.event === "hello") {
    state.classes = (event.classes && event.classes.actions) || {};
    state.restyle = Boolean(event.restyle);
    Object.keys(state.classes).forEach(colour);
    document.getElementById("engine").textContent = `${event.engine} ${event.version}`;
    for (const name of event.performers || []) performer(name);
    for (const p of state.performers.values()) setupRestyle(p);
    return;
  }
  if (event.event === "error") {
    for (const p of state.performers.values()) {
      styleAnswer(p, { event: "style_refused", reason: event.message });
    }
    return;
  }
  if (typeof event.performer !== "string") return;
  const p = performer(event.performer);
  noteTime(p, event);
  switch (event.event) {
    case "likelihoods": likelihoods(p, event); drawTimeline(p); break;
    case "onset": onset(p, event); break;
    case "cancel": cancel(p, event); break;
    case "segment": segment(p, event); break;
    case "pose": poseEvent(p, event); break;
    case "style": case "style_refused": styleAnswer(p, event); break;
    default: break;
  }
}

function connect() {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const socket = new WebSocket(`${scheme}://${location.host}/events?types=${TYPES}`);
  const status = document.getElementById("connection");
  state.socket = socket;
  socket.onopen = () => {
    state.retry = 500;
    status.dataset.state = "open";
    status.textContent = "connected";
  };
  socket.onmessage = (message) => {
    try {
      handle(JSON.parse(message.data));
    } catch (e) {
      console.error("motif monitor:", e, message.data);
    }
  };
  socket.onclose = () => {
    status.dataset.state = "closed";
    status.textContent = "disconnected: retrying";
    setTimeout(connect, state.retry);
    state.retry = Math.min(state.retry * 2, 10000);
  };
}

async function poll() {
  try {
    const response = await fetch("/status", { cache: "no-store" });
    if (response.ok) {
      const s = await response.json();
      const rejected = Object.values(s.rejected || {}).reduce((a, b) => a + b, 0);
      document.getElementById("datagrams").textContent = s.datagrams;
      document.getElementById("rejected").textContent = rejected;
      document.getElementById("source-errors").textContent = s.source_errors;
      document.getElementById("subscribers").textContent = s.subscribers;
      const now = performance.now() / 1000;
      for (const [name, c] of Object.entries(s.performers || {})) {
        const p = performer(name);
        const set = (key, value) => {
          p.node.querySelector(`[data-counter="${key}"]`).textContent = value;
        };
        if (p.received) {
          const [count, at] = p.received;
          if (now > at) set("fps", ((c.received - count) / (now - at)).toFixed(1));
        }
        p.received = [c.received, now];
        set("received", c.received);
        set("dropped", c.dropped);
        set("rejected", c.wrong_channels + c.out_of_order + c.duplicated + c.non_finite);
        set("bridged", c.bridged);
      }
    }
  } catch (e) {
    // The engine is away; the WebSocket's state says so.
  }
  setTimeout(poll, 1000);
}

connect();
poll();
