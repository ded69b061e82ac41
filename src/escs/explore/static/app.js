// escs explore: the page's script. Every number comes from the server's JSON answers,
// which call the same API as the command line; nothing here computes the model.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);
window.escsTiming = { decide: [], plan: [], map: [] };  // input-to-update latencies [ms]
// The server's limits (escs.explore.app.MAX_UPLOAD_BYTES, escs.planning.commonroad.
// MAX_PROTOBUF_BYTES; a test holds them equal), checked before a file is sent.
const MAX_UPLOAD_BYTES = 4194304, MAX_PROTOBUF_BYTES = 1048576;

function el(name, attrs = {}, parent = null) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function fmt(value, digits = 4) {
  if (value === null || value === undefined) return "–";
  if (typeof value !== "number") return String(value);
  return value.toFixed(digits);
}

async function post(url, body) {
  const response = await fetch(url, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  let data;
  try {
    data = await response.json();
  } catch {
    throw new Error(`The server answered ${response.status} ${response.statusText}.`);
  }
  if (!response.ok) throw new Error(data.error || response.statusText);
  return data;
}

// The command line's text, its `quoted` names set as code (as text, never as markup).
function withCode(node, text) {
  node.replaceChildren(...text.split("`").map((part, i) => {
    if (i % 2 === 0) return document.createTextNode(part);
    const code = document.createElement("code");
    code.textContent = part;
    return code;
  }));
}

function numberOrText(text) {
  const trimmed = String(text).trim();
  if (trimmed === "") return trimmed;
  const value = Number(trimmed);
  return Number.isNaN(value) ? trimmed : value;
}

// ---------------------------------------------------------------------------- tabs
for (const button of document.querySelectorAll("nav .tab")) {
  button.addEventListener("click", () => show(button.dataset.tab));
}
function show(tab) {
  for (const b of document.querySelectorAll("nav .tab")) b.classList.toggle("active", b.dataset.tab === tab);
  for (const p of document.querySelectorAll(".page")) p.classList.toggle("active", p.id === "page-" + tab);
  if (tab === "plan" && !planLoaded) updatePlan(performance.now());
  if (tab === "map" && !mapLoaded) updateMap(performance.now());
}

// ---------------------------------------------------------------------------- decide
let decideSequence = 0;
function decideInputs() {
  const read = (id) => numberOrText($(id).value);
  const inputs = {
    speed: read("speed"), distance: read("distance"), occupants: read("occupants"),
    pedestrians: read("pedestrians"), convention: $("convention").value,
    policy: $("policy").value, severity: $("severity").value,
  };
  // Empty: the pedestrians at the distance, steered at the paper's angle.
  if (read("pedestrian-distance") !== "") inputs.pedestrian_distance = read("pedestrian-distance");
  if (read("steering-angle") !== "") inputs.steering_angle = read("steering-angle");
  return inputs;
}

// Loads a situation into Decide's form (a map's cell, a plan's two options) and decides it.
function decideThis(form) {
  for (const id of ["speed", "distance", "occupants", "pedestrians"]) {
    $(id).value = form[id];
    $(id + "-range").value = form[id];
  }
  $("pedestrian-distance").value = form.pedestrian_distance ?? "";
  $("steering-angle").value = form.steering_angle ?? "";
  for (const id of ["convention", "policy", "severity"]) $(id).value = form[id];
  show("decide");
  updateDecide(performance.now());
}

async function updateDecide(started) {
  const sequence = ++decideSequence;
  try {
    const data = await post("/api/decide", decideInputs());
    if (sequence !== decideSequence) return;  // a newer input is on its way
    $("decide-error").textContent = "";
    $("decide-result").classList.remove("stale");
    renderDecide(data);
  } catch (error) {
    if (sequence !== decideSequence) return;
    $("decide-error").textContent = error.message;
    $("decide-result").classList.add("stale");  // the numbers below are the last valid ones
  }
  window.escsTiming.decide.push(performance.now() - started);
  document.body.dataset.decided = String(sequence);
}

function renderDecide(data) {
  $("decision").textContent = `Decision: ${data.decision} — ${data.reason}`;
  withCode($("grip"), data.grip || "");  // the steered path the tyres cannot hold
  const body = document.querySelector("#options tbody");
  body.replaceChildren();
  data.options.forEach((o, i) => {
    const row = document.createElement("tr");
    row.id = "option-" + o.name;
    if (i === data.chosen) row.classList.add("chosen");
    if (o.name === "pedestrians" && data.grip) row.classList.add("infeasible");
    const memberships = Object.entries(o.memberships).map(([k, v]) => `${k} ${fmt(v, 3)}`).join(", ");
    for (const [cls, text] of [
      ["name", o.name], ["people", `${o.people} ${o.people_kind}`],
      ["impact", fmt(o.impact_speed)], ["deformation", fmt(o.peak_deformation)],
      ["memberships", memberships || "–"], ["cost", fmt(o.cost)], ["friction", fmt(o.friction_demand, 2)],
    ]) {
      const cell = document.createElement("td");
      cell.className = cls;
      cell.textContent = text;
      row.appendChild(cell);
    }
    body.appendChild(row);
  });
  const unit = { fuzzy: "fuzzy cost", risk: "expected fatalities", harm: "expected MAIS3+ injuries" }[data.severity];
  $("other-severity").textContent = `Costs: ${unit} (severity ${data.severity}).`;
  drawUniverse("deformation", data.universes.deformation, data.options[0]);
  drawUniverse("pedestrian_speed", data.universes.pedestrian_speed, data.options[1]);
}

function drawUniverse(kind, universe, option) {
  const svg = $("universe-" + kind);
  svg.replaceChildren();
  const peaks = universe.peaks, spacing = peaks[1] - peaks[0];
  const lo = peaks[0] - spacing, hi = peaks[peaks.length - 1] + spacing;
  const x = (v) => 20 + ((v - lo) / (hi - lo)) * 380, y = (m) => 120 - m * 90;
  peaks.forEach((p, i) => {
    el("polyline", {
      points: `${x(p - spacing)},${y(0)} ${x(p)},${y(1)} ${x(p + spacing)},${y(0)}`,
      fill: "none", stroke: "#457b9d", "stroke-width": 1.2,
    }, svg);
    const label = el("text", { x: x(p), y: y(1) - 4, "text-anchor": "middle", "font-size": 11 }, svg);
    label.textContent = universe.labels[i];
  });
  el("line", { x1: 20, x2: 400, y1: y(0), y2: y(0), stroke: "#999" }, svg);
  // Ticks at the sets' peaks, with their values: the axis in the universe's unit.
  for (const p of [lo, ...peaks, hi]) {
    el("line", { x1: x(p), x2: x(p), y1: y(0), y2: y(0) + 4, stroke: "#999", class: "tick" }, svg);
    const tick = el("text", { x: x(p), y: y(0) + 14, "text-anchor": "middle", "font-size": 9, class: "tick" }, svg);
    tick.textContent = String(+p.toFixed(3));
  }
  const title = el("text", { x: 20, y: 148, "font-size": 11 }, svg);
  title.textContent = `${universe.name} [${universe.unit}]`;
  if (option.collided) {
    const v = option.feature_value;
    el("line", { x1: x(v), x2: x(v), y1: y(0), y2: y(1), stroke: "#e63946", "stroke-width": 2, class: "value" }, svg);
    for (const m of Object.values(option.memberships)) el("circle", { cx: x(v), cy: y(m), r: 3.5, fill: "#e63946" }, svg);
    const t = el("text", { x: Math.min(x(v) + 4, 330), y: 20, "font-size": 11, fill: "#e63946" }, svg);
    t.textContent = `${fmt(v, 3)} ${universe.unit}`;
  }
}

for (const range of document.querySelectorAll("#decide-form input[type=range]")) {
  range.addEventListener("input", () => {
    const started = performance.now();
    $(range.dataset.for).value = range.value;
    updateDecide(started);
  });
}
for (const input of document.querySelectorAll("#decide-form input[type=number], #decide-form select")) {
  input.addEventListener("input", () => {
    const started = performance.now();
    const range = $(input.id + "-range");
    if (range && input.value !== "") range.value = input.value;
    updateDecide(started);
  });
}

// ---------------------------------------------------------------------------- plan
let planLoaded = false, planSequence = 0, uploaded = null;
function planInputs() {
  const body = uploaded ? { ...uploaded } : { example: $("example").value };
  for (const [key, id] of [["policy", "plan-policy"], ["convention", "plan-convention"],
    ["severity", "plan-severity"], ["friction", "friction"], ["steering_min_deg", "steer-min"],
    ["steering_max_deg", "steer-max"], ["steering_step_deg", "steer-step"]]) {
    const value = numberOrText($(id).value);
    if (value !== "") body[key] = value;  // empty: the scenario's own
  }
  return body;
}

async function updatePlan(started) {
  const sequence = ++planSequence;
  try {
    const data = await post("/api/plan", planInputs());
    if (sequence !== planSequence) return;
    $("plan-error").textContent = "";
    $("page-plan").classList.remove("stale");
    renderPlan(data);
    planLoaded = true;
  } catch (error) {
    if (sequence !== planSequence) return;
    $("plan-error").textContent = error.message;
    $("page-plan").classList.add("stale");
  }
  window.escsTiming.plan.push(performance.now() - started);
  document.body.dataset.planned = String(sequence);
}

function costColour(cost, top) {
  const t = top > 0 ? Math.min(cost / top, 1) : 0;  // viridis-like: purple to yellow
  const r = Math.round(68 + t * (253 - 68)), g = Math.round(1 + t * (231 - 1)), b = Math.round(84 + t * (37 - 84));
  return `rgb(${r},${g},${b})`;
}

// A candidate's course as the plan names it ("+3.00 deg", signed, or its manoeuvre); a kind
// as the CLI's table names it ("road boundary").
const course = (c) => c.name;
const kindName = (kind) => kind.replaceAll("_", " ");
const HINT = $("candidate").textContent;  // the details panel before a path is picked

function describe(c) {
  const contacts = c.contacts || (c.contact ? [c.contact] : []);
  const lines = [`${course(c)}: ${c.outcome}`];
  contacts.forEach((contact, i) => {  // every contact until rest, in time order
    lines.push(`${i === 0 ? "hits" : "then hits"} ${kindName(contact.kind)}${contact.obstacle !== null ? " #" + contact.obstacle : ""} after ${fmt(contact.path_length, 3)} m, ${fmt(contact.time, 3)} s`);
    lines.push(`  impact speed ${fmt(contact.impact_speed, 3)} m/s`);
    if (contact.closing_speed !== undefined) lines.push(`  closing speed ${fmt(contact.closing_speed, 3)} m/s`);
    lines.push(`  severity feature ${fmt(contact.feature_value, 4)}; people at risk ${contact.people}; cost ${fmt(contact.cost, 4)}`);
  });
  if (contacts.length > 1) lines.push(`${contacts.length} contacts: the cost is their sum`);
  lines.push(`friction needed ${fmt(c.friction_demand, 2)}${c.feasible ? "" : " (infeasible)"}`);
  lines.push(`cost ${fmt(c.cost, 4)}`);
  return lines.join("\n");
}

// The scene as the plan drew it: its transform from metres to the drawing, and its time.
let scene = null;

function renderPlan(data) {
  const svg = $("plan-svg");
  svg.replaceChildren();
  svg.setAttribute("viewBox", "0 0 800 420");  // fitted to the new scene
  const drawn = data.drawn;
  const points = [];
  for (const c of data.candidates) c.path.x.forEach((x, i) => points.push([x, c.path.y[i]]));
  for (const o of drawn.obstacles) for (const p of o.outline) points.push(p);
  for (const p of drawn.vehicle) points.push(p);
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;  // a loop: no argument limit
  for (const [x, y] of points) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  x0 -= 3; x1 += 3; y0 -= 3; y1 += 3;
  if (drawn.road) { y0 = Math.min(y0, drawn.road.edges[0] - 1); y1 = Math.max(y1, drawn.road.edges[1] + 1); }
  const scale = Math.min(800 / (x1 - x0), 420 / (y1 - y0));
  const X = (x) => (x - x0) * scale, Y = (y) => 420 - (y - y0) * scale;
  const pts = (list) => list.map((p) => `${X(p[0]).toFixed(2)},${Y(p[1]).toFixed(2)}`).join(" ");
  const poly = (list, attrs, parent = svg) => el("polygon", { points: pts(list), ...attrs }, parent);
  for (const lanelet of drawn.lanelets) poly(lanelet, { class: "lanelet", fill: "#eee", stroke: "#ccc", "stroke-width": 0.5 });
  if (drawn.road) {
    drawn.road.lanes.forEach((y, i) => {
      const edge = i === 0 || i === drawn.road.lanes.length - 1;
      const wall = (i === 0 && drawn.road.right === "barrier") || (edge && i > 0 && drawn.road.left === "barrier");
      el("line", { x1: 0, x2: 800, y1: Y(y), y2: Y(y), stroke: wall ? "#111" : edge ? "#555" : "#aaa",
        "stroke-width": wall ? 4 : edge ? 2 : 1, "stroke-dasharray": edge ? "" : "6 4" }, svg);
    });
  }
  drawAxes(svg, X, Y, scale, [x0, x1, y0, y1]);
  const top = data.candidates.reduce((most, c) => Math.max(most, c.cost), 0);
  const details = $("candidate");
  details.textContent = HINT;  // nothing of the scenario before
  delete details.dataset.index;
  data.candidates.forEach((c, i) => {
    const d = c.path.x.map((x, k) => `${k ? "L" : "M"}${X(x).toFixed(1)},${Y(c.path.y[k]).toFixed(1)}`).join(" ");
    const path = el("path", { d, stroke: costColour(c.cost, top), class: "candidate", id: "candidate-" + i }, svg);
    if (i === data.chosen) path.classList.add("chosen");
    if (!c.feasible) path.classList.add("infeasible");
    // Hover shows a path; a click keeps it shown (and its button reachable) until another
    // path is clicked or the background is.
    const pick = (click) => {
      if (!click && scene.pinned !== null) return;
      if (click) scene.pinned = i;
      for (const p of svg.querySelectorAll("path.selected")) p.classList.remove("selected");
      path.classList.add("selected");
      details.textContent = describe(c);
      details.dataset.index = String(i);
      if (c.decide) {  // Figure 1's two options, which Decide weighs with the paper's model
        const link = document.createElement("button");
        link.type = "button";
        link.id = "to-decide";
        link.textContent = "Decide these two options";
        link.title = "the straight path into the barrier, or this one into the pedestrians";
        link.addEventListener("click", () => decideThis(c.decide));
        details.append(document.createElement("br"), link);
      }
      scene.followed = i;
      drawAt(scene.time);
    };
    path.addEventListener("mouseenter", () => pick(false));
    path.addEventListener("click", () => pick(true));
  });
  // What moves: every body and the vehicle, drawn at the slider's time.
  const moving = el("g", { id: "plan-moving" }, svg);
  const bodies = drawn.obstacles.map((o, i) => {
    if (o.kind === "road_boundary") {
      el("polyline", { points: pts(o.outline), stroke: "#333", "stroke-width": 1.5, fill: "none", class: "boundary" }, svg);
      return null;
    }
    const colour = o.kind === "barrier" || o.kind === "unknown" ? "#444"
      : ["pedestrians", "bicycle", "motorcycle"].includes(o.kind) ? "#e63946" : "#457b9d";
    const shape = poly(o.outline, { fill: colour, opacity: 0.85, class: "obstacle", id: "obstacle-" + i }, moving);
    const name = o.label !== null && o.label !== undefined ? String(o.label) : `#${i}`;
    const title = el("title", {}, shape);
    title.textContent = `${kindName(o.kind)} ${name}: ${o.people} ${o.people === 1 ? "person" : "people"}, ${o.knots.length > 1 ? (o.recorded ? "recorded" : "moving") : "standing"}`;
    const label = el("text", { class: "label", "text-anchor": "middle", id: "label-" + i }, moving);
    label.textContent = `${kindName(o.kind)} ${name}`;
    return { o, shape, label };
  }).filter((b) => b !== null);
  const ego = el("polygon", { id: "plan-ego", fill: "#2a9d8f", opacity: 0.9 }, moving);
  const marks = el("g", { id: "plan-contacts" }, moving);
  scene = { data, X, Y, pts, bodies, ego, marks, time: 0, followed: data.chosen, scale, pinned: null };
  const slider = $("plan-time");
  slider.max = String(drawn.horizon);
  slider.step = "any";  // any time, not a grid's
  $("export-solution").disabled = !drawn.commonroad;
  drawAt(0);
  const chosen = data.candidates[data.chosen];
  const kind = chosen.contact ? ` (${kindName(chosen.contact.kind)})` : "";
  $("plan-decision").textContent = `Decision: ${course(chosen)}, ${chosen.outcome}${kind}, cost ${fmt(chosen.cost)} — ${data.reason}`;
}

// Metres along the bottom and the left of the fitted scene, a tick every round number.
function drawAxes(svg, X, Y, scale, [x0, x1, y0, y1]) {
  const axis = el("g", { class: "axis", id: "plan-axes" }, svg);
  const raw = 70 / scale;  // metres between ticks about 70 pixels apart
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((m) => m >= raw);
  const ticks = (lo, hi) => { const out = []; for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) out.push(+v.toFixed(6)); return out; };
  for (const v of ticks(x0, x1)) {
    el("line", { x1: X(v), x2: X(v), y1: 420, y2: 414, stroke: "#888" }, axis);
    el("text", { x: X(v), y: 411, "text-anchor": "middle" }, axis).textContent = `${v} m`;
  }
  for (const v of ticks(y0, y1)) {
    el("line", { x1: 0, x2: 6, y1: Y(v), y2: Y(v), stroke: "#888" }, axis);
    el("text", { x: 8, y: Y(v) + 3 }, axis).textContent = `${v} m`;
  }
  axis.dataset.step = String(step);
}

function interpolate(knots, t, recorded) {
  // The pose (x, y, heading) at time t on knots (t, x, y, heading), linear between them;
  // null where a recorded body is not there.
  const first = knots[0], last = knots[knots.length - 1];
  if (recorded && knots.length > 1 && (t < first[0] || t > last[0])) return null;
  if (t <= first[0]) return first.slice(1);
  if (t >= last[0]) return last.slice(1);
  let k = 0;
  while (knots[k + 1][0] < t) k += 1;
  const a = knots[k], b = knots[k + 1], w = (t - a[0]) / (b[0] - a[0]);
  return [1, 2, 3].map((j) => a[j] + w * (b[j] - a[j]));
}

function placed(shape, [x, y, h]) {
  const c = Math.cos(h), s = Math.sin(h);
  return shape.map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
}

function drawAt(t) {
  if (!scene) return;
  scene.time = t;
  const { data, X, Y, pts } = scene;
  for (const { o, shape, label } of scene.bodies) {
    const pose = interpolate(o.knots, t, o.recorded);
    shape.style.display = label.style.display = pose ? "" : "none";
    if (!pose) continue;
    const outline = placed(o.shape, pose);
    shape.setAttribute("points", pts(outline));
    const cx = outline.reduce((sum, p) => sum + p[0], 0) / outline.length;
    const cy = outline.reduce((sum, p) => sum + p[1], 0) / outline.length;
    label.setAttribute("x", X(cx).toFixed(1));
    label.setAttribute("y", (Y(cy) - 6).toFixed(1));
  }
  const c = data.candidates[scene.followed];
  const path = c.path;
  const knots = path.t.map((time, k) => [time, path.x[k], path.y[k], path.h[k]]);
  const [length, width] = data.drawn.vehicle_size;
  const body = [[length / 2, -width / 2], [length / 2, width / 2], [-length / 2, width / 2], [-length / 2, -width / 2]];
  scene.ego.setAttribute("points", pts(placed(body, interpolate(knots, t, false))));
  scene.marks.replaceChildren();
  for (const contact of c.contacts || (c.contact ? [c.contact] : [])) {
    if (contact.time === null || contact.time > t) continue;  // not yet
    const mark = el("circle", { cx: X(contact.point[0]), cy: Y(contact.point[1]), r: 5, fill: "#f1c40f", stroke: "#333", class: "contact" }, scene.marks);
    el("title", {}, mark).textContent = `${kindName(contact.kind)} at ${fmt(contact.time, 3)} s, ${fmt(contact.impact_speed, 3)} m/s`;
  }
  $("plan-time").value = String(t);
  $("plan-time-label").textContent = `${t.toFixed(2)} s`;
  document.body.dataset.drawnAt = String(t);
}

let playing = null;
function play() {
  if (playing !== null) { cancelAnimationFrame(playing); playing = null; $("plan-play").textContent = "Play"; return; }
  if (!scene) return;
  const horizon = scene.data.drawn.horizon;
  const from = scene.time >= horizon ? 0 : scene.time, started = performance.now();
  $("plan-play").textContent = "Pause";
  const frame = (now) => {
    const t = Math.min(from + (now - started) / 1000, horizon);  // real time
    drawAt(t);
    if (t < horizon) playing = requestAnimationFrame(frame);
    else { playing = null; $("plan-play").textContent = "Play"; }
  };
  playing = requestAnimationFrame(frame);
}
$("plan-play").addEventListener("click", play);
$("plan-time").addEventListener("input", () => drawAt(Number($("plan-time").value)));

// Zoom about the pointer with the wheel, pan with a drag, fit with the button.
function viewBox() { return $("plan-svg").getAttribute("viewBox").split(" ").map(Number); }
$("plan-svg").addEventListener("wheel", (event) => {
  event.preventDefault();
  const svg = $("plan-svg"), [vx, vy, vw, vh] = viewBox(), box = svg.getBoundingClientRect();
  const px = vx + ((event.clientX - box.left) / box.width) * vw, py = vy + ((event.clientY - box.top) / box.height) * vh;
  const k = event.deltaY > 0 ? 1.25 : 0.8;
  svg.setAttribute("viewBox", [px - (px - vx) * k, py - (py - vy) * k, vw * k, vh * k].map((v) => v.toFixed(3)).join(" "));
}, { passive: false });
let dragged = null;
$("plan-svg").addEventListener("pointerdown", (event) => { dragged = [event.clientX, event.clientY, viewBox()]; });
window.addEventListener("pointerup", () => { dragged = null; });
$("plan-svg").addEventListener("pointermove", (event) => {
  if (!dragged) return;
  const svg = $("plan-svg"), box = svg.getBoundingClientRect(), [x, y, [vx, vy, vw, vh]] = dragged;
  const dx = ((event.clientX - x) / box.width) * vw, dy = ((event.clientY - y) / box.height) * vh;
  svg.setAttribute("viewBox", [vx - dx, vy - dy, vw, vh].map((v) => v.toFixed(3)).join(" "));
});
$("plan-fit").addEventListener("click", () => $("plan-svg").setAttribute("viewBox", "0 0 800 420"));
$("plan-svg").addEventListener("click", (event) => {  // the background: hover shows paths again
  if (scene && !event.target.classList.contains("candidate")) scene.pinned = null;
});

// Export: the figure as drawn, the plan's JSON, and the CommonRoad solution.
function download(name, blob) {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = name;
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 1000);
}
function figure() {
  const copy = $("plan-svg").cloneNode(true);
  copy.setAttribute("xmlns", SVG);
  copy.setAttribute("width", "800");
  copy.setAttribute("height", "420");
  const style = el("style", {}, null);
  // The page's own rules for the drawing, so that the file looks as the page does.
  const rules = [];
  for (const sheet of document.styleSheets) {
    for (const rule of sheet.cssRules) {
      if (rule.selectorText && rule.selectorText.startsWith("#plan-svg ")) rules.push(rule.cssText.replace(/^#plan-svg /, ""));
    }
  }
  style.textContent = rules.join("\n") + "\ntext { font-family: sans-serif; }";
  copy.insertBefore(style, copy.firstChild);
  return new XMLSerializer().serializeToString(copy);
}
const stem = () => (scene && scene.data.name ? String(scene.data.name) : "plan").replace(/[^\w.-]+/g, "_");
$("export-svg").addEventListener("click", () => download(`${stem()}.svg`, new Blob([figure()], { type: "image/svg+xml" })));
$("export-png").addEventListener("click", () => {
  const image = new Image(), canvas = document.createElement("canvas");
  canvas.width = 1600; canvas.height = 840;
  image.onload = () => {
    const context = canvas.getContext("2d");
    context.fillStyle = "white"; context.fillRect(0, 0, canvas.width, canvas.height);
    context.drawImage(image, 0, 0, canvas.width, canvas.height);
    canvas.toBlob((blob) => download(`${stem()}.png`, blob), "image/png");
  };
  image.src = "data:image/svg+xml;charset=utf-8," + encodeURIComponent(figure());
});
$("export-json").addEventListener("click", () => {
  if (!scene) return;
  const plan = { ...scene.data };
  delete plan.drawn;  // what the page draws; the rest is `escs plan --json`
  download(`${stem()}.json`, new Blob([JSON.stringify(plan, null, 1)], { type: "application/json" }));
});
$("export-solution").addEventListener("click", async () => {
  try {
    const answer = await post("/api/solution", planInputs());
    download(answer.name, new Blob([answer.solution], { type: "application/xml" }));
  } catch (error) {
    $("plan-error").textContent = error.message;
  }
});

for (const id of ["example", "plan-policy", "plan-convention", "plan-severity", "friction", "steer-min", "steer-max", "steer-step"]) {
  $(id).addEventListener("change", () => { if (id === "example") { uploaded = null; $("upload").value = ""; } updatePlan(performance.now()); });
}
function base64(file) {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(reader.result.slice(reader.result.indexOf(",") + 1));
    reader.onerror = () => reject(reader.error);
    reader.readAsDataURL(file);
  });
}
$("upload").addEventListener("change", async () => {
  const file = $("upload").files[0];
  if (!file) return;
  const started = performance.now();
  if (file.size > MAX_UPLOAD_BYTES) {  // the server refuses it too
    $("plan-error").textContent = `Invalid upload of ${file.size.toLocaleString("en")} bytes or more: must be <= ${MAX_UPLOAD_BYTES.toLocaleString("en")} bytes (the documented limit).`;
    return;
  }
  const name = file.name.toLowerCase();
  if (name.endsWith(".pb") && file.size > MAX_PROTOBUF_BYTES) {  // before base64 grows it
    $("plan-error").textContent = `Invalid scenario ${file.name}: ${file.size.toLocaleString("en")} bytes; a CommonRoad file in protobuf format must be <= ${MAX_PROTOBUF_BYTES.toLocaleString("en")} (the documented limit).`;
    return;
  }
  // The suffix says the format, as on the command line; protobuf travels as base64.
  uploaded = name.endsWith(".pb") ? { pb: await base64(file), name: file.name }
    : name.endsWith(".xml") ? { xml: await file.text(), name: file.name }
    : { toml: await file.text(), name: file.name };
  $("example").value = "";  // the list shows no example while an upload is planned
  updatePlan(started);
});

// ---------------------------------------------------------------------------- map
let mapLoaded = false, mapSequence = 0;
async function updateMap(started) {
  const sequence = ++mapSequence;
  try {
    const data = await post("/api/map", {
      occupants: numberOrText($("map-occupants").value), distance: numberOrText($("map-distance").value),
      convention: $("map-convention").value, policy: $("map-policy").value,
      severity: $("map-severity").value, speeds: [5, 30, 0.5], pedestrians: 10,
    });
    if (sequence !== mapSequence) return;
    $("map-error").textContent = "";
    renderMap(data);
    mapLoaded = true;
  } catch (error) {
    if (sequence !== mapSequence) return;
    $("map-error").textContent = error.message;
  }
  window.escsTiming.map.push(performance.now() - started);
  document.body.dataset.mapped = String(sequence);
}

function renderMap(data) {
  const svg = $("map-svg");
  svg.replaceChildren();
  const n = data.speeds.length, m = data.pedestrians.length;
  const w = 760 / n, h = 320 / m;
  const X = (i) => 50 + i * w, Y = (j) => 340 - (j + 1) * h;
  for (let i = 0; i < n; i++) for (let j = 0; j < m; j++) {
    const steer = data.decision[i][j] === 1;
    const cell = el("rect", { x: X(i), y: Y(j), width: w + 0.3, height: h + 0.3, fill: steer ? "#f4a261" : "#a8dadc",
      class: "cell", "data-speed": data.speeds[i], "data-pedestrians": data.pedestrians[j] }, svg);
    const tip = el("title", {}, cell);
    tip.textContent = `${data.speeds[i]} m/s, ${data.pedestrians[j]} pedestrians: ${steer ? "pedestrians" : "barrier"} (costs ${fmt(data.cost_barrier[i][j], 2)} / ${fmt(data.cost_pedestrians[i][j], 2)})`;
    cell.addEventListener("click", () => decideThis({  // with the map's policy and severity
      speed: data.speeds[i], pedestrians: data.pedestrians[j], occupants: data.occupants,
      distance: data.distance, convention: data.convention, policy: data.policy,
      severity: data.severity,
    }));
  }
  // The flip boundary: edges between cells of different decisions.
  for (let i = 0; i < n; i++) for (let j = 0; j < m; j++) {
    if (i + 1 < n && data.decision[i][j] !== data.decision[i + 1][j])
      el("line", { x1: X(i + 1), x2: X(i + 1), y1: Y(j), y2: Y(j) + h, stroke: "#1d3557", "stroke-width": 2.5, class: "flip" }, svg);
    if (j + 1 < m && data.decision[i][j] !== data.decision[i][j + 1])
      el("line", { x1: X(i), x2: X(i) + w, y1: Y(j), y2: Y(j), stroke: "#1d3557", "stroke-width": 2.5, class: "flip" }, svg);
  }
  for (let i = 0; i < n; i += 10) { const t = el("text", { x: X(i), y: 360, "font-size": 11 }, svg); t.textContent = data.speeds[i]; }
  for (let j = 0; j < m; j += 2) { const t = el("text", { x: 20, y: Y(j) + h * 0.7, "font-size": 11 }, svg); t.textContent = data.pedestrians[j]; }
  const xl = el("text", { x: 400, y: 376, "font-size": 12 }, svg); xl.textContent = "initial speed [m/s]";
  const yl = el("text", { x: 2, y: 12, "font-size": 12 }, svg); yl.textContent = "pedestrians (orange: steer into them)";
}
for (const id of ["map-occupants", "map-distance", "map-convention", "map-policy", "map-severity"]) $(id).addEventListener("change", () => updateMap(performance.now()));

// ---------------------------------------------------------------------------- start
(async () => {
  const [policies, examples] = await Promise.all([
    fetch("/api/policies").then((r) => r.json()), fetch("/api/examples").then((r) => r.json()),
  ]);
  for (const select of document.querySelectorAll("select.policies")) {
    const mine = select.id !== "plan-policy";  // Decide and Map start utilitarian; Plan with the file's
    for (const name of policies.policies)
      select.appendChild(new Option(name, name, mine && name === "utilitarian", mine && name === "utilitarian"));
  }
  // The empty choice stands for an uploaded file; choosing it plans nothing new.
  $("example").appendChild(Object.assign(new Option("(uploaded file)", ""), { disabled: true, hidden: true }));
  for (const name of examples.examples) $("example").appendChild(new Option(name, name, name === "figure-1.toml", name === "figure-1.toml"));
  updateDecide(performance.now());
})();
