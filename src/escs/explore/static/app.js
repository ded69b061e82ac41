// escs explore: the page's script. Every number comes from the server's JSON answers,
// which call the same API as the command line; nothing here computes the model.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const $ = (id) => document.getElementById(id);
window.escsTiming = { decide: [], plan: [], map: [] };  // input-to-update latencies [ms]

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
  return {
    speed: read("speed"), distance: read("distance"), occupants: read("occupants"),
    pedestrians: read("pedestrians"), convention: $("convention").value,
    policy: $("policy").value, severity: $("severity").value,
  };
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
  $("grip").textContent = data.grip || "";  // the steered path the tyres cannot hold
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

// A candidate's course, signed, as its reason and `escs plan` give it; a kind as the
// table names it ("road boundary").
const course = (c) => c.steering_deg === null ? c.name
  : `${c.steering_deg >= 0 ? "+" : ""}${c.steering_deg.toFixed(2)} deg`;
const kindName = (kind) => kind.replaceAll("_", " ");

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

function renderPlan(data) {
  const svg = $("plan-svg");
  svg.replaceChildren();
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
  const poly = (pts, attrs) => el("polygon", { points: pts.map((p) => `${X(p[0])},${Y(p[1])}`).join(" "), ...attrs }, svg);
  for (const lanelet of drawn.lanelets) poly(lanelet, { fill: "#eee", stroke: "#ccc", "stroke-width": 0.5 });
  if (drawn.road) {
    drawn.road.lanes.forEach((y, i) => {
      const edge = i === 0 || i === drawn.road.lanes.length - 1;
      const wall = (i === 0 && drawn.road.right === "barrier") || (edge && i > 0 && drawn.road.left === "barrier");
      el("line", { x1: 0, x2: 800, y1: Y(y), y2: Y(y), stroke: wall ? "#111" : edge ? "#555" : "#aaa",
        "stroke-width": wall ? 4 : edge ? 2 : 1, "stroke-dasharray": edge ? "" : "6 4" }, svg);
    });
  }
  for (const o of drawn.obstacles) {
    if (o.kind === "road_boundary") {
      el("polyline", { points: o.outline.map((p) => `${X(p[0])},${Y(p[1])}`).join(" "), stroke: "#333", "stroke-width": 1.5, fill: "none" }, svg);
      continue;
    }
    const colour = o.kind === "barrier" || o.kind === "unknown" ? "#444"
      : ["pedestrians", "bicycle", "motorcycle"].includes(o.kind) ? "#e63946" : "#457b9d";
    poly(o.outline, { fill: colour, opacity: 0.85, class: "obstacle" });
  }
  poly(drawn.vehicle, { fill: "#2a9d8f", opacity: 0.9 });
  const top = data.candidates.reduce((most, c) => Math.max(most, c.cost), 0);
  const details = $("candidate");
  details.textContent = "Hover or click a path.";  // nothing of the scenario before
  delete details.dataset.index;
  data.candidates.forEach((c, i) => {
    const d = c.path.x.map((x, k) => `${k ? "L" : "M"}${X(x).toFixed(1)},${Y(c.path.y[k]).toFixed(1)}`).join(" ");
    const path = el("path", { d, stroke: costColour(c.cost, top), class: "candidate", id: "candidate-" + i }, svg);
    if (i === data.chosen) path.classList.add("chosen");
    if (!c.feasible) path.classList.add("infeasible");
    const pick = () => {
      for (const p of svg.querySelectorAll("path.selected")) p.classList.remove("selected");
      path.classList.add("selected");
      details.textContent = describe(c);
      details.dataset.index = String(i);
    };
    path.addEventListener("mouseenter", pick);
    path.addEventListener("click", pick);
  });
  const chosen = data.candidates[data.chosen];
  const kind = chosen.contact ? ` (${kindName(chosen.contact.kind)})` : "";
  $("plan-decision").textContent = `Decision: ${course(chosen)}, ${chosen.outcome}${kind}, cost ${fmt(chosen.cost)} — ${data.reason}`;
}

for (const id of ["example", "plan-policy", "plan-convention", "plan-severity", "friction", "steer-min", "steer-max", "steer-step"]) {
  $(id).addEventListener("change", () => { if (id === "example") { uploaded = null; $("upload").value = ""; } updatePlan(performance.now()); });
}
$("upload").addEventListener("change", async () => {
  const file = $("upload").files[0];
  if (!file) return;
  const started = performance.now();
  if (file.size > 4 * 1024 * 1024) {  // the server refuses it too
    $("plan-error").textContent = `Invalid upload of ${file.size.toLocaleString("en")} bytes or more: must be <= 4,194,304 bytes (the documented limit).`;
    return;
  }
  const text = await file.text();
  $("example").value = "";  // the list shows no example while an upload is planned
  uploaded = file.name.toLowerCase().endsWith(".xml") ? { xml: text, name: file.name } : { toml: text, name: file.name };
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
    cell.addEventListener("click", () => {
      for (const [id, value] of [["speed", data.speeds[i]], ["pedestrians", data.pedestrians[j]],
        ["occupants", data.occupants], ["distance", data.distance]]) {
        $(id).value = value;
        $(id + "-range").value = value;
      }
      $("convention").value = data.convention;
      $("policy").value = data.policy;  // the map's policy and severity
      $("severity").value = data.severity;
      show("decide");
      updateDecide(performance.now());
    });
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
