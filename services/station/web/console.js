// The Holdfast web console (issue #13): the station's live view over a
// WebSocket (/ws, 10 Hz), commands as JSON POSTs under /api/ with the
// session token. No library, no network but the station's.
"use strict";

const params = new URLSearchParams(location.search);
if (params.get("token")) {
  sessionStorage.setItem("holdfast-token", params.get("token"));
  // Jupyter-style: the token leaves the address bar (and the history) once read.
  history.replaceState(null, "", location.pathname);
}
const token = sessionStorage.getItem("holdfast-token") || "";
const $ = (id) => document.getElementById(id);
const fmt = (v, d = 2) => (typeof v === "number" && isFinite(v) ? v.toFixed(d) : "-");

let info = { thrusters: [] };
let last = null;          // the newest snapshot
const trail = [];         // [x, y] of the vehicle, newest last
const refTrail = [];      // [x, y] of the reference in use (eta_d): where guidance took it
const errHistory = [];    // [sim_t, position error]
const window_s = 60;

async function api(path, body) {
  const r = await fetch("/api/" + path, {
    method: body === undefined ? "GET" : "POST",
    headers: { "Authorization": "Bearer " + token, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  let j = {};
  try { j = await r.json(); } catch (e) { j = { error: "HTTP " + r.status }; }
  return { status: r.status, body: j };
}

function showResult(text, ok) {
  const el = $("result");
  el.textContent = text;
  el.className = "result " + (ok ? "ok" : "bad");
}

async function command(name, body) {
  showResult(name + ": sent, waiting for the vehicle's echo...", true);
  const r = await api(name, body || {});
  const b = r.body;
  if (r.status === 200) {
    showResult(name + (name === "setpoint" ? " #" + b.sequence + " in use" : " applied: " + b.vehicle_mode) +
               " (echoed in " + fmt(b.ack_s * 1e3, 0) + " ms)", true);
  } else if (r.status === 409) {
    showResult(name + " refused: " + (b.refusal || "") + (b.field ? " (" + b.field + ")" : "") + (b.reason ? ": " + b.reason : ""), false);
  } else if (r.status === 403) {
    showResult(name + ": forbidden (no or wrong token: open the address the station printed)", false);
  } else {
    const why = b.error || (b.echoed === false ? "not echoed in time (link lost?)"
                            : b.allocator_latched === false ? "the controller is " + b.vehicle_mode +
                                  ", but the allocator did not report its own latch: send it again, or cut the thrusters' power"
                            : "HTTP " + r.status);
    showResult(name + ": " + why, false);
  }
  return r;
}

$("estop").addEventListener("click", () => command("estop"));
$("arm").addEventListener("click", () => command("arm"));
$("disarm").addEventListener("click", () => command("disarm"));
$("reset").addEventListener("click", () => command("reset"));
$("spform").addEventListener("submit", (ev) => {
  ev.preventDefault();
  const f = ev.target;
  const pose = ["x", "y", "z", "phi", "theta", "psi"].map((k) => Number(f.elements[k].value));
  if (pose.some((v) => !isFinite(v))) {
    showResult("setpoint: every field must be a number", false);
    return;
  }
  command("setpoint", { pose });
});
// A keyboard E-stop as well: Escape twice within a second.
let lastEsc = 0;
document.addEventListener("keydown", (ev) => {
  if (ev.key !== "Escape") return;
  if (Date.now() - lastEsc < 1000) command("estop");
  lastEsc = Date.now();
});

// ------------------------------------------------------------------ drawing

function drawTop(s) {
  const c = $("topview"), g = c.getContext("2d");
  const W = c.width, H = c.height;
  g.clearRect(0, 0, W, H);
  const pts = trail.concat(refTrail);
  if (s.eta_d) pts.push([s.eta_d[0], s.eta_d[1]]);
  if (s.target) pts.push([s.target[0], s.target[1]]);
  let cx = 0, cy = 0, span = 4;
  if (pts.length) {
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    const minx = Math.min(...xs), maxx = Math.max(...xs), miny = Math.min(...ys), maxy = Math.max(...ys);
    cx = (minx + maxx) / 2; cy = (miny + maxy) / 2;
    span = Math.max(4, 1.3 * Math.max(maxx - minx, maxy - miny));
  }
  const k = Math.min(W, H) / span;
  // North (x) up, east (y) right.
  const P = (x, y) => [W / 2 + (y - cy) * k, H / 2 - (x - cx) * k];
  g.strokeStyle = "#1c2a36"; g.lineWidth = 1;
  const step = span > 20 ? 5 : 1;
  for (let v = Math.floor((cx - span) / step) * step; v < cx + span; v += step) {
    const [, py] = P(v, cy); g.beginPath(); g.moveTo(0, py); g.lineTo(W, py); g.stroke();
  }
  for (let v = Math.floor((cy - span) / step) * step; v < cy + span; v += step) {
    const [px] = P(cx, v); g.beginPath(); g.moveTo(px, 0); g.lineTo(px, H); g.stroke();
  }
  g.fillStyle = "#6c8197"; g.font = "11px sans-serif"; g.fillText("grid " + step + " m", 6, H - 6);
  if (trail.length > 1) {
    g.strokeStyle = "#4f6f8f"; g.lineWidth = 1.5; g.beginPath();
    trail.forEach((p, i) => { const [a, b] = P(p[0], p[1]); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
    g.stroke();
  }
  // The reference track: where the reference (eta_d) has been, and, when
  // the station has it, the reference over the horizon ahead.
  const ahead = s.reference_xyz && s.reference_xyz.length > 1 ? s.reference_xyz : [];
  for (const line of [refTrail, ahead]) {
    if (line.length < 2) continue;
    g.strokeStyle = "#ba68c8"; g.lineWidth = 2; g.beginPath();
    line.forEach((p, i) => { const [a, b] = P(p[0], p[1]); if (i) g.lineTo(a, b); else g.moveTo(a, b); });
    g.stroke();
  }
  if (s.target) {
    const [a, b] = P(s.target[0], s.target[1]);
    g.strokeStyle = "#ffd54f"; g.lineWidth = 2;
    g.beginPath(); g.moveTo(a - 8, b); g.lineTo(a + 8, b); g.moveTo(a, b - 8); g.lineTo(a, b + 8); g.stroke();
  }
  if (s.eta) {
    const [a, b] = P(s.eta[0], s.eta[1]);
    const psi = s.eta[5];
    g.save(); g.translate(a, b); g.rotate(psi);
    g.fillStyle = "#4fc3f7"; g.beginPath(); g.moveTo(0, -12); g.lineTo(7, 8); g.lineTo(-7, 8); g.closePath(); g.fill();
    g.restore();
  }
}

function drawAttitude(s) {
  const c = $("attitude"), g = c.getContext("2d"), W = c.width, H = c.height;
  g.clearRect(0, 0, W, H);
  if (!s.eta) return;
  const phi = s.eta[3], theta = s.eta[4];
  g.save(); g.translate(W / 2, H / 2); g.rotate(-phi);
  const off = theta * 180 / Math.PI * 2;  // 2 px per degree
  g.fillStyle = "#1e4a73"; g.fillRect(-W, -H * 2 + off, W * 2, H * 2);
  g.fillStyle = "#4a3520"; g.fillRect(-W, off, W * 2, H * 2);
  g.strokeStyle = "#fff"; g.beginPath(); g.moveTo(-W, off); g.lineTo(W, off); g.stroke();
  g.restore();
  g.strokeStyle = "#ffd54f"; g.lineWidth = 3; g.beginPath(); g.moveTo(W / 2 - 30, H / 2); g.lineTo(W / 2 - 8, H / 2);
  g.moveTo(W / 2 + 8, H / 2); g.lineTo(W / 2 + 30, H / 2); g.stroke();
  g.fillStyle = "#fff"; g.font = "11px sans-serif"; g.fillText("hdg " + fmt(s.eta[5] * 180 / Math.PI, 0) + "°", 4, 12);
}

function drawDepth(s) {
  const c = $("depth"), g = c.getContext("2d"), W = c.width, H = c.height;
  g.clearRect(0, 0, W, H);
  if (!s.eta) return;
  const z = s.eta[2], zd = s.target ? s.target[2] : 0;
  const top = Math.min(0, z, zd) - 0.5, bottom = Math.max(z, zd, 2) + 0.5;
  const Y = (v) => (v - top) / (bottom - top) * H;
  g.fillStyle = "#1e4a73"; g.fillRect(0, Y(0), W, H - Y(0));
  g.strokeStyle = "#ffd54f"; g.beginPath(); g.moveTo(0, Y(zd)); g.lineTo(W, Y(zd)); g.stroke();
  g.fillStyle = "#4fc3f7"; g.fillRect(W / 2 - 8, Y(z) - 4, 16, 8);
  g.fillStyle = "#fff"; g.font = "11px sans-serif"; g.fillText(fmt(z, 2) + " m", 2, 12);
}

function drawErr() {
  const c = $("errplot"), g = c.getContext("2d"), W = c.width, H = c.height;
  g.clearRect(0, 0, W, H);
  if (errHistory.length < 2) return;
  const t1 = errHistory[errHistory.length - 1][0], t0 = t1 - window_s;
  const ymax = Math.max(0.1, ...errHistory.map((p) => p[1])) * 1.1;
  g.strokeStyle = "#24323f"; g.fillStyle = "#6c8197"; g.font = "11px sans-serif";
  g.fillText(fmt(ymax, 2) + " m", 4, 12);
  g.strokeStyle = "#4fc3f7"; g.lineWidth = 1.5; g.beginPath();
  errHistory.forEach((p, i) => {
    const x = (p[0] - t0) / window_s * W, y = H - p[1] / ymax * H;
    if (i) g.lineTo(x, y); else g.moveTo(x, y);
  });
  g.stroke();
}

function drawThrusters(s) {
  const el = $("thrusters");
  const n = s.thrusters || 0;
  if (el.childElementCount !== n) {
    el.innerHTML = "";
    for (let i = 0; i < n; ++i) {
      const name = (info.thrusters[i] && info.thrusters[i].name) || "T" + i;
      const row = document.createElement("div");
      row.className = "thr";
      row.innerHTML = '<span class="name"></span><div class="bar"><div class="mid"></div><div class="fill"></div></div><span class="val"></span>';
      row.querySelector(".name").textContent = name;
      el.appendChild(row);
    }
  }
  for (let i = 0; i < n; ++i) {
    const row = el.children[i], u = s.thrust_n[i];
    const lim = (info.thrusters[i] && Math.max(Math.abs(info.thrusters[i].max_n), Math.abs(info.thrusters[i].min_n))) || 1;
    const f = Math.max(-1, Math.min(1, u / lim));
    const fill = row.querySelector(".fill");
    fill.style.left = (f < 0 ? 50 + 50 * f : 50) + "%";
    fill.style.width = Math.abs(50 * f) + "%";
    row.querySelector(".val").textContent = fmt(u, 1);
    const failed = s.thruster_healthy && !s.thruster_healthy[i], sat = s.thruster_saturated && s.thruster_saturated[i];
    row.className = "thr" + (failed ? " failed" : sat ? " sat" : "");
  }
}

function render(s) {
  const mode = s.vehicle_mode || "NO DATA";
  const m = $("mode");
  m.textContent = mode;
  m.className = "mode " + mode.replace(/\(.*/, "");
  $("failsafes").textContent = s.failsafes_active ? "failsafes: " + s.failsafes_active : "";
  const l = $("link");
  l.textContent = "link " + s.link + (isFinite(s.link_age_s) ? " (" + fmt(s.link_age_s, 1) + " s)" : "");
  l.className = "link " + (s.link === "ok" ? "ok" : "lost");
  if (s.eta) {
    ["px", "py", "pz"].forEach((id, i) => { $(id).textContent = fmt(s.eta[i], 3); });
    ["pphi", "ptheta", "ppsi"].forEach((id, i) => { $(id).textContent = fmt(s.eta[3 + i], 3); });
    const t = s.state_sim_time_s;
    if (!trail.length || Math.hypot(trail[trail.length - 1][0] - s.eta[0], trail[trail.length - 1][1] - s.eta[1]) > 0.01) {
      trail.push([s.eta[0], s.eta[1]]);
      if (trail.length > 2000) trail.shift();
    }
    if (isFinite(s.position_error_m) && isFinite(t)) {
      if (errHistory.length && t < errHistory[errHistory.length - 1][0]) errHistory.length = 0;  // a new run
      errHistory.push([t, s.position_error_m]);
      while (errHistory.length && errHistory[0][0] < t - window_s) errHistory.shift();
    }
  }
  if (s.eta_d) {
    const r = refTrail[refTrail.length - 1];
    if (!r || Math.hypot(r[0] - s.eta_d[0], r[1] - s.eta_d[1]) > 0.005) {
      refTrail.push([s.eta_d[0], s.eta_d[1]]);
      if (refTrail.length > 2000) refTrail.shift();
    }
    ["sx", "sy", "sz", "sphi", "stheta", "spsi"].forEach((id, i) => { $(id).textContent = fmt(s.eta_d[i], 3); });
  }
  $("poserr").textContent = fmt(s.position_error_m, 3);
  $("atterr").textContent = fmt(s.attitude_error_rad, 3);
  $("simt").textContent = fmt(s.sim_time_s, 2);
  $("step").textContent = s.step === undefined ? "-" : s.step;
  $("law").textContent = s.law || "-";
  $("status").textContent = s.status || "-";
  $("solve").textContent = fmt(s.solve_ms, 2);
  $("fallbacks").textContent = s.fallbacks === undefined ? "-" : s.fallbacks;
  $("misses").textContent = s.deadline_misses === undefined ? "-" : s.deadline_misses;
  $("spseq").textContent = s.setpoint_sequence === undefined ? "-" : s.setpoint_sequence;
  $("spage").textContent = fmt(s.setpoint_age_s, 1);
  $("holding").textContent = s.holding_last_setpoint ? "HOLDING LAST SETPOINT" : "";
  $("refusal").textContent = s.refusals ? "refused " + s.refusals + "; last: " + s.last_refusal + " (" + s.last_refusal_field + "): " + s.last_refusal_reason : "";
  const ev = $("events");
  const events = (s.events || []).slice().reverse();
  const key = events.length ? events[0].t_s + events[0].detail + events.length : "";
  if (ev.dataset.key !== key) {
    ev.dataset.key = key;
    ev.innerHTML = "";
    for (const e of events) {
      const li = document.createElement("li");
      li.textContent = fmt(e.t_s, 2) + " s  " + e.kind + ": " + e.detail;
      ev.appendChild(li);
    }
  }
  drawTop(s);
  drawAttitude(s);
  drawDepth(s);
  drawErr();
  drawThrusters(s);
  document.body.dataset.step = s.state_step === undefined ? "" : String(s.state_step);
}

function connect() {
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws?token=" + encodeURIComponent(token));
  ws.onmessage = (ev) => {
    last = JSON.parse(ev.data);
    window.holdfastLast = last;  // for tests and the browser console
    render(last);
  };
  ws.onclose = () => {
    $("link").textContent = "station: disconnected (retrying)";
    $("link").className = "link lost";
    setTimeout(connect, 1000);
  };
}

api("info").then((r) => {
  if (r.status === 403) showResult("no or wrong token: open the address the station printed (with ?token=)", false);
  if (r.status === 200) info = r.body;
  connect();
});
