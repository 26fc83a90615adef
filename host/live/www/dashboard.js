// The robot's own live view (docs/live.md). A client of the Foxglove WebSocket protocol
// (foxglove.websocket.v1) to the server that served this page: it subscribes to the channels it
// knows, decodes each message from the schema the server advertised (ros2cdr.mjs), keeps the
// latest of each and draws at most once per display frame (requestAnimationFrame).
//
// What it draws, from which topic (docs/topics.md):
//   cameras        /camera/{left,right}/image_raw, the search of /slam/search overlaid
//   map            /run/info (waypoints, outline, obstacles), /slam/features (landmarks, 2σ),
//                  /slam/step (robot estimate and truth, the path)
//   head joints    /joint_states (measured), /head/status commanded_position
//   V_S, fixation  /slam/step
//   head status    /head/status; /rosout
//   grid vehicles  /<name>/local_map, /<name>/merged_map, /<name>/moving_objects, /<name>/step
//
// For a test: window.vergenceDashboard.rendered counts the frames each panel drew from data.
import { makeDecoder } from "./ros2cdr.mjs";

const SUBPROTOCOL = "foxglove.websocket.v1";
const JOINT_WINDOW_S = 10; // the joints plot's span
const TIMELINE_WINDOW_S = 60; // the fixation timeline's span
const MAX_PATH = 20000; // steps of the path kept
const HEAD_STALE_S = 2.0; // /head/status older than this (wall time) is stale
const DEG = 180 / Math.PI;

// The types this page reads, by topic (or topic pattern): a channel of another type is not used.
const KNOWN = [
  { re: /^\/camera\/(left|right)\/image_raw$/, type: "sensor_msgs/msg/Image", on: onImage },
  { re: /^\/slam\/search$/, type: "vergence_msgs/msg/FeatureSearch", on: onSearch },
  { re: /^\/slam\/step$/, type: "vergence_msgs/msg/ActiveStep", on: onStep },
  { re: /^\/slam\/features$/, type: "vergence_msgs/msg/FeatureMap", on: onFeatures },
  { re: /^\/run\/info$/, type: "vergence_msgs/msg/RunInfo", on: onRunInfo },
  { re: /^\/run\/summary$/, type: "vergence_msgs/msg/RunSummary", on: onRunSummary },
  { re: /^\/joint_states$/, type: "sensor_msgs/msg/JointState", on: onJointState },
  { re: /^\/head\/status$/, type: "vergence_msgs/msg/HeadStatus", on: onHeadStatus },
  { re: /^\/rosout$/, type: "rcl_interfaces/msg/Log", on: onLog },
  { re: /^\/([A-Za-z0-9_]+)\/(local_map|merged_map)$/, type: "nav_msgs/msg/OccupancyGrid", on: onGrid },
  { re: /^\/([A-Za-z0-9_]+)\/moving_objects$/, type: "visualization_msgs/msg/MarkerArray", on: onObjects },
  { re: /^\/([A-Za-z0-9_]+)\/step$/, type: "vergence_msgs/msg/VehicleStep", on: onVehicleStep },
];

const COLORS = {
  text: "#e3e6ea",
  muted: "#98a1ad",
  grid: "#2d333d",
  axis: "#5b6573",
  accent: "#ff9f1a",
  good: "#3ecf6e",
  bad: "#ff4d4f",
  estimate: "#4ea8ff",
  truth: "#c9ced6",
  joints: ["#4ea8ff", "#3ecf6e", "#ff9f1a", "#e86bff"],
  kinds: { known: "#3ecf6e", prior: "#b48cff", estimated: "#4ea8ff" },
};

// ---------------------------------------------------------------------------- state

const rendered = { images: 0, map: 0, joints: 0, volumes: 0, timeline: 0, head: 0, grid: 0 };
const dashboard = {
  rendered,
  connected: false,
  connections: 0,
  banners: { server: false, head: false },
  messages: 0,
  decodeErrors: 0,
  handlerErrors: 0,
  unusedChannels: [],
  problems: [],
};
window.vergenceDashboard = dashboard;

let state;
function resetState() {
  state = {
    channels: new Map(), // channel id → {topic, schemaName, decode, known, subscription}
    subscriptions: new Map(), // subscription id → channel
    nextSubscription: 1,
    images: { left: null, right: null },
    search: null,
    searchWall: 0,
    step: null,
    path: [],
    truthPath: [],
    fixations: [], // {t, id, measured} per step
    features: null,
    runInfo: null,
    summary: null,
    joints: [], // {t, pos: {name: rad}}
    commanded: [], // {t, pos: {name: rad}}
    head: null,
    headWall: 0,
    headSeen: false,
    logs: [],
    lastError: null, // the last /rosout ERROR: {t, text}
    vehicles: new Map(), // name → {local, merged, objects, step, path: []}
    latestT: 0,
    dirty: new Set(["all"]),
  };
}
resetState();

const $ = (id) => document.getElementById(id);
const stampS = (stamp) => (stamp ? stamp.sec + stamp.nanosec * 1e-9 : 0);
const num = (v) => (typeof v === "bigint" ? Number(v) : v);
const fmt = (v, digits = 2) => (Number.isFinite(v) ? v.toFixed(digits) : "—");
const deg = (rad) => (Number.isFinite(rad) ? `${(rad * DEG).toFixed(1)}°` : "—");
const mark = (...panels) => panels.forEach((p) => state.dirty.add(p));

// A problem with what the server sent: shown in the footer (the newest, and how many), kept
// for a test (each text once, the last 20).
let problemCount = 0;
function problem(text) {
  problemCount += 1;
  if (!dashboard.problems.includes(text)) {
    dashboard.problems.push(text);
    if (dashboard.problems.length > 20) dashboard.problems.shift();
  }
  $("footer-problems").textContent = `${problemCount} problem${problemCount > 1 ? "s" : ""}, the last: ${text}`;
}

// ---------------------------------------------------------------------------- connection

let ws = null;
let retries = 0;
let retryTimer = null;

function connect() {
  retryTimer = null;
  const scheme = location.protocol === "https:" ? "wss:" : "ws:";
  try {
    ws = new WebSocket(`${scheme}//${location.host}/`, [SUBPROTOCOL]);
  } catch (e) {
    scheduleRetry();
    return;
  }
  ws.binaryType = "arraybuffer";
  ws.onopen = () => {
    // A new session (maybe a new run on the same port): everything afresh.
    resetState();
    $("grid").innerHTML = "";
    retries = 0;
    dashboard.connected = true;
    dashboard.connections += 1;
    setServerBanner(null);
    setConnection("ok", "connected");
  };
  ws.onmessage = (event) => {
    try {
      if (typeof event.data === "string") onText(event.data);
      else onBinary(new DataView(event.data));
    } catch (e) {
      dashboard.handlerErrors += 1;
      problem(`a message could not be shown: ${e.message}`);
    }
  };
  ws.onclose = () => {
    dashboard.connected = false;
    ws = null;
    setConnection("bad", "disconnected");
    setServerBanner(
      dashboard.connections > 0
        ? `Connection to the live server lost — retrying (attempt ${retries + 1})…`
        : `No connection to the live server at ${location.host} — retrying (attempt ${retries + 1})…`,
    );
    scheduleRetry();
  };
  ws.onerror = () => {}; // onclose follows and says it
}

function scheduleRetry() {
  if (retryTimer) return;
  retries += 1;
  retryTimer = setTimeout(connect, Math.min(500 * retries, 3000));
}

function setConnection(kind, text) {
  const el = $("connection");
  el.className = `pill pill-${kind}`;
  el.textContent = text;
}

function setServerBanner(text) {
  const el = $("banner-server");
  el.hidden = !text;
  if (text) el.textContent = text;
  dashboard.banners.server = Boolean(text);
}

function onText(text) {
  let m;
  try {
    m = JSON.parse(text);
  } catch {
    problem("the server sent text that is not JSON");
    return;
  }
  switch (m.op) {
    case "serverInfo":
      dashboard.serverInfo = m;
      break;
    case "advertise":
      for (const c of m.channels ?? []) advertise(c);
      updateLayout();
      break;
    case "unadvertise":
      for (const id of m.channelIds ?? []) unadvertise(id);
      updateLayout();
      break;
    case "status":
      if (m.level >= 1) problem(`server: ${m.message}`);
      break;
    default:
      break; // time and ops of capabilities this page does not use
  }
}

function advertise(c) {
  if (state.channels.has(c.id)) unadvertise(c.id);
  const entry = { id: c.id, topic: c.topic, schemaName: c.schemaName, known: null, match: null };
  state.channels.set(c.id, entry);
  const known = KNOWN.find((k) => k.re.test(c.topic));
  if (!known) return;
  if (c.schemaName !== known.type || c.encoding !== "cdr" || c.schemaEncoding !== "ros2msg") {
    dashboard.unusedChannels.push(c.topic);
    problem(`${c.topic}: ${c.schemaName} (${c.encoding}), expected ${known.type} (cdr): not shown`);
    return;
  }
  try {
    entry.decode = makeDecoder(c.schemaName, c.schema);
  } catch (e) {
    problem(`${c.topic}: cannot read its schema (${e.message}): not shown`);
    return;
  }
  entry.known = known;
  entry.match = known.re.exec(c.topic);
  entry.subscription = state.nextSubscription++;
  state.subscriptions.set(entry.subscription, entry);
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: entry.subscription, channelId: c.id }] }));
}

function unadvertise(id) {
  const entry = state.channels.get(id);
  if (!entry) return;
  state.channels.delete(id);
  if (entry.subscription !== undefined) state.subscriptions.delete(entry.subscription);
}

function onBinary(view) {
  if (view.byteLength < 1 || view.getUint8(0) !== 0x01) return; // time and others: not used
  if (view.byteLength < 13) return;
  const entry = state.subscriptions.get(view.getUint32(1, true));
  if (!entry || !entry.decode) return;
  let message;
  try {
    message = entry.decode(new Uint8Array(view.buffer, view.byteOffset + 13, view.byteLength - 13));
  } catch (e) {
    dashboard.decodeErrors += 1;
    problem(`${entry.topic}: ${e.message}`);
    return;
  }
  dashboard.messages += 1;
  try {
    entry.known.on(message, entry.match);
  } catch (e) {
    dashboard.handlerErrors += 1;
    problem(`${entry.topic}: ${e.message}`);
  }
}

// Which sections the advertised channels call for: the vision run's, the grid vehicles', both.
function updateLayout() {
  const topics = [...state.channels.values()].map((c) => c.topic);
  const vision = topics.some((t) => /^\/(camera|slam|joint_states|head)\//.test(t) || t === "/joint_states");
  const names = new Set();
  for (const t of topics) {
    const m = /^\/([A-Za-z0-9_]+)\/(local_map|merged_map|moving_objects)$/.exec(t);
    if (m) names.add(m[1]);
  }
  $("vision").hidden = !vision;
  // The head alone (head monitor --live): its joints and status, no empty camera panels.
  const headOnly = vision && !topics.some((t) => /^\/(camera|slam)\//.test(t));
  $("vision").classList.toggle("head-only", headOnly);
  $("waiting").hidden = vision || names.size > 0;
  for (const name of names) vehicle(name);
  $("grid").hidden = names.size === 0;
  $("footer-channels").textContent = `${topics.length} channels, ${state.subscriptions.size} shown`;
  mark("all");
}

// ---------------------------------------------------------------------------- handlers

function noteTime(t) {
  if (t > state.latestT) state.latestT = t;
}

function onImage(m, match) {
  state.images[match[1]] = m;
  mark("images");
}

function onSearch(m) {
  state.search = m;
  state.searchWall = performance.now();
  mark("images");
}

function onStep(m) {
  const t = stampS(m.header.stamp);
  noteTime(t);
  state.step = m;
  state.path.push([m.estimate.x_m, m.estimate.z_m]);
  if (Number.isFinite(m.truth.x_m)) state.truthPath.push([m.truth.x_m, m.truth.z_m]);
  if (state.path.length > MAX_PATH) state.path.splice(0, state.path.length - MAX_PATH);
  if (state.truthPath.length > MAX_PATH) state.truthPath.splice(0, state.truthPath.length - MAX_PATH);
  state.fixations.push({ t, id: m.has_fixation ? m.fixated_id : null, measured: m.measured });
  while (state.fixations.length > 0 && state.fixations[0].t < t - TIMELINE_WINDOW_S - 5) state.fixations.shift();
  mark("map", "volumes", "timeline", "header");
}

function onFeatures(m) {
  state.features = m;
  mark("map");
}

function onRunInfo(m) {
  state.runInfo = m;
  mark("map", "header");
}

function onRunSummary(m) {
  state.summary = m;
  mark("header");
}

function onJointState(m) {
  const t = stampS(m.header.stamp);
  noteTime(t);
  const pos = {};
  m.name.forEach((n, i) => (pos[n] = m.position[i]));
  state.joints.push({ t, pos });
  trim(state.joints, t - JOINT_WINDOW_S - 1);
  mark("joints");
  if (!state.head) mark("head");
}

function onHeadStatus(m) {
  const t = stampS(m.header.stamp);
  noteTime(t);
  state.head = m;
  state.headWall = performance.now();
  state.headSeen = true;
  const pos = {};
  m.axis_names.forEach((n, i) => (pos[n] = m.commanded_position[i]));
  state.commanded.push({ t, pos });
  trim(state.commanded, t - JOINT_WINDOW_S - 1);
  mark("head", "joints");
}

function onLog(m) {
  const t = stampS(m.stamp);
  const error = m.level >= 40;
  state.logs.push({ t, level: m.level, text: m.msg });
  if (state.logs.length > 50) state.logs.shift();
  if (error) state.lastError = { t, text: m.msg };
  mark("head");
}

function vehicle(name) {
  if (!state.vehicles.has(name)) {
    state.vehicles.set(name, { local: null, merged: null, objects: null, step: null, path: [] });
    buildVehiclePanels(name);
  }
  return state.vehicles.get(name);
}

function onGrid(m, match) {
  const v = vehicle(match[1]);
  v[match[2] === "local_map" ? "local" : "merged"] = { msg: m, image: null };
  mark("grid");
}

function onObjects(m, match) {
  vehicle(match[1]).objects = m;
  mark("grid");
}

function onVehicleStep(m, match) {
  if (!state.vehicles.has(match[1])) return; // a vehicle's step without its maps: not shown
  const v = vehicle(match[1]);
  v.step = m;
  v.path.push([m.local.x, m.local.y]);
  if (v.path.length > MAX_PATH) v.path.shift();
  mark("grid");
}

function trim(list, before) {
  let k = 0;
  while (k < list.length && list[k].t < before) ++k;
  if (k > 0) list.splice(0, k);
}

// ---------------------------------------------------------------------------- drawing helpers

// A canvas sized to its box at the display's pixel ratio; the context in CSS pixels.
function prepare(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.floor(canvas.clientWidth));
  const h = Math.max(1, Math.floor(canvas.clientHeight));
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  ctx.font = "12px system-ui, 'DejaVu Sans', sans-serif";
  ctx.textBaseline = "middle";
  return { ctx, w, h };
}

// About `count` round tick values from lo to hi.
function ticks(lo, hi, count) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= raw) ?? 10 * mag;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  return out;
}

// A tick's value with as many decimals as its step has (2.5 → one).
function tickText(v, step) {
  let digits = 0;
  while (digits < 4 && Math.abs(step * 10 ** digits - Math.round(step * 10 ** digits)) > 1e-6 * 10 ** digits) ++digits;
  return v.toFixed(digits);
}

// Axes of a plot: the box in CSS pixels, value ranges, labels with their units. Returns the
// value → pixel maps.
function axes(ctx, box, xr, yr, xLabel, yLabel, opts = {}) {
  const sx = (v) => box.x + ((v - xr[0]) / (xr[1] - xr[0])) * box.w * (opts.flipX ? -1 : 1) + (opts.flipX ? box.w : 0);
  const sy = (v) => box.y + box.h - ((v - yr[0]) / (yr[1] - yr[0])) * box.h;
  ctx.save();
  ctx.strokeStyle = COLORS.grid;
  ctx.fillStyle = COLORS.muted;
  ctx.lineWidth = 1;
  const xt = ticks(xr[0], xr[1], opts.xTicks ?? Math.max(2, Math.floor(box.w / 70)));
  const yt = ticks(yr[0], yr[1], opts.yTicks ?? Math.max(2, Math.floor(box.h / 40)));
  const xs = xt.length > 1 ? xt[1] - xt[0] : 1;
  const ys = yt.length > 1 ? yt[1] - yt[0] : 1;
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const v of xt) {
    const x = Math.round(sx(v)) + 0.5;
    if (opts.grid !== false) {
      ctx.beginPath();
      ctx.moveTo(x, box.y);
      ctx.lineTo(x, box.y + box.h);
      ctx.stroke();
    }
    if (opts.xTickLabels !== false) ctx.fillText(tickText(v, xs), x, box.y + box.h + 3);
  }
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const v of yt) {
    const y = Math.round(sy(v)) + 0.5;
    if (opts.grid !== false) {
      ctx.beginPath();
      ctx.moveTo(box.x, y);
      ctx.lineTo(box.x + box.w, y);
      ctx.stroke();
    }
    if (opts.yTickLabels !== false) ctx.fillText(tickText(v, ys), box.x - 4, y);
  }
  ctx.strokeStyle = COLORS.axis;
  ctx.strokeRect(box.x + 0.5, box.y + 0.5, box.w, box.h);
  ctx.fillStyle = COLORS.text;
  richText(ctx, xLabel, box.x + box.w / 2, box.y + box.h + 17);
  // The y label along the canvas' left edge, reading upwards.
  ctx.save();
  ctx.translate(2, box.y + box.h / 2);
  ctx.rotate(-Math.PI / 2);
  richText(ctx, yLabel, 0, 0);
  ctx.restore();
  ctx.restore();
  return { sx, sy };
}

// Text with subscripts written as _{...} ("V_{S} / cm³"), centred on (x, y) of the current
// transform, its top at y.
function richText(ctx, text, x, y) {
  const parts = text.split(/(_\{[^}]*\})/).filter((p) => p !== "");
  const base = ctx.font;
  const small = base.replace(/(\d+(\.\d+)?)px/, (_, n) => `${Math.round(Number(n) * 0.75)}px`);
  const measure = (p) => {
    ctx.font = p.startsWith("_{") ? small : base;
    return ctx.measureText(p.startsWith("_{") ? p.slice(2, -1) : p).width;
  };
  const total = parts.reduce((sum, p) => sum + measure(p), 0);
  let at = x - total / 2;
  ctx.textAlign = "left";
  ctx.textBaseline = "top";
  for (const p of parts) {
    const sub = p.startsWith("_{");
    const w = measure(p);
    ctx.fillText(sub ? p.slice(2, -1) : p, at, sub ? y + 5 : y);
    at += w;
  }
  ctx.font = base;
}

function message(ctx, w, h, text) {
  ctx.save();
  ctx.fillStyle = COLORS.muted;
  ctx.textAlign = "center";
  ctx.font = "italic 13px system-ui, 'DejaVu Sans', sans-serif";
  ctx.fillText(text, w / 2, h / 2);
  ctx.restore();
}

// The ellipse of `k` standard deviations of a 2×2 covariance [[a, b], [b, c]]: radii and angle.
function ellipseOf(a, b, c, k) {
  const tr = (a + c) / 2;
  const d = Math.sqrt(Math.max(0, ((a - c) / 2) ** 2 + b * b));
  const l1 = Math.max(0, tr + d);
  const l2 = Math.max(0, tr - d);
  const angle = Math.abs(b) < 1e-300 && a >= c ? 0 : Math.atan2(l1 - a, b);
  return { r1: k * Math.sqrt(l1), r2: k * Math.sqrt(l2), angle: Number.isFinite(angle) ? angle : 0 };
}

// ---------------------------------------------------------------------------- cameras

const imageCanvases = { left: document.createElement("canvas"), right: document.createElement("canvas") };
const imageBuffers = { left: null, right: null };

// The image's pixels as RGBA in its offscreen canvas; false for an encoding not shown.
function toOffscreen(side, m) {
  const w = m.width;
  const h = m.height;
  const src = m.data;
  const step = m.step;
  const channels = { mono8: 1, bgr8: 3, rgb8: 3, bgra8: 4, rgba8: 4 }[m.encoding];
  if (!channels || w === 0 || h === 0 || step < w * channels || src.length < step * h) return false;
  const off = imageCanvases[side];
  if (off.width !== w || off.height !== h) {
    off.width = w;
    off.height = h;
    imageBuffers[side] = null;
  }
  const octx = off.getContext("2d");
  if (!imageBuffers[side]) imageBuffers[side] = octx.createImageData(w, h);
  const out = imageBuffers[side].data;
  const bgr = m.encoding.startsWith("bgr");
  for (let y = 0; y < h; ++y) {
    let i = y * step;
    let o = y * w * 4;
    for (let x = 0; x < w; ++x, i += channels, o += 4) {
      if (channels === 1) {
        out[o] = out[o + 1] = out[o + 2] = src[i];
      } else if (bgr) {
        out[o] = src[i + 2];
        out[o + 1] = src[i + 1];
        out[o + 2] = src[i];
      } else {
        out[o] = src[i];
        out[o + 1] = src[i + 1];
        out[o + 2] = src[i + 2];
      }
      out[o + 3] = 255;
    }
  }
  octx.putImageData(imageBuffers[side], 0, 0);
  return true;
}

function drawCamera(side) {
  const { ctx, w, h } = prepare($(`cam-${side}`));
  const m = state.images[side];
  if (!m) {
    message(ctx, w, h, `no image yet (/camera/${side}/image_raw)`);
    return false;
  }
  $(`cap-${side}`).textContent = `${m.width}×${m.height} ${m.encoding} · t = ${fmt(stampS(m.header.stamp), 1)} s`;
  if (!toOffscreen(side, m)) {
    message(ctx, w, h, `encoding ${m.encoding} is not shown`);
    return false;
  }
  // The image fitted into the box left after the pixel axes.
  const margin = { l: 34, r: 4, t: 4, b: 20 };
  const scale = Math.min((w - margin.l - margin.r) / m.width, (h - margin.t - margin.b) / m.height);
  const box = { x: margin.l, y: margin.t, w: m.width * scale, h: m.height * scale };
  ctx.imageSmoothingEnabled = scale < 1;
  ctx.drawImage(imageCanvases[side], box.x, box.y, box.w, box.h);
  // Pixel axes: u right, v down.
  ctx.save();
  ctx.fillStyle = COLORS.muted;
  ctx.strokeStyle = COLORS.axis;
  ctx.strokeRect(box.x - 0.5, box.y - 0.5, box.w + 1, box.h + 1);
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  const ut = ticks(0, m.width, Math.max(2, Math.floor(box.w / 70)));
  for (const u of ut) {
    const x = box.x + u * scale;
    ctx.fillRect(x, box.y + box.h, 1, 4);
    ctx.fillText(u === ut[ut.length - 1] ? `${u} u/px` : `${u}`, Math.min(x, box.x + box.w - 20), box.y + box.h + 5);
  }
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const v of ticks(0, m.height, Math.max(2, Math.floor(box.h / 50)))) {
    const y = box.y + v * scale;
    ctx.fillRect(box.x - 4, y, 4, 1);
    ctx.fillText(`${v}`, box.x - 6, Math.min(Math.max(y, box.y + 6), box.y + box.h - 4));
  }
  ctx.save();
  ctx.translate(8, box.y + box.h / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.textAlign = "center";
  ctx.fillText("v / px", 0, 0);
  ctx.restore();
  ctx.restore();
  drawSearch(ctx, side, box, scale);
  return true;
}

// The fixated feature's search (§III-B): the ellipse of n_sigma of the innovation covariance
// projected into this image, its centre (the prediction) and the match.
function drawSearch(ctx, side, box, scale) {
  const s = state.search;
  if (!s) return;
  const age = (performance.now() - state.searchWall) / 1000;
  const e = s[side];
  const el = ellipseOf(e.cov_uu_px2, e.cov_uv_px2, e.cov_vv_px2, s.n_sigma);
  const px = (u) => box.x + u * scale;
  const py = (v) => box.y + v * scale;
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x, box.y, box.w, box.h);
  ctx.clip();
  ctx.globalAlpha = age > 2 ? 0.45 : 1;
  const color = s.found ? COLORS.good : COLORS.bad;
  ctx.strokeStyle = color;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.ellipse(px(e.u_px), py(e.v_px), Math.max(2, el.r1 * scale), Math.max(2, el.r2 * scale), el.angle, 0, 2 * Math.PI);
  ctx.stroke();
  // The prediction: a cross.
  ctx.strokeStyle = COLORS.accent;
  ctx.lineWidth = 1.5;
  const cx = px(e.u_px);
  const cy = py(e.v_px);
  ctx.beginPath();
  ctx.moveTo(cx - 6, cy);
  ctx.lineTo(cx + 6, cy);
  ctx.moveTo(cx, cy - 6);
  ctx.lineTo(cx, cy + 6);
  ctx.stroke();
  const matched = side === "left" ? s.left_matched : s.right_matched;
  if (matched) {
    const mu = side === "left" ? s.left_match_u_px : s.right_match_u_px;
    const mv = side === "left" ? s.left_match_v_px : s.right_match_v_px;
    ctx.strokeStyle = "#00e5ff";
    ctx.lineWidth = 2;
    ctx.strokeRect(px(mu) - 7, py(mv) - 7, 14, 14);
  }
  // The label, kept inside the image.
  const text = `#${s.feature_id} ${s.found ? "found" : s.failure || "not found"} (${s.n_sigma}σ)`;
  ctx.font = "bold 12px system-ui, 'DejaVu Sans', sans-serif";
  const tw = ctx.measureText(text).width;
  const lx = Math.min(Math.max(cx - tw / 2, box.x + 2), box.x + box.w - tw - 2);
  let ly = cy - Math.max(10, el.r2 * scale, el.r1 * scale) - 12;
  if (ly < box.y + 10) ly = cy + Math.max(el.r1, el.r2) * scale + 14;
  ctx.fillStyle = "rgba(0,0,0,0.6)";
  ctx.fillRect(lx - 3, ly - 9, tw + 6, 18);
  ctx.fillStyle = color;
  ctx.textBaseline = "middle";
  ctx.fillText(text, lx, ly);
  ctx.restore();
}

// ---------------------------------------------------------------------------- map

function drawMap() {
  const { ctx, w, h } = prepare($("map"));
  const info = state.runInfo;
  const fm = state.features;
  const step = state.step;
  // Everything to show, in W's (x, z).
  const pts = [];
  if (info) {
    for (const p of info.waypoints) pts.push([p.x_m, p.z_m]);
    for (const s of info.scene_outline) pts.push([s.x0_m, s.z0_m], [s.x1_m, s.z1_m]);
    for (const o of info.obstacles) pts.push([o.x_m, o.z_m]);
  }
  // A landmark still far from known (its 2σ ellipse over 2 m) does not stretch the view; it is
  // drawn if it falls inside.
  let wide = 0;
  if (fm) {
    for (const f of fm.features) {
      const c = f.covariance;
      if (ellipseOf(c[0], c[2], c[8], 2).r1 > 2) ++wide;
      else pts.push([f.position.x, f.position.z]);
    }
  }
  for (const p of state.path) pts.push(p);
  for (const p of state.truthPath) pts.push(p);
  if (pts.length === 0) {
    message(ctx, w, h, "no map yet (/run/info, /slam/features, /slam/step)");
    return false;
  }
  let [x0, x1, z0, z1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [x, z] of pts) {
    if (!Number.isFinite(x) || !Number.isFinite(z)) continue;
    x0 = Math.min(x0, x);
    x1 = Math.max(x1, x);
    z0 = Math.min(z0, z);
    z1 = Math.max(z1, z);
  }
  // At least 4 m by 4 m, a margin of 0.75 m, and the same scale on both axes.
  const pad = 0.75;
  const cxm = (x0 + x1) / 2;
  const czm = (z0 + z1) / 2;
  let spanX = Math.max(4, x1 - x0 + 2 * pad);
  let spanZ = Math.max(4, z1 - z0 + 2 * pad);
  const box = { x: 46, y: 8, w: w - 56, h: h - 46 };
  if (box.w < 20 || box.h < 20) return false;
  const mPerPx = Math.max(spanX / box.w, spanZ / box.h);
  spanX = mPerPx * box.w;
  spanZ = mPerPx * box.h;
  // Top view from above: z up the screen, x (left of the robot) to the screen's left.
  const xr = [cxm - spanX / 2, cxm + spanX / 2];
  const zr = [czm - spanZ / 2, czm + spanZ / 2];
  const { sx, sy } = axes(ctx, box, xr, zr, "← x / m (W: left)", "z / m (W: forward) →", { flipX: true });
  const s = 1 / mPerPx;
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x, box.y, box.w, box.h);
  ctx.clip();
  ctx.lineJoin = "round";
  if (info) {
    ctx.strokeStyle = "#6b7582";
    ctx.lineWidth = 2;
    for (const seg of info.scene_outline) {
      ctx.beginPath();
      ctx.moveTo(sx(seg.x0_m), sy(seg.z0_m));
      ctx.lineTo(sx(seg.x1_m), sy(seg.z1_m));
      ctx.stroke();
    }
    ctx.fillStyle = "#8a6a4a";
    for (const o of info.obstacles) {
      ctx.fillRect(sx(o.x_m) - 5, sy(o.z_m) - 5, 10, 10);
      ctx.fillStyle = COLORS.muted;
      ctx.fillText(o.label, sx(o.x_m) + 8, sy(o.z_m));
      ctx.fillStyle = "#8a6a4a";
    }
    // Waypoints in plan order, numbered.
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = "#6b7582";
    ctx.lineWidth = 1;
    ctx.beginPath();
    info.waypoints.forEach((p, i) => (i === 0 ? ctx.moveTo(sx(p.x_m), sy(p.z_m)) : ctx.lineTo(sx(p.x_m), sy(p.z_m))));
    ctx.stroke();
    ctx.setLineDash([]);
    info.waypoints.forEach((p, i) => {
      ctx.fillStyle = "#2a3340";
      ctx.strokeStyle = COLORS.accent;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(sx(p.x_m), sy(p.z_m), 8, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
      ctx.fillStyle = COLORS.text;
      ctx.textAlign = "center";
      ctx.fillText(String(i + 1), sx(p.x_m), sy(p.z_m) + 0.5);
    });
  }
  // The path: truth (light, dashed) and the estimate.
  const line = (list, color, dash) => {
    if (list.length < 2) return;
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.5;
    ctx.setLineDash(dash);
    ctx.beginPath();
    list.forEach(([x, z], i) => (i === 0 ? ctx.moveTo(sx(x), sy(z)) : ctx.lineTo(sx(x), sy(z))));
    ctx.stroke();
    ctx.setLineDash([]);
  };
  line(state.truthPath, COLORS.truth, [5, 4]);
  line(state.path, COLORS.estimate, []);
  // The landmarks with their 2σ ellipses in (x, z) (the marginal of their covariance).
  const fixated = step && step.has_fixation ? step.fixated_id : null;
  if (fm) {
    ctx.textAlign = "left";
    const labelled = []; // where ids were written: no two closer than 14 px
    for (const f of fm.features) {
      const c = f.covariance;
      const el = ellipseOf(c[0], c[2], c[8], 2);
      const x = sx(f.position.x);
      const y = sy(f.position.z);
      const color = f.id === fixated ? COLORS.accent : COLORS.kinds[f.kind] ?? COLORS.estimated;
      ctx.strokeStyle = color;
      ctx.lineWidth = f.id === fixated ? 2 : 1.2;
      ctx.beginPath();
      // Flipped x on the screen: the angle mirrors.
      ctx.ellipse(x, y, Math.max(1, el.r1 * s), Math.max(1, el.r2 * s), Math.PI + el.angle, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.fillStyle = color;
      ctx.beginPath();
      ctx.arc(x, y, 3, 0, 2 * Math.PI);
      ctx.fill();
      if (f.id === fixated || labelled.every(([lx, ly]) => Math.hypot(lx - x, ly - y) > 14)) {
        ctx.fillText(String(f.id), x + 5, y - 7);
        labelled.push([x, y]);
      }
      if (f.has_truth) {
        ctx.strokeStyle = COLORS.truth;
        ctx.lineWidth = 1;
        const tx = sx(f.truth.x);
        const ty = sy(f.truth.z);
        ctx.beginPath();
        ctx.moveTo(tx - 3, ty - 3);
        ctx.lineTo(tx + 3, ty + 3);
        ctx.moveTo(tx - 3, ty + 3);
        ctx.lineTo(tx + 3, ty - 3);
        ctx.stroke();
      }
    }
  }
  // The robot: truth (outline) and estimate (filled, with its 2σ ellipse), heading φ from +z
  // towards +x; the gaze to the fixated feature.
  const robot = (pose, fill, stroke) => {
    const x = sx(pose.x_m);
    const y = sy(pose.z_m);
    // On the screen x is flipped: a heading φ (from +z towards +x) points up and to the left.
    const dx = -Math.sin(pose.phi_rad);
    const dy = -Math.cos(pose.phi_rad);
    const r = 11;
    ctx.beginPath();
    ctx.moveTo(x + dx * r, y + dy * r);
    ctx.lineTo(x - dx * r * 0.6 - dy * r * 0.6, y - dy * r * 0.6 + dx * r * 0.6);
    ctx.lineTo(x - dx * r * 0.6 + dy * r * 0.6, y - dy * r * 0.6 - dx * r * 0.6);
    ctx.closePath();
    if (fill) {
      ctx.fillStyle = fill;
      ctx.fill();
    }
    ctx.strokeStyle = stroke;
    ctx.lineWidth = 1.5;
    ctx.stroke();
  };
  if (step) {
    if (fixated !== null && fm) {
      const f = fm.features.find((g) => g.id === fixated);
      if (f) {
        ctx.strokeStyle = COLORS.accent;
        ctx.setLineDash([2, 3]);
        ctx.lineWidth = 1;
        ctx.beginPath();
        ctx.moveTo(sx(step.estimate.x_m), sy(step.estimate.z_m));
        ctx.lineTo(sx(f.position.x), sy(f.position.z));
        ctx.stroke();
        ctx.setLineDash([]);
      }
    }
    if (Number.isFinite(step.truth.x_m)) robot(step.truth, null, COLORS.truth);
    const c = step.pose_covariance;
    const el = ellipseOf(c[0], c[1], c[4], 2);
    ctx.strokeStyle = COLORS.estimate;
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.ellipse(sx(step.estimate.x_m), sy(step.estimate.z_m), Math.max(1, el.r1 * s), Math.max(1, el.r2 * s), Math.PI + el.angle, 0, 2 * Math.PI);
    ctx.stroke();
    robot(step.estimate, COLORS.estimate, "#d8ecff");
  }
  ctx.restore();
  // Legend.
  ctx.save();
  ctx.textAlign = "left";
  ctx.font = "11px system-ui, 'DejaVu Sans', sans-serif";
  const legend = [
    [COLORS.estimate, "estimate (2σ)"],
    [COLORS.truth, "truth"],
    [COLORS.kinds.estimated, "landmark (2σ)"],
    [COLORS.accent, "fixated · waypoint"],
  ];
  let ly = box.y + 10;
  ctx.fillStyle = "rgba(20,23,28,0.75)";
  ctx.fillRect(box.x + 4, box.y + 3, 118, legend.length * 15 + 4);
  for (const [color, text] of legend) {
    ctx.fillStyle = color;
    ctx.fillRect(box.x + 9, ly - 4, 10, 8);
    ctx.fillStyle = COLORS.text;
    ctx.fillText(text, box.x + 24, ly);
    ly += 15;
  }
  ctx.restore();
  const nf = fm ? fm.features.length : 0;
  $("cap-map").textContent = fm
    ? `${nf} landmarks ${fm.caption === "live"
        ? `at t = ${fmt(stampS(fm.header.stamp), 1)} s`
        : `at “${fm.caption}”`}${wide ? ` (${wide} uncertain)` : ""}`
    : `no landmarks yet · ${state.path.length} steps`;
  return true;
}

// ---------------------------------------------------------------------------- joints

const AXES = ["head_pan", "head_elevation", "head_vergence_left", "head_vergence_right"];
const AXIS_LABELS = { head_pan: "pan", head_elevation: "elevation", head_vergence_left: "vergence L", head_vergence_right: "vergence R" };

function drawJoints() {
  const { ctx, w, h } = prepare($("joints"));
  const now = state.latestT;
  const measured = state.joints;
  if (measured.length === 0 && state.commanded.length === 0) {
    message(ctx, w, h, "no joint angles yet (/joint_states)");
    return false;
  }
  const names = [...new Set([...AXES, ...measured.flatMap((j) => Object.keys(j.pos))])].filter(
    (n) => measured.some((j) => n in j.pos) || state.commanded.some((c) => Number.isFinite(c.pos[n])),
  );
  let lo = Infinity;
  let hi = -Infinity;
  const visit = (list) => {
    for (const e of list) {
      if (e.t < now - JOINT_WINDOW_S) continue;
      for (const n of names) {
        const v = e.pos[n];
        if (Number.isFinite(v)) {
          lo = Math.min(lo, v * DEG);
          hi = Math.max(hi, v * DEG);
        }
      }
    }
  };
  visit(measured);
  visit(state.commanded);
  if (!(hi >= lo)) {
    lo = -10;
    hi = 10;
  }
  const mid = (lo + hi) / 2;
  const span = Math.max(10, (hi - lo) * 1.15);
  const box = { x: 48, y: 36, w: w - 58, h: h - 74 };
  const { sx, sy } = axes(ctx, box, [-JOINT_WINDOW_S, 0], [mid - span / 2, mid + span / 2], "time before the latest message / s", "angle / deg");
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x, box.y, box.w, box.h);
  ctx.clip();
  names.forEach((n, k) => {
    const color = COLORS.joints[k % COLORS.joints.length];
    const trace = (list, dash, width) => {
      ctx.strokeStyle = color;
      ctx.setLineDash(dash);
      ctx.lineWidth = width;
      ctx.beginPath();
      let pen = false;
      for (const e of list) {
        const v = e.pos[n];
        if (!Number.isFinite(v)) {
          pen = false;
          continue;
        }
        const x = sx(e.t - now);
        const y = sy(v * DEG);
        if (pen) ctx.lineTo(x, y);
        else ctx.moveTo(x, y);
        pen = true;
      }
      ctx.stroke();
    };
    trace(state.commanded, [6, 4], 1.3);
    trace(measured, [], 2);
  });
  ctx.setLineDash([]);
  ctx.restore();
  // Legend above the plot: one colour per axis; solid measured, dashed commanded.
  ctx.save();
  ctx.textAlign = "left";
  let x = box.x;
  names.forEach((n, k) => {
    const color = COLORS.joints[k % COLORS.joints.length];
    ctx.fillStyle = color;
    ctx.fillRect(x, 8, 14, 3);
    ctx.fillStyle = COLORS.text;
    const label = AXIS_LABELS[n] ?? n;
    ctx.fillText(label, x + 18, 10);
    x += 26 + ctx.measureText(label).width;
  });
  ctx.fillStyle = COLORS.muted;
  ctx.fillText(
    state.headSeen ? "solid: measured · dashed: commanded" : "measured; no commanded (no /head/status)",
    box.x, 26);
  ctx.restore();
  $("cap-joints").textContent = `last ${JOINT_WINDOW_S} s · t = ${fmt(now, 1)} s`;
  return true;
}

// ---------------------------------------------------------------------------- V_S, fixation

function drawVolumes() {
  const { ctx, w, h } = prepare($("volumes"));
  const step = state.step;
  if (!step) {
    message(ctx, w, h, "no filter step yet (/slam/step)");
    return false;
  }
  const ids = Array.from(step.visible_ids);
  const vs = Array.from(step.visible_volumes, (v) => v * 1e6); // m³ → cm³
  $("cap-vs").textContent = `${ids.length} visible · t = ${fmt(stampS(step.header.stamp), 1)} s`;
  if (ids.length === 0) {
    message(ctx, w, h, "no visible feature");
    return true;
  }
  const order = ids.map((id, i) => [id, vs[i]]).sort((a, b) => a[0] - b[0]);
  const top = Math.max(...vs.filter(Number.isFinite), 1e-9) * 1.15;
  const box = { x: 48, y: 6, w: w - 56, h: h - 42 };
  const { sy } = axes(ctx, box, [0, order.length], [0, top], "visible feature id (orange: fixated)", "V_{S} / cm³",
    { xTicks: 1, xTickLabels: false, yTicks: 3 });
  const bw = box.w / order.length;
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  order.forEach(([id, v], i) => {
    const x = box.x + i * bw;
    const fixated = step.has_fixation && id === step.fixated_id;
    ctx.fillStyle = fixated ? COLORS.accent : COLORS.estimate;
    const y = sy(Number.isFinite(v) ? v : 0);
    ctx.fillRect(x + bw * 0.15, y, bw * 0.7, box.y + box.h - y);
    ctx.fillStyle = COLORS.text;
    if (bw > 14) ctx.fillText(String(id), x + bw / 2, box.y + box.h + 3);
  });
  return true;
}

function drawTimeline() {
  const { ctx, w, h } = prepare($("timeline"));
  const list = state.fixations;
  if (list.length === 0) {
    message(ctx, w, h, "no fixation yet (/slam/step)");
    return false;
  }
  const now = list[list.length - 1].t;
  const t0 = Math.max(0, now - TIMELINE_WINDOW_S);
  const shown = list.filter((e) => e.t >= t0 - 1);
  const ids = [...new Set(shown.filter((e) => e.id !== null).map((e) => e.id))].sort((a, b) => a - b);
  const rows = Math.max(1, ids.length);
  const box = { x: 48, y: 4, w: w - 56, h: h - 40 };
  const { sx } = axes(ctx, box, [t0, Math.max(t0 + 10, now)], [0, rows], "run time / s", "feature id",
    { yTicks: 1, yTickLabels: false });
  const rh = box.h / rows;
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  const fontPx = Math.min(12, Math.max(8, rh - 1));
  ctx.font = `${fontPx}px system-ui, 'DejaVu Sans', sans-serif`;
  ids.forEach((id, r) => {
    ctx.fillStyle = COLORS.muted;
    if (rh >= 8 || r % Math.ceil(8 / rh) === 0) ctx.fillText(`#${id}`, box.x - 4, box.y + box.h - (r + 0.5) * rh);
  });
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x, box.y, box.w, box.h);
  ctx.clip();
  for (let k = 0; k < shown.length; ++k) {
    const e = shown[k];
    if (e.id === null) continue;
    const t1 = k + 1 < shown.length ? shown[k + 1].t : e.t + 0.2;
    const r = ids.indexOf(e.id);
    const x = sx(e.t);
    const y = box.y + box.h - (r + 1) * rh;
    ctx.fillStyle = e.measured ? COLORS.accent : "rgba(255,77,79,0.8)";
    ctx.fillRect(x, y + rh * 0.15, Math.max(1, sx(t1) - x), Math.max(1, rh * 0.7));
  }
  ctx.restore();
  ctx.textAlign = "right";
  ctx.font = "11px system-ui, 'DejaVu Sans', sans-serif";
  $("cap-timeline").textContent = `last ${TIMELINE_WINDOW_S} s · orange measured, red not found`;
  return true;
}

// ---------------------------------------------------------------------------- head status

const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);

function drawHead() {
  const el = $("head-status");
  const m = state.head;
  const stale = m && (performance.now() - state.headWall) / 1000 > HEAD_STALE_S;
  if (!m) {
    // Without the controller's status, its angles as /joint_states has them.
    const j = state.joints[state.joints.length - 1];
    const rows = j
      ? Object.entries(j.pos)
          .map(([n, v]) => `<tr><td>${esc(AXIS_LABELS[n] ?? n)}</td><td class="num">${deg(v)}</td></tr>`)
          .join("")
      : "";
    el.innerHTML =
      '<p class="none">no head controller status (no /head/status on this server): mode, faults and link not known</p>' +
      (rows ? `<table><tr><th>axis</th><th>measured (/joint_states)</th></tr>${rows}</table>` : "");
    $("cap-head").textContent = j ? `t = ${fmt(j.t, 1)} s` : "";
  } else {
    const link = m.link_up
      ? `<span class="ok">link up</span> (last frame ${fmt(m.silent_s, 2)} s ago)`
      : `<span class="bad">link lost</span> (silent for ${fmt(m.silent_s, 1)} s)`;
    const health = m.health === "nominal" ? "ok" : m.health === "" ? "" : m.health === "warning" ? "warn" : "bad";
    const faults = m.active_faults.length ? `<span class="bad">${esc(m.active_faults.join(", "))}</span>` : '<span class="ok">none</span>';
    const rows = m.axis_names
      .map((n, i) => {
        const mode = m.axis_modes[i] ?? "";
        const fault = m.axis_faults[i] ?? "";
        const modeClass = mode === "fault" ? "bad" : mode === "disabled" || mode === "absent" ? "warn" : "";
        return `<tr><td>${esc(AXIS_LABELS[n] ?? n)}</td><td class="${modeClass}">${esc(mode)}</td>` +
          `<td class="num">${deg(m.measured_position[i])}</td>` +
          `<td class="num">${deg(m.commanded_position[i])}</td>` +
          `<td class="fault ${fault ? "bad" : ""}">${esc(fault || "—")}</td></tr>`;
      })
      .join("");
    el.innerHTML =
      `<p>${link}${stale ? ' · <span class="warn">status stale</span>' : ""}</p>` +
      `<p>mode <b>${esc(m.node_mode || "—")}</b> · health <b class="${health}">${esc(m.health || "—")}</b> · faults ${faults}</p>` +
      `<p>frames sent ${num(m.frames_sent)} · received ${num(m.frames_received)}</p><p>` +
      `decode errors <span class="${num(m.decode_errors) > 0 ? "warn" : ""}">${num(m.decode_errors)}</span> · ` +
      `telemetry lost <span class="${num(m.telemetry_lost) > 0 ? "warn" : ""}">${num(m.telemetry_lost)}</span></p>` +
      `<table><tr><th>axis</th><th>mode</th><th>measured</th><th>commanded</th><th>faults</th></tr>${rows}</table>`;
    $("cap-head").textContent = `t = ${fmt(stampS(m.header.stamp), 1)} s`;
  }
  const log = $("log");
  if (state.logs.length === 0) log.innerHTML = '<li>no log lines yet</li>';
  else log.innerHTML = state.logs
    .slice(-12)
    .reverse()
    .map((l) => `<li class="${l.level >= 40 ? "error" : ""}">${fmt(l.t, 1)} s ${esc(l.text)}</li>`)
    .join("");
  updateHeadBanner();
  return Boolean(m);
}

// The banner: the head controller's link lost (its status says so), or the run reported an
// error (a /rosout ERROR line, which a later status with the link up clears).
function updateHeadBanner() {
  const m = state.head;
  let text = null;
  if (m && !m.link_up) {
    text = `Link to the head controller lost: nothing from it for ${fmt(m.silent_s, 1)} s`;
  } else if (state.lastError && !(m && m.link_up && stampS(m.header.stamp) > state.lastError.t)) {
    text = `The run reported an error: ${state.lastError.text}`;
  }
  const el = $("banner-head");
  el.hidden = !text;
  if (text) el.textContent = text;
  dashboard.banners.head = Boolean(text);
}

function drawHeader() {
  const info = state.runInfo;
  const parts = [];
  if (info) parts.push(`scenario <b>${esc(info.scenario)}</b>`, `seed ${num(info.seed)}`);
  if (dashboard.serverInfo) parts.push(`server ${esc(dashboard.serverInfo.name)}`);
  if (state.latestT > 0) parts.push(`t = ${fmt(state.latestT, 1)} s`);
  if (state.summary) parts.push('<b class="warn">run ended</b>');
  $("run-info").innerHTML = parts.length ? parts.join(" · ") : "waiting for the run…";
}

// ---------------------------------------------------------------------------- grid vehicles

function buildVehiclePanels(name) {
  const grid = $("grid");
  for (const kind of ["local", "merged"]) {
    const panel = document.createElement("div");
    panel.className = "panel";
    const title = kind === "local" ? "local map and moving objects" : "merged map";
    panel.innerHTML = `<h2>Vehicle ${esc(name)}: ${title} <span class="cap" id="cap-${kind}-${esc(name)}"></span></h2>`;
    const canvas = document.createElement("canvas");
    canvas.id = `grid-${kind}-${name}`;
    panel.appendChild(canvas);
    grid.appendChild(panel);
  }
}

// The grid's cells as an image (row 0 at the origin, unknown grey, free white, occupied black).
function gridImage(g) {
  if (g.image) return g.image;
  const m = g.msg;
  const w = m.info.width;
  const h = m.info.height;
  if (w === 0 || h === 0 || m.data.length < w * h) return null;
  const c = document.createElement("canvas");
  c.width = w;
  c.height = h;
  const ctx = c.getContext("2d");
  const img = ctx.createImageData(w, h);
  for (let row = 0; row < h; ++row) {
    for (let col = 0; col < w; ++col) {
      const v = m.data[row * w + col];
      // The image's top row is the grid's last: y up on the screen.
      const o = ((h - 1 - row) * w + col) * 4;
      const shade = v < 0 ? 96 : 255 - Math.round((Math.min(100, v) / 100) * 255);
      img.data[o] = img.data[o + 1] = img.data[o + 2] = shade;
      img.data[o + 3] = 255;
    }
  }
  ctx.putImageData(img, 0, 0);
  g.image = c;
  return c;
}

const yawOf = (q) => Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));

function drawGridPanel(name, kind) {
  const canvas = $(`grid-${kind}-${name}`);
  if (!canvas) return false;
  const { ctx, w, h } = prepare(canvas);
  const v = state.vehicles.get(name);
  const g = v[kind];
  const cap = $(`cap-${kind}-${name}`);
  if (!g) {
    message(ctx, w, h, kind === "local" ? `no local map yet (/${name}/local_map)` : `no merged map yet (/${name}/merged_map, at the end after a merge)`);
    return false;
  }
  const m = g.msg;
  const res = m.info.resolution;
  const img = gridImage(g);
  if (!img || !(res > 0)) {
    message(ctx, w, h, "an empty grid");
    return false;
  }
  const o = m.info.origin;
  const yaw = yawOf(o.orientation);
  // The grid's extent in its frame (X right, Y up on the screen), its corners rotated by the
  // origin's yaw.
  const corners = [[0, 0], [m.info.width * res, 0], [0, m.info.height * res], [m.info.width * res, m.info.height * res]].map(
    ([a, b]) => [o.position.x + a * Math.cos(yaw) - b * Math.sin(yaw), o.position.y + a * Math.sin(yaw) + b * Math.cos(yaw)],
  );
  const xs = corners.map((c) => c[0]);
  const ys = corners.map((c) => c[1]);
  const box = { x: 50, y: 6, w: w - 58, h: h - 44 };
  let x0 = Math.min(...xs);
  let x1 = Math.max(...xs);
  let y0 = Math.min(...ys);
  let y1 = Math.max(...ys);
  const mPerPx = Math.max((x1 - x0) / box.w, (y1 - y0) / box.h);
  const cx = (x0 + x1) / 2;
  const cy = (y0 + y1) / 2;
  x0 = cx - (mPerPx * box.w) / 2;
  x1 = cx + (mPerPx * box.w) / 2;
  y0 = cy - (mPerPx * box.h) / 2;
  y1 = cy + (mPerPx * box.h) / 2;
  const { sx, sy } = axes(ctx, box, [x0, x1], [y0, y1], `X / m (${name}/local_map)`, "Y / m");
  ctx.save();
  ctx.beginPath();
  ctx.rect(box.x, box.y, box.w, box.h);
  ctx.clip();
  // The image placed at the origin, rotated by its yaw, flipped so that its rows go up.
  ctx.save();
  ctx.translate(sx(o.position.x), sy(o.position.y));
  ctx.rotate(-yaw);
  const s = 1 / mPerPx;
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(img, 0, -m.info.height * res * s, m.info.width * res * s, m.info.height * res * s);
  ctx.restore();
  let objects = 0;
  if (kind === "local") {
    // The path of the scan-matched pose and the vehicle.
    if (v.path.length > 1) {
      ctx.strokeStyle = COLORS.estimate;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      v.path.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(sx(x), sy(y)) : ctx.lineTo(sx(x), sy(y))));
      ctx.stroke();
    }
    if (v.step) {
      const p = v.step.local;
      const x = sx(p.x);
      const y = sy(p.y);
      ctx.fillStyle = COLORS.estimate;
      ctx.beginPath();
      ctx.moveTo(x + 10 * Math.cos(p.theta), y - 10 * Math.sin(p.theta));
      ctx.lineTo(x - 6 * Math.cos(p.theta) + 5 * Math.sin(p.theta), y + 6 * Math.sin(p.theta) + 5 * Math.cos(p.theta));
      ctx.lineTo(x - 6 * Math.cos(p.theta) - 5 * Math.sin(p.theta), y + 6 * Math.sin(p.theta) - 5 * Math.cos(p.theta));
      ctx.closePath();
      ctx.fill();
    }
    // The moving objects: boxes (namespace own: this vehicle's; fused: with the other's).
    if (v.objects) {
      for (const mk of v.objects.markers) {
        if (mk.action !== 0) continue;
        const color = mk.ns === "fused" ? "#ff4df0" : COLORS.accent;
        ctx.strokeStyle = color;
        ctx.lineWidth = 2;
        const px = sx(mk.pose.position.x);
        const py = sy(mk.pose.position.y);
        if (mk.type === 1 || mk.type === 2 || mk.type === 3) {
          const myaw = yawOf(mk.pose.orientation);
          ctx.save();
          ctx.translate(px, py);
          ctx.rotate(-myaw);
          const bw = Math.max(4, mk.scale.x * s);
          const bh = Math.max(4, mk.scale.y * s);
          ctx.strokeRect(-bw / 2, -bh / 2, bw, bh);
          ctx.restore();
          objects += 1;
        } else if (mk.points.length > 1) {
          ctx.beginPath();
          mk.points.forEach((q, i) => (i === 0 ? ctx.moveTo(sx(q.x), sy(q.y)) : ctx.lineTo(sx(q.x), sy(q.y))));
          ctx.stroke();
          objects += 1;
        }
      }
    }
  }
  ctx.restore();
  cap.textContent =
    `${m.info.width}×${m.info.height} cells of ${fmt(res * 100, 0)} cm · t = ${fmt(stampS(m.header.stamp), 1)} s` +
    (kind === "local" ? ` · ${objects} moving objects (orange own, magenta fused)` : "");
  return true;
}

// ---------------------------------------------------------------------------- the frame loop

let lastHeadCheck = 0;
function frame(now) {
  const d = state.dirty;
  const all = d.has("all");
  try {
    if (all || d.has("header")) drawHeader();
    if (!$("vision").hidden) {
      if (all || d.has("images")) {
        const l = drawCamera("left");
        const r = drawCamera("right");
        if (l && r) rendered.images += 1;
      }
      if ((all || d.has("map")) && drawMap()) rendered.map += 1;
      if ((all || d.has("joints")) && drawJoints()) rendered.joints += 1;
      if ((all || d.has("volumes")) && drawVolumes()) rendered.volumes += 1;
      if ((all || d.has("timeline")) && drawTimeline()) rendered.timeline += 1;
    }
    // The head panel also when nothing came: a status goes stale.
    if (all || d.has("head") || now - lastHeadCheck > 500) {
      lastHeadCheck = now;
      if (drawHead() && (all || d.has("head"))) rendered.head += 1;
    }
    if (!$("grid").hidden && (all || d.has("grid"))) {
      let drew = false;
      for (const name of state.vehicles.keys()) {
        drew = drawGridPanel(name, "local") || drew;
        drew = drawGridPanel(name, "merged") || drew;
      }
      if (drew) rendered.grid += 1;
    }
  } catch (e) {
    dashboard.handlerErrors += 1;
    problem(`drawing: ${e.message}`);
  }
  d.clear();
  requestAnimationFrame(frame);
}

window.addEventListener("resize", () => mark("all"));
connect();
requestAnimationFrame(frame);
