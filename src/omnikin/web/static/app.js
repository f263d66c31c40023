// omnikin designer page.  This script only collects what the user types, sends it to the server
// and draws the answers: it computes no kinematics (every number comes from the omnikin library).
"use strict";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";
// rev: edits so far; shown: the edit the panels show; last: {rev, ms} of the last answer drawn
const state = { dragging: false, joystick: false, rev: 0, shown: 0, inFlight: false, pending: null,
                editAt: 0, last: null, presets: [], anim: null, limits: {}, recorded: null,
                swervePresets: [] };
// The server's per-start token, embedded in the page: every request carries it (another site's
// page cannot read it, so it cannot send requests the server accepts).
const TOKEN = document.querySelector('meta[name="omnikin-token"]').content;
window.omnikinPage = state;          // read by the browser test (revision, timings)

// ----------------------------------------------------------------------------- inputs → data
// A text that is a plain decimal number is sent as a number; anything else is sent as typed, so
// that the server's validator refuses it with the same message as in a robot file.
const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;
function value(el) {
  const text = el.value.trim();
  return NUMBER.test(text) ? Number(text) : text;
}

const COLS = ["x", "y", "alpha_deg", "beta_deg", "radius"];
// what a screen reader says for each wheel-table input ("wheel 2 x [m]"), as the table's headers
const COL_NAMES = { x: "x [m]", y: "y [m]", alpha_deg: "α [deg]", beta_deg: "β [deg]", radius: "r [m]" };

function addRow(w) {
  const tbody = $("wheels").tBodies[0];
  const tr = document.createElement("tr");
  const i = tbody.rows.length;
  tr.innerHTML = `<td class="idx">W${i + 1}</td>` +
    COLS.map((c) => `<td><input data-col="${c}" size="7"></td>`).join("") +
    `<td><button type="button" class="remove" title="remove this wheel">×</button>` +
    `<span class="err row-err"></span></td>`;
  COLS.forEach((c) => { tr.querySelector(`[data-col=${c}]`).value = w ? String(w[c]) : "0"; });
  tbody.appendChild(tr);
  renumber();
}

function renumber() {
  [...$("wheels").tBodies[0].rows].forEach((tr, i) => {
    tr.querySelector(".idx").textContent = `W${i + 1}`;
    COLS.forEach((c) => {
      const input = tr.querySelector(`[data-col=${c}]`);
      input.dataset.field = `wheels[${i}].${c}`;
      input.setAttribute("aria-label", `wheel ${i + 1} ${COL_NAMES[c]}`);
    });
    const remove = tr.querySelector(".remove");
    remove.setAttribute("aria-label", `remove wheel ${i + 1}`);
    remove.title = `remove wheel W${i + 1}`;
    tr.dataset.field = `wheels[${i}]`;
  });
}

function setRobot(robot) {
  $("wheels").tBodies[0].innerHTML = "";
  $("robot-name").value = robot.name || "";
  robot.wheels.forEach((w) => addRow(w));
}

function robotData() {
  const wheels = [...$("wheels").tBodies[0].rows].map((tr) => {
    const w = {};
    COLS.forEach((c) => { w[c] = value(tr.querySelector(`[data-col=${c}]`)); });
    return w;
  });
  const name = $("robot-name").value.trim();
  return name ? { name, wheels } : { wheels };
}

function analysisData() {
  return { robot: robotData(), theta_deg: value($("theta")),
           twist: { vx: value($("vx")), vy: value($("vy")), omega: value($("omega")) },
           wheel_speed_limit: value($("limit")) };
}

function scenarioData() {
  const ctl = $("ctl-type").value === "pi"
    ? { type: "pi", kp: value($("ctl-kp")), ki: value($("ctl-ki")) }
    : { type: "exponential", gain: value($("ctl-gain")) };
  const kind = $("tgt-type").value;
  let target;
  if (kind === "static") target = { type: "static", x: value($("tgt-x")), y: value($("tgt-y")), theta_deg: value($("tgt-theta")) };
  else if (kind === "trajectory") target = { type: "trajectory", x: $("tgt-xt").value, y: $("tgt-yt").value };
  else if (kind === "recorded") target = { type: "recorded", content_base64: state.recorded || "" };
  else target = { type: "paper", name: $("tgt-paper").value };
  const robot = $("drive-robot").value === "swerve" ? swerveData() : robotData();
  const s = { robot, controller: ctl, target,
              initial_pose: { x: value($("ini-x")), y: value($("ini-y")), theta_deg: value($("ini-theta")) },
              duration: value($("duration")), dt: value($("dt")), integrator: $("integrator").value };
  if ($("use-limit").checked) s.wheel_speed_limit = value($("limit"));
  return s;
}

// ------------------------------------------------------------------------------------- server
// Every request is JSON with the page's token (the server refuses anything else).
async function post(path, body) {
  const resp = await fetch(path, { method: "POST", body: JSON.stringify(body),
    credentials: "same-origin", headers: { "Content-Type": "application/json", "X-Omnikin-Token": TOKEN } });
  const type = resp.headers.get("content-type") || "";
  const payload = type.includes("json") ? await resp.json() : await resp.text();
  return { ok: resp.ok, status: resp.status, payload };
}

// A file's contents (never its name: the server reads no file the page names) as base64,
// refused here when larger than the server's upload limit (the server checks again).
async function fileBase64(file, what) {
  const limit = state.limits.max_upload_bytes;
  if (limit && file.size > limit) throw new Error(`${what}: file is ${file.size} bytes; the limit is ${limit} bytes`);
  const bytes = new Uint8Array(await file.arrayBuffer());
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(bin);
}

// -------------------------------------------------------------------------------- field errors
function clearErrors(scope) {
  scope.querySelectorAll(".bad").forEach((el) => { el.classList.remove("bad"); el.removeAttribute("title"); });
  scope.querySelectorAll(".err").forEach((el) => { el.textContent = ""; });
}

function visible(el) { return el.offsetParent !== null; }

// Put ``error.message`` next to the field it names (``wheels[2].radius``, ``controller.gain``),
// else next to the nearest enclosing field, else in ``fallback``.
function showError(scope, error, fallback) {
  const msg = error.message;
  (error.wheels || []).forEach((i) => {
    const tr = $("wheels").tBodies[0].rows[i];
    if (tr) tr.classList.add("bad");
  });
  const q = (attr, f) => [...scope.querySelectorAll(`[${attr}="${CSS.escape(f)}"]`)].filter(visible)[0];
  const prefixes = [];
  for (let f = error.field; f; ) {
    prefixes.push(f);
    const shorter = f.replace(/(\.[^.[\]]+|\[\d+\])$/, "");
    if (shorter === f) break;
    f = shorter;
  }
  let target = fallback;
  const input = prefixes.map((f) => q("data-field", f)).find((e) => e);
  if (input) {
    input.classList.add("bad");
    input.title = msg;
    const row = input.closest("tr");
    if (row && row.querySelector(".row-err")) target = row.querySelector(".row-err");
  }
  if (target === fallback) {
    const box = prefixes.map((f) => q("data-error-for", f)).find((e) => e);
    if (box) target = box;
  }
  target.textContent = msg;
}

// ------------------------------------------------------------------------------------- drawing
function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}
const pt = (p) => `${p[0]},${-p[1]}`;                      // body/world y up → SVG y down

function fit(svg, lo, hi, pad) {
  const w = Math.max(hi[0] - lo[0], 1e-3), h = Math.max(hi[1] - lo[1], 1e-3);
  const span = Math.max(w, h) * (1 + 2 * pad);
  const cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
  svg.setAttribute("viewBox", `${cx - span / 2} ${-cy - span / 2} ${span} ${span}`);
  return span;
}

function drawRobot(group, drawing, scale, bad) {
  drawing.wheels.forEach((w, i) => {
    const g = el("g", { class: `wheel ${w.kind}${bad && bad.includes(i) ? " bad" : ""}`, "data-wheel": i }, group);
    el("polygon", { points: w.outline.map(pt).join(" "), class: "outline" }, g);
    w.rollers.forEach((r) => el("line", { x1: r[0][0], y1: -r[0][1], x2: r[1][0], y2: -r[1][1], class: "roller" }, g));
    el("line", { x1: w.arrow[0][0], y1: -w.arrow[0][1], x2: w.arrow[1][0], y2: -w.arrow[1][1], class: "arrow", "marker-end": "url(#head)" }, g);
    if (scale) {
      const c = w.center, d = Math.hypot(c[0], c[1]) || 1;    // label outside, away from the origin
      const off = 0.1 * scale;
      const t = el("text", { x: c[0] + off * c[0] / d, y: -(c[1] + off * c[1] / d) + 0.012 * scale, "font-size": 0.035 * scale, class: "label" }, g);
      t.textContent = `W${i + 1}`;
    }
  });
}

function defs(svg) {
  const d = el("defs", {}, svg);
  const m = el("marker", { id: "head", viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 5, markerHeight: 5, orient: "auto-start-reverse" }, d);
  el("path", { d: "M0,0 L10,5 L0,10 z", class: "head" }, m);
}

function drawView(drawing, bad) {
  const svg = $("view");
  svg.innerHTML = "";
  defs(svg);
  // while a wheel is dragged the view box stays put (the pointer must keep its place)
  const span = state.dragging ? svg.viewBox.baseVal.width : fit(svg, drawing.bounds[0], drawing.bounds[1], 0.12);
  const L = span * 0.08;
  el("line", { x1: 0, y1: 0, x2: L, y2: 0, class: "axis x" }, svg);
  el("line", { x1: 0, y1: 0, x2: 0, y2: -L, class: "axis y" }, svg);
  drawRobot(svg, drawing, span, bad);
}

function fmt(v, d = 4) {
  if (v === null || v === undefined) return "—";
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toFixed(d);
}

function renderStatus(r) {
  const status = $("status");
  if (r.rank === 3) {
    status.className = "status good";
    status.textContent = `rank G = 3: omnidirectional (controllable, Eq.30) · condition number ${fmt(r.condition_number, 3)} · singular values ${r.singular_values.map((s) => fmt(s, 3)).join(", ")}`;
  } else {
    status.className = "status badrank";
    status.textContent = `rank G = ${r.rank} < 3: NOT omnidirectional · singular values ${r.singular_values.map((s) => fmt(s, 3)).join(", ")}`;
  }
  const lost = $("lost");
  if (r.lost_motions && r.lost_motions.length) {
    lost.hidden = false;
    lost.textContent = `lost motion: the robot ${r.lost_motions.join("; ")}`;
  } else lost.hidden = true;
  const ul = $("warnings");
  ul.innerHTML = "";
  (r.warnings || []).forEach((w) => { const li = document.createElement("li"); li.textContent = w; ul.appendChild(li); });
}

function renderG(G) {
  const tb = $("gtable").tBodies[0];
  // entries below 1e-12 of the largest are rounding residue of cos/sin (shown as 0)
  const big = Math.max(...G.flat().map(Math.abs)) || 1;
  tb.innerHTML = G.map((row, i) => `<tr><td>W${i + 1}</td>${row.map((v) => `<td>${fmt(Math.abs(v) < 1e-12 * big ? 0 : v)}</td>`).join("")}</tr>`).join("");
}

function renderBars(ws) {
  const box = $("bars");
  const lim = ws.limit;
  const full = Math.max(lim, ws.peak) * 1.05 || 1;
  box.textContent = "";
  const div = (cls, parent) => { const d = document.createElement("div"); d.className = cls; parent.appendChild(d); return d; };
  ws.u.forEach((u, i) => {
    const row = div("bar-row", box);
    const label = document.createElement("span"); label.className = "bar-label"; label.textContent = `W${i + 1}`; row.appendChild(label);
    const track = div("bar-track", row);
    const frac = Math.abs(u) / full * 50;
    const bar = div(Math.abs(u) > lim ? "bar over" : "bar", track);
    bar.style.left = `${u >= 0 ? 50 : 50 - frac}%`;         // CSSOM, allowed by the page's CSP
    bar.style.width = `${frac}%`;
    div("limit", track).style.left = `${50 + lim / full * 50}%`;
    div("limit", track).style.left = `${50 - lim / full * 50}%`;
    const v = document.createElement("span"); v.className = "bar-value"; v.dataset.wheel = String(i);
    v.textContent = `${u.toFixed(3)} rad/s`; row.appendChild(v);
  });
  $("bars-note").textContent = ws.within_limit
    ? `peak |u| = ${ws.peak.toFixed(3)} rad/s, within the limit ${fmt(lim, 2)} rad/s`
    : `peak |u| = ${ws.peak.toFixed(3)} rad/s exceeds the limit ${fmt(lim, 2)} rad/s: desaturating keeps the direction at ${(ws.scale * 100).toFixed(1)} % of this twist`;
  ["vx", "vy", "omega"].forEach((k, j) => { $(`${k}-out`).textContent = ws.twist[j].toFixed(2); });
}

function renderFeasible(f, ws) {
  const svg = $("feasible"), table = $("feasible-table");
  svg.innerHTML = "";
  const poly = f.polygon;
  const all = poly.concat(f.polygon_at_rest);
  const xs = all.map((p) => p[0]).concat([ws.twist[0], 0]), ys = all.map((p) => p[1]).concat([ws.twist[1], 0]);
  const m = Math.max(...xs.map(Math.abs), ...ys.map(Math.abs), 1e-6);
  // while the twist is being dragged here the view box stays put (the pointer keeps its place)
  const span = state.joystick ? svg.viewBox.baseVal.width : fit(svg, [-m, -m], [m, m], 0.08);
  el("line", { x1: -m, y1: 0, x2: m, y2: 0, class: "axis x" }, svg);
  el("line", { x1: 0, y1: m, x2: 0, y2: -m, class: "axis y" }, svg);
  el("polygon", { points: f.polygon_at_rest.map(pt).join(" "), class: "region-rest" }, svg);
  if (poly.length) el("polygon", { points: poly.map(pt).join(" "), class: "region" }, svg);
  el("circle", { cx: ws.twist[0], cy: -ws.twist[1], r: span * 0.015, class: ws.within_limit ? "twist" : "twist over" }, svg);
  const lab = (x, y, s) => { const t = el("text", { x, y, "font-size": span * 0.04, class: "label" }, svg); t.textContent = s; };
  lab(m * 0.85, -span * 0.02, "vx");
  lab(span * 0.04, -m * 0.9, "vy");
  const cells = [];
  for (let k = 0; k < f.directions_deg.length; k += f.directions_deg.length / 8) {
    cells.push([f.directions_deg[k].toFixed(0), f.top_speed[k].toFixed(3)]);
  }
  const scale = ws.twist_scale_to_limit;
  const block = (part) => `<tr><th scope="row">direction (ω = 0)</th>${part.map((c) => `<td>${c[0]}°</td>`).join("")}</tr>` +
    `<tr><th scope="row">top speed [m/s]</th>${part.map((c) => `<td>${c[1]}</td>`).join("")}</tr>`;
  table.innerHTML = `<p>polygon: translation speeds (v<sub>x</sub>, v<sub>y</sub>) [m/s] allowed at ω = ${fmt(f.omega, 2)} rad/s${poly.length ? "" : " (none: this ω is beyond the top spin)"}; dashed: at ω = 0; dot: this twist. ` +
    `Top spin ${f.top_spin.toFixed(3)} rad/s · fastest ${f.fastest.speed.toFixed(3)} m/s at ${f.fastest.angle_deg.toFixed(1)}° · slowest ${f.slowest.speed.toFixed(3)} m/s at ${f.slowest.angle_deg.toFixed(1)}°` +
    (scale != null ? ` · this twist × ${scale.toFixed(3)} reaches the limit` : "") + `</p>` +
    // eight directions in two blocks of four, so that the table fits the narrowest panel
    `<table class="dirs">${block(cells.slice(0, 4))}${block(cells.slice(4))}</table>`;
}

function render(r) {
  clearErrors($("panel-wheels"));
  clearErrors($("panel-twist")); clearErrors($("panel-g"));
  $("err-robot").textContent = "";
  drawView(r.drawing);
  renderStatus(r);
  renderG(r.G);
  renderBars(r.wheel_speeds);
  renderFeasible(r.feasible, r.wheel_speeds);
  for (const id of ["panel-g", "panel-twist", "panel-feasible"]) $(id).classList.remove("stale");
  document.body.dataset.valid = "1";
}

function renderError(r) {
  clearErrors($("panel-wheels"));
  clearErrors($("panel-twist")); clearErrors($("panel-g"));
  const e = r.error;
  showError(document.querySelector("main"), e, $("err-robot"));
  if (r.drawing) {                 // a robot refused for its layout: still drawn, rank shown
    drawView(r.drawing, e.wheels);
    renderStatus(r);
  } else {
    const status = $("status");
    status.className = "status badrank";
    status.textContent = "the design is not valid: see the message beside the field";
    $("lost").hidden = true;
  }
  for (const id of ["panel-g", "panel-twist", "panel-feasible"]) $(id).classList.add("stale");
  document.body.dataset.valid = "0";
}

// Send the design now; while a request is on its way, keep only the latest edit for after it.
function update() {
  state.rev += 1;
  state.editAt = performance.now();
  const job = { rev: state.rev, at: state.editAt, data: analysisData() };
  if (state.inFlight) { state.pending = job; return; }
  send(job);
}

async function send(job) {
  state.inFlight = true;
  try {
    const { payload } = await post("/api/analyse", job.data);
    if (payload && payload.error) renderError(payload); else render(payload);
  } catch (exc) {
    $("err-robot").textContent = `no answer could be shown (${exc})`;   // network or page error
  } finally {
    state.inFlight = false;
  }
  state.shown = job.rev;
  state.last = { rev: job.rev, ms: performance.now() - job.at };
  document.body.dataset.rev = String(job.rev);
  if (state.pending) { const next = state.pending; state.pending = null; send(next); }
}

// Drag a wheel in the top view: its centre follows the pointer (SVG's own screen → view-box
// mapping; rounded to the millimetre) and the design is re-analysed as it moves.
function enableDragging() {
  const svg = $("view");
  let dragging = null;
  const toBody = (ev) => {
    const p = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(svg.getScreenCTM().inverse());
    return [Math.round(p.x * 1000) / 1000, Math.round(-p.y * 1000) / 1000];
  };
  svg.addEventListener("pointerdown", (ev) => {
    const g = ev.target.closest("g.wheel");
    if (!g) return;
    dragging = Number(g.dataset.wheel);
    state.dragging = true;
    svg.setPointerCapture(ev.pointerId);
    ev.preventDefault();
  });
  svg.addEventListener("pointermove", (ev) => {
    if (dragging === null) return;
    const tr = $("wheels").tBodies[0].rows[dragging];
    if (!tr) return;
    const [x, y] = toBody(ev);
    tr.querySelector("[data-col=x]").value = String(x);
    tr.querySelector("[data-col=y]").value = String(y);
    update();
  });
  const stop = () => { if (dragging !== null) { dragging = null; state.dragging = false; update(); } };
  svg.addEventListener("pointerup", stop);
  svg.addEventListener("pointercancel", stop);
}

// The feasible-speed panel is also a joystick: press or drag in it to set the twist's (v_x, v_y)
// to the point under the pointer (the sliders follow; ω stays).
function enableJoystick() {
  const svg = $("feasible");
  let active = false;
  const set = (ev) => {
    const p = new DOMPoint(ev.clientX, ev.clientY).matrixTransform(svg.getScreenCTM().inverse());
    for (const [id, v] of [["vx", p.x], ["vy", -p.y]]) {
      const e = $(id);
      e.value = String(Math.min(Number(e.max), Math.max(Number(e.min), Math.round(v * 100) / 100)));
    }
    update();
  };
  svg.addEventListener("pointerdown", (ev) => {
    active = true; state.joystick = true;
    svg.setPointerCapture(ev.pointerId);
    ev.preventDefault();
    set(ev);
  });
  svg.addEventListener("pointermove", (ev) => { if (active) set(ev); });
  const stop = () => { if (active) { active = false; state.joystick = false; update(); } };
  svg.addEventListener("pointerup", stop);
  svg.addEventListener("pointercancel", stop);
}

// ------------------------------------------------------------------------------------- swerve
// A swerve robot (a shipped example, an uploaded file, or edited here): its module table is the
// robot; the server answers with its module states for the twist of the sliders and its limits.
const SCOLS = ["x", "y", "radius", "steering_rate_limit"];
const SCOL_NAMES = { x: "x [m]", y: "y [m]", radius: "r [m]", steering_rate_limit: "steering rate limit [rad/s]" };

function addModule(w) {
  const tbody = $("swerve-modules").tBodies[0];
  const tr = document.createElement("tr");
  tr.innerHTML = `<td class="idx"></td>` +
    SCOLS.map((c) => `<td><input data-col="${c}" size="7"></td>`).join("") +
    `<td class="out spin"></td><td class="out angle"></td>` +
    `<td><button type="button" class="remove" title="remove this module">×</button></td>`;
  SCOLS.forEach((c) => {
    const v = w ? w[c] : undefined;
    tr.querySelector(`[data-col=${c}]`).value = v === undefined || v === null ? "" : String(v);
  });
  tbody.appendChild(tr);
  renumberModules();
}

function renumberModules() {
  [...$("swerve-modules").tBodies[0].rows].forEach((tr, i) => {
    tr.querySelector(".idx").textContent = `M${i + 1}`;
    SCOLS.forEach((c) => {
      const input = tr.querySelector(`[data-col=${c}]`);
      input.dataset.swerveField = `robot.wheels[${i}].${c}`;
      input.setAttribute("aria-label", `module ${i + 1} ${SCOL_NAMES[c]}`);
    });
    const remove = tr.querySelector(".remove");
    remove.setAttribute("aria-label", `remove module ${i + 1}`);
    remove.title = `remove module M${i + 1}`;
  });
}

function setSwerve(robot) {
  $("swerve-modules").tBodies[0].innerHTML = "";
  $("swerve-name").value = robot.name || "";
  robot.wheels.forEach((w) => addModule(w));
  $("swerve-out").hidden = false;
  updateSwerve();
}

// The robot mapping of the module table (a blank steering rate: no limit).
function swerveData() {
  const wheels = [...$("swerve-modules").tBodies[0].rows].map((tr) => {
    const w = { type: "swerve" };
    SCOLS.forEach((c) => {
      const input = tr.querySelector(`[data-col=${c}]`);
      if (c !== "steering_rate_limit" || input.value.trim() !== "") w[c] = value(input);
    });
    return w;
  });
  const name = $("swerve-name").value.trim();
  return name ? { name, wheels } : { wheels };
}

// Answers may come back out of order: only the newest request's is drawn.
async function updateSwerve() {
  if ($("swerve-out").hidden) return;
  const rev = state.swerveRev = (state.swerveRev || 0) + 1;
  const body = { robot: swerveData(), twist: { vx: value($("vx")), vy: value($("vy")), omega: value($("omega")) },
                 wheel_speed_limit: value($("limit")) };
  const { payload } = await post("/api/swerve", body);
  if (rev !== state.swerveRev) return;
  const table = $("swerve-modules");
  table.querySelectorAll(".bad").forEach((e) => { e.classList.remove("bad"); e.removeAttribute("title"); });
  if (payload.error) {
    $("err-swerve").textContent = payload.error.message;
    const f = payload.error.field;
    const input = f && table.querySelector(`[data-swerve-field="${CSS.escape(f)}"]`);
    if (input) { input.classList.add("bad"); input.title = payload.error.message; }
    table.querySelectorAll("td.out").forEach((td) => { td.textContent = "—"; });
    $("swerve-view").innerHTML = "";
  } else {
    $("err-swerve").textContent = "";
    renderSwerve(payload);
  }
  document.body.dataset.swerve = String(Number(document.body.dataset.swerve || 0) + 1);
}

// Each module at its place, pointing at its angle, its arrow as long as its share of the peak
// spin (backwards for a negative spin); the lengths and angles are the server's.
function drawSwerve(r) {
  const svg = $("swerve-view");
  svg.innerHTML = "";
  defs(svg);
  const xs = r.modules.wheels.map((w) => w.x), ys = r.modules.wheels.map((w) => w.y);
  const span = fit(svg, [Math.min(...xs), Math.min(...ys)], [Math.max(...xs), Math.max(...ys)], 0.25);
  const L = span * 0.08;
  el("line", { x1: 0, y1: 0, x2: L, y2: 0, class: "axis x" }, svg);
  el("line", { x1: 0, y1: 0, x2: 0, y2: -L, class: "axis y" }, svg);
  const peak = Math.max(...r.states.map((s) => Math.abs(s.speed))) || 1;
  r.modules.wheels.forEach((w, i) => {
    const g = el("g", { class: "wheel swerve", "data-module": i }, svg);
    const a = (r.states[i].angle_deg * Math.PI) / 180, c = Math.cos(a), s = Math.sin(a);
    const half = Math.max(w.radius, span * 0.01), width = half * 0.5;
    const corner = (u, v) => pt([w.x + u * c - v * s, w.y + u * s + v * c]);
    el("polygon", { points: [corner(half, width), corner(-half, width), corner(-half, -width), corner(half, -width)].join(" "), class: "outline" }, g);
    const k = (r.states[i].speed / peak) * span * 0.15;
    if (k !== 0) el("line", { x1: w.x, y1: -w.y, x2: w.x + k * c, y2: -(w.y + k * s), class: "arrow", "marker-end": "url(#head)" }, g);
    const t = el("text", { x: w.x + span * 0.03, y: -w.y - span * 0.03, "font-size": 0.035 * span, class: "label" }, g);
    t.textContent = `M${i + 1}`;
  });
}

function renderSwerve(r) {
  $("swerve-mobility").textContent = r.mobility;
  [...$("swerve-modules").tBodies[0].rows].forEach((tr, i) => {
    const s = r.states[i];
    tr.querySelector(".spin").textContent = fmt(s.speed, 3);
    tr.querySelector(".angle").textContent = fmt(s.angle_deg, 1);
  });
  drawSwerve(r);
  $("swerve-note").textContent = r.within_limit
    ? `peak spin ${fmt(r.peak, 3)} rad/s, within the limit ${fmt(r.limit, 2)} rad/s` +
      (r.scale_to_limit != null ? ` · this twist × ${fmt(r.scale_to_limit, 3)} reaches it` : "")
    : `peak spin ${fmt(r.peak, 3)} rad/s exceeds the limit ${fmt(r.limit, 2)} rad/s (× ${fmt(r.scale_to_limit, 3)} to keep within it)`;
  const f = r.feasible;
  const cells = f.directions_deg.map((d, k) => [d.toFixed(0), f.top_speed[k].toFixed(3)]);
  const block = (part) => `<tr><th scope="row">direction (ω = 0)</th>${part.map((c) => `<td>${c[0]}°</td>`).join("")}</tr>` +
    `<tr><th scope="row">top speed [m/s]</th>${part.map((c) => `<td>${c[1]}</td>`).join("")}</tr>`;
  $("swerve-limits").innerHTML = `<p>under the wheel limit: top spin ${f.top_spin.toFixed(3)} rad/s (in place)</p>` +
    `<table class="dirs">${block(cells.slice(0, 4))}${block(cells.slice(4))}</table>`;
}

async function downloadSwerve() {
  $("err-swerve").textContent = "";
  const { ok, payload } = await post("/api/swerve-robot", swerveData());
  if (!ok) { $("err-swerve").textContent = payload.error ? payload.error.message : "download refused"; return; }
  saveText(payload, `${($("swerve-name").value.trim() || "swerve").replace(/[^\w.-]+/g, "_")}.yaml`);
}

// ---------------------------------------------------------------------------------------- drive
function stopAnimation() { if (state.anim) cancelAnimationFrame(state.anim); state.anim = null; }

// A tick step of 1, 2 or 5 × 10^k metres giving about six ticks across ``span`` [m].
function tickStep(span) {
  const raw = span / 6, p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw * (1 - 1e-9));
}

// Grid lines, tick labels in metres along the bottom and left edges, the world axes through the
// origin and a scale bar one tick long, in the drive's world coordinates (y up).
function drawAxes(svg, span) {
  // the region on screen: the view box, widened to the element's shape (it is centred, "meet")
  const vb = svg.viewBox.baseVal;
  const w = svg.clientWidth || 1, h = svg.clientHeight || 1;
  const k = Math.min(w / vb.width, h / vb.height);
  const cx = vb.x + vb.width / 2, cy = vb.y + vb.height / 2;
  const x0 = cx - w / k / 2, x1 = cx + w / k / 2, top = cy - h / k / 2, bottom = cy + h / k / 2;  // SVG y down
  const step = tickStep(span);
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const label = (v) => (Math.abs(v) < step * 1e-9 ? 0 : v).toFixed(digits);
  const font = span * 0.026;
  const g = el("g", { class: "axes", "data-step": String(step) }, svg);
  for (let i = Math.ceil(x0 / step); i * step <= x1; i++) {
    const x = i * step;
    el("line", { x1: x, y1: top, x2: x, y2: bottom, class: "grid" }, g);
    const t = el("text", { x, y: bottom - font * 0.4, "font-size": font, class: "tick x", "data-value": label(x) }, g);
    t.textContent = label(x);
  }
  for (let i = Math.ceil(-bottom / step); i * step <= -top; i++) {
    const y = i * step;                                        // world y; SVG y is −y
    el("line", { x1: x0, y1: -y, x2: x1, y2: -y, class: "grid" }, g);
    if (-y < top + font * 2 || -y > bottom - font * 1.5) continue;   // room for the titles
    const t = el("text", { x: x0 + font * 0.3, y: -y, dy: -font * 0.25, "font-size": font, class: "tick y", "data-value": label(y) }, g);
    t.textContent = label(y);
  }
  if (x0 < 0 && x1 > 0) el("line", { x1: 0, y1: top, x2: 0, y2: bottom, class: "axis y" }, g);
  if (top < 0 && bottom > 0) el("line", { x1: x0, y1: 0, x2: x1, y2: 0, class: "axis x" }, g);
  const title = (x, y, text, cls) => { const t = el("text", { x, y, "font-size": font, class: cls }, g); t.textContent = text; };
  title(x1 - font * 0.4, bottom - font * 1.6, "x [m]", "axis-title end");
  title(x0 + font * 0.3, top + font * 1.2, "y [m]", "axis-title");
  // scale bar: one tick step, bottom right, above the x labels
  const bx = x1 - font * 1.2 - step, by = bottom - font * 3.2;
  const bar = el("g", { class: "scalebar", "data-length": String(step) }, g);
  el("line", { x1: bx, y1: by, x2: bx + step, y2: by, class: "bar" }, bar);
  for (const x of [bx, bx + step]) el("line", { x1: x, y1: by - font * 0.35, x2: x, y2: by + font * 0.35, class: "bar" }, bar);
  const t = el("text", { x: bx + step / 2, y: by - font * 0.6, "font-size": font, class: "label" }, bar);
  t.textContent = `${label(step)} m`;
}

function drawDrive(res) {
  stopAnimation();
  const svg = $("drive");
  svg.innerHTML = "";
  defs(svg);
  const all = res.pose.concat(res.reference);
  const lo = [Math.min(...all.map((p) => p[0])), Math.min(...all.map((p) => p[1]))];
  const hi = [Math.max(...all.map((p) => p[0])), Math.max(...all.map((p) => p[1]))];
  const b = res.drawing.bounds;
  const r = Math.max(Math.abs(b[0][0]), Math.abs(b[0][1]), Math.abs(b[1][0]), Math.abs(b[1][1]));
  const span = fit(svg, [lo[0] - r, lo[1] - r], [hi[0] + r, hi[1] + r], 0.12);
  drawAxes(svg, span);
  el("polyline", { points: res.reference.map(pt).join(" "), class: "reference" }, svg);
  el("polyline", { points: res.pose.map(pt).join(" "), class: "path" }, svg);
  const robot = el("g", { class: "moving" }, svg);
  if (res.drawing.outline) el("polygon", { points: res.drawing.outline.map(pt).join(" "), class: "body" }, robot);
  drawRobot(robot, res.drawing, 0);
  // a swerve robot: each module's wheel (2r long) turned to the run's module angle of the frame
  const modules = (res.drawing.modules || []).map((m) => ({ ...m, shape: el("polygon", { class: "outline" }, el("g", { class: "wheel swerve" }, robot)) }));
  const turn = (k) => modules.forEach((m, i) => {
    const a = res.module_angles[k][i], c = Math.cos(a), s = Math.sin(a), h = m.radius, w = 0.35 * m.radius;
    const corner = (u, v) => pt([m.center[0] + u * c - v * s, m.center[1] + u * s + v * c]);
    m.shape.setAttribute("points", [corner(h, w), corner(-h, w), corner(-h, -w), corner(h, -w)].join(" "));
    m.shape.dataset.angle = String(a);
  });
  const marker = el("circle", { r: span * 0.01, class: "target" }, svg);
  const clock = el("text", { x: lo[0] - r, y: -hi[1] - r + span * 0.03, "font-size": span * 0.03, class: "label" }, svg);
  const n = res.t.length, duration = res.t[n - 1] || 1;
  const seconds = Math.min(4, Math.max(2, duration));   // animation length on screen
  const start = performance.now();
  const step = () => {
    const k = Math.min(n - 1, Math.floor(((performance.now() - start) / 1000) / seconds * (n - 1)));
    const p = res.pose[k], q = res.reference[k];
    robot.setAttribute("transform", `translate(${p[0]},${-p[1]}) rotate(${-p[2] * 180 / Math.PI})`);
    if (modules.length) turn(k);
    marker.setAttribute("cx", q[0]); marker.setAttribute("cy", -q[1]);
    clock.textContent = `t = ${res.t[k].toFixed(2)} s   peak |u| = ${res.peak_u[k].toFixed(2)} rad/s`;
    if (k < n - 1) state.anim = requestAnimationFrame(step);
    else { state.anim = null; document.body.dataset.driveDone = String(Number(document.body.dataset.driveDone || 0) + 1); }
  };
  step();
  const m = res.metrics;
  $("drive-metrics").textContent = `${res.steps} steps, ${res.n_wheels} ${modules.length ? "modules" : "wheels"} · settling time (2 % band) ` +
    `${m.settling_time === null ? "not within the run" : m.settling_time.toFixed(2) + " s"} · overshoot ${(m.overshoot * 100).toFixed(1)} % · ` +
    `peak |u| ${m.peak_wheel_speed.toFixed(2)} rad/s · final error (${m.final_error.map((e) => fmt(e, 4)).join(", ")})`;
}

// A drive's robot errors (``robot.wheels[1].x``) belong beside the fields of the robot driven:
// the wheel table's, or the swerve panel's module table.
function showDriveError(e) {
  if (e.field && e.field.startsWith("robot") && $("drive-robot").value === "swerve") {
    const input = $("swerve-modules").querySelector(`[data-swerve-field="${CSS.escape(e.field)}"]`);
    if (input) { input.classList.add("bad"); input.title = e.message; }
    $("err-drive").textContent = e.message;
  } else if (e.field && e.field.startsWith("robot.")) {
    showError(document.querySelector("main"), { ...e, field: e.field.slice(6) }, $("err-drive"));
    $("err-drive").textContent = e.message;
  } else showError($("drive-form"), e, $("err-drive"));
}

async function runDrive(ev) {
  ev.preventDefault();
  const form = $("drive-form");
  clearErrors(form);
  if ($("drive-robot").value === "swerve" && $("swerve-out").hidden) {
    $("err-drive").textContent = "the swerve panel has no robot: choose one there (or upload a swerve robot file) first";
    return;
  }
  $("err-drive").textContent = "running…";
  const { payload } = await post("/api/drive", scenarioData());
  $("err-drive").textContent = "";
  if (payload.error) { showDriveError(payload.error); return; }
  drawDrive(payload);
}

// ------------------------------------------------------------------------------ files in / out
function saveText(text, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type: "application/yaml" }));
  a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function downloadRobot() {
  $("err-files").textContent = "";
  const { ok, payload } = await post("/api/robot", robotData());
  if (!ok) { showError(document.querySelector("main"), payload.error, $("err-files")); return; }
  saveText(payload, `${($("robot-name").value.trim() || "robot").replace(/[^\w.-]+/g, "_")}.yaml`);
}

async function downloadScenario() {
  const form = $("drive-form");
  clearErrors(form);
  const { ok, payload } = await post("/api/scenario", scenarioData());
  if (!ok) { showDriveError(payload.error); return; }
  saveText(payload, "scenario.yaml");
}

async function upload() {
  const file = $("upload").files[0];
  $("err-files").textContent = "";
  if (!file) return;
  let res;
  try { res = await post("/api/upload", { content_base64: await fileBase64(file, "upload") }); }
  catch (exc) { $("upload").value = ""; $("err-files").textContent = exc.message || `upload failed: ${exc}`; return; }
  $("upload").value = "";
  if (!res.ok) { $("err-files").textContent = res.payload.error ? res.payload.error.message : `upload refused (${res.status})`; return; }
  if (res.payload.swerve_robot) {          // a swerve robot file: the swerve panel's robot
    $("swerve-preset").value = "";
    setSwerve(res.payload.swerve_robot);
    document.body.dataset.uploaded = String(Number(document.body.dataset.uploaded || 0) + 1);
    return;
  }
  setRobot(res.payload.robot);
  $("preset").value = "";
  if (res.payload.error) $("err-files").textContent = res.payload.error;
  document.body.dataset.uploaded = String(Number(document.body.dataset.uploaded || 0) + 1);
  update();
}

// ---------------------------------------------------------------------------------------- start
async function loadRecorded() {
  const file = $("tgt-csv").files[0];
  state.recorded = null;
  clearErrors($("drive-form"));
  if (!file) return;
  try { state.recorded = await fileBase64(file, "target"); }
  catch (exc) { $("tgt-csv").value = ""; $("err-drive").textContent = exc.message; }
}

async function start() {
  const resp = await fetch("/api/initial", { credentials: "same-origin", headers: { "X-Omnikin-Token": TOKEN } });
  const init = await resp.json();
  state.presets = init.presets;
  state.limits = init.limits || {};
  const sel = $("preset");
  init.presets.forEach((p) => { const o = document.createElement("option"); o.value = p.id; o.textContent = p.label; sel.appendChild(o); });
  sel.addEventListener("change", () => {
    const p = state.presets.find((q) => q.id === sel.value);
    if (p) { setRobot(p.robot); update(); }
  });
  setRobot(init.robot);
  state.swervePresets = init.swerve_presets || [];
  const ssel = $("swerve-preset");
  state.swervePresets.forEach((p) => { const o = document.createElement("option"); o.value = p.id; o.textContent = p.label; ssel.appendChild(o); });
  ssel.addEventListener("change", () => {
    const p = state.swervePresets.find((q) => q.id === ssel.value);
    if (p) setSwerve(JSON.parse(JSON.stringify(p.robot)));
  });
  for (const id of ["vx", "vy", "omega", "limit"]) $(id).addEventListener("input", updateSwerve);
  $("swerve-modules").addEventListener("input", updateSwerve);
  $("swerve-name").addEventListener("input", updateSwerve);
  $("swerve-modules").addEventListener("click", (ev) => {
    if (ev.target.classList.contains("remove")) { ev.target.closest("tr").remove(); renumberModules(); updateSwerve(); }
  });
  $("add-module").addEventListener("click", () => { addModule({ x: 0, y: 0, radius: 0.05 }); updateSwerve(); });
  $("download-swerve").addEventListener("click", downloadSwerve);
  $("wheels").addEventListener("input", update);
  $("wheels").addEventListener("click", (ev) => {
    if (ev.target.classList.contains("remove")) { ev.target.closest("tr").remove(); renumber(); update(); }
  });
  $("add-wheel").addEventListener("click", () => { addRow({ x: 0, y: 0, alpha_deg: 90, beta_deg: 0, radius: 0.05 }); update(); });
  for (const id of ["robot-name", "theta", "vx", "vy", "omega", "limit"]) $(id).addEventListener("input", update);
  $("ctl-type").addEventListener("change", () => {
    const pi = $("ctl-type").value === "pi";
    document.querySelectorAll(".ctl-pi").forEach((e) => { e.hidden = !pi; });
    document.querySelectorAll(".ctl-exp").forEach((e) => { e.hidden = pi; });
  });
  $("tgt-type").addEventListener("change", () => {
    for (const k of ["static", "trajectory", "paper", "recorded"]) document.querySelectorAll(`.tgt-${k}`).forEach((e) => { e.hidden = $("tgt-type").value !== k; });
  });
  $("drive-form").addEventListener("submit", runDrive);
  $("drive-form").addEventListener("input", () => { clearErrors($("drive-form")); });
  enableDragging();
  enableJoystick();
  $("download-robot").addEventListener("click", downloadRobot);
  $("download-scenario").addEventListener("click", downloadScenario);
  $("upload").addEventListener("change", upload);
  $("tgt-csv").addEventListener("change", loadRecorded);
  update();
  const wait = () => (state.inFlight ? setTimeout(wait, 5) : (document.body.dataset.ready = "1"));
  wait();
}

document.addEventListener("DOMContentLoaded", start);
