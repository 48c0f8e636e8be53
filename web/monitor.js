// midsize monitor: draws the match a midsize-server or midsize-replay play
// streams over /ws (docs/monitor.md). Plain script, no build step.
"use strict";

(function () {
  const canvas = document.getElementById("field");
  const ctx = canvas.getContext("2d");
  const body = document.body;
  const teamColours = { CYAN: "#22d3ee", MAGENTA: "#e879f9", UNSPECIFIED: "#cccccc" };
  const intentionWords = {
    APPROACH_BALL: "→ ball", SUPPORT: "support", DEFEND: "defend", GOALIE: "goalie",
    SET_PIECE: "set piece", IDLE: "idle", UNSPECIFIED: "?",
  };
  const layers = {};
  document.querySelectorAll("#layers input[data-layer]").forEach((box) => {
    layers[box.dataset.layer] = box.checked;
    box.addEventListener("change", () => { layers[box.dataset.layer] = box.checked; redraw(); });
  });

  // What the page knows: the hello, the latest frame (drawn or not), the drawn count.
  const state = { hello: null, latest: null, drawnSeq: 0, frames: 0, drawPending: false,
                  nextId: 1, token: "", drag: null, events: [], latencies_ms: [] };
  window.midsizeMonitor = state;  // for tests and tools: what the page shows

  const fragment = new URLSearchParams(location.hash.replace(/^#/, ""));
  if (fragment.get("token")) {
    state.token = fragment.get("token");
    history.replaceState(null, "", location.pathname + location.search);  // keep it off screen
  }
  document.getElementById("token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    state.token = document.getElementById("token").value.trim();
    showReply(state.token ? "token set: controls enabled" : "no token: view only", true);
  });

  // --- the connection ---------------------------------------------------------
  const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
  ws.onopen = () => setConnection("open", "connected");
  ws.onclose = (ev) => setConnection("closed", "closed" + (ev.code ? " (" + ev.code + (ev.reason ? ": " + ev.reason : "") + ")" : ""));
  ws.onerror = () => setConnection("error", "connection error");
  ws.onmessage = (ev) => {
    let msg;
    try { msg = JSON.parse(ev.data); } catch (e) { console.warn("monitor: not JSON from the server"); return; }
    if (msg.type === "hello") onHello(msg);
    else if (msg.type === "frame") {
      state.latest = msg;
      // the stream's latency: the server's clock at the frame's making to this page's now
      state.latencies_ms.push(Date.now() - msg.unix_ms);
      if (state.latencies_ms.length > 1000) state.latencies_ms.shift();
      scheduleDraw();
    }
    else if (msg.type === "event") onEvent(msg);
    else if (msg.type === "reply") showReply(msg.message, msg.ok);
  };
  function setConnection(status, words) {
    body.dataset.connection = status;
    document.getElementById("connection").textContent = words;
  }
  function send(obj) { if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj)); }
  function control(request) { send({ id: state.nextId++, token: state.token, control: request }); }
  function showReply(text, ok) {
    const el = document.getElementById("reply");
    el.textContent = text;
    el.className = ok ? "ok" : "refused";
    body.dataset.reply = (ok ? "ok: " : "refused: ") + text;
  }

  // --- the hello: field, teams, what may be controlled --------------------------------
  function onHello(h) {
    state.hello = h;
    document.getElementById("match-name").textContent = h.match.name + " (" + h.source + ")";
    const legend = document.getElementById("legend");
    legend.innerHTML = "<h2>Teams</h2>";
    h.match.teams.forEach((t, k) => {
      const row = document.createElement("div");
      row.className = "team";
      const sw = document.createElement("span");
      sw.className = "swatch";
      sw.style.background = teamColours[t.color] || "#ccc";
      row.appendChild(sw);
      const players = h.match.robots.filter((r) => r.team === k);
      const types = [...new Set(players.map((r) => r.type))].join(", ");
      row.appendChild(document.createTextNode(t.name + " — " + players.length + " robots (" + types + ")"));
      legend.appendChild(row);
    });
    document.querySelectorAll("[data-needs]").forEach((el) => { el.disabled = !h.controls[el.dataset.needs]; });
    const seekRow = document.getElementById("seek-row");
    seekRow.hidden = !h.controls.seek;
    if (h.span) {
      const tl = document.getElementById("timeline");
      tl.min = h.span[0]; tl.max = h.span[1];
      const marks = document.getElementById("event-marks");
      marks.innerHTML = "";
      h.events.filter((e) => e.kind === "REFEREE").forEach((e) => {
        const o = document.createElement("option");
        o.value = e.t; o.label = e.command;
        marks.appendChild(o);
      });
    }
    document.getElementById("hint").textContent = h.controls.place
      ? "Without the token the page only watches. With it: pause, step, resume, speed; drag the ball to place it."
      : "Without the token the page only watches. With it: pause, step, resume, speed, seek on the timeline.";
    state.events = [];
    state.listed = -1;
    document.getElementById("event-list").innerHTML = "";
    // live: the events so far; a replay lists its events up to the frame shown (redraw)
    if (h.source !== "replay") h.events.slice(-50).forEach(onEvent);
    setConnection("open", h.source);
    layout();
    redraw();
  }

  function onEvent(e) {
    if (state.hello && state.hello.source === "replay") return;  // listed from the hello's timeline
    listEvent(e);
  }

  /// A replay's list: the recorded events up to the frame shown.
  function listReplayEvents(t) {
    const upTo = state.hello.events.filter((e) => e.t <= t + 1e-9);
    if (upTo.length === state.listed) return;
    state.listed = upTo.length;
    state.events = [];
    document.getElementById("event-list").innerHTML = "";
    upTo.slice(-50).forEach(listEvent);
  }

  function listEvent(e) {
    state.events.push(e);
    const li = document.createElement("li");
    li.textContent = e.t.toFixed(1) + " s " + (e.command && e.command !== "NONE" ? e.command + (e.team != null ? " " + teamName(e.team) : "") + ": " : e.kind + ": ") + e.text;
    const list = document.getElementById("event-list");
    list.insertBefore(li, list.firstChild);
    while (list.children.length > 50) list.removeChild(list.lastChild);
  }

  function teamName(k) { return state.hello ? state.hello.match.teams[k].name : "team " + k; }

  // --- controls -------------------------------------------------------------------------
  document.getElementById("pause").onclick = () => control({ pause: true });
  document.getElementById("resume").onclick = () => control({ resume: true });
  document.getElementById("step").onclick = () => control({ step: Math.max(1, parseInt(document.getElementById("step-cycles").value, 10) || 1) });
  document.getElementById("set-speed").onclick = () => control({ speed: parseFloat(document.getElementById("speed").value) || 1 });
  const timeline = document.getElementById("timeline");
  timeline.addEventListener("change", () => control({ seek: parseFloat(timeline.value) }));

  // --- the view: field metres to canvas pixels ---------------------------------------------
  const view = { scale: 1, cx: 0, cy: 0 };
  function layout() {
    const f = state.hello.match.field;
    const w = f.length_m + 2 * f.boundary_m, h = f.width_m + 2 * f.boundary_m;
    view.scale = Math.min(canvas.width / w, canvas.height / h);
    view.cx = canvas.width / 2; view.cy = canvas.height / 2;
  }
  const px = (x) => view.cx + x * view.scale;
  const py = (y) => view.cy - y * view.scale;
  // for tests and tools: where a field point (m) is drawn, and what colour it is there
  state.pixelAt = (x, y) => Array.from(ctx.getImageData(Math.round(px(x)), Math.round(py(y)), 1, 1).data.slice(0, 3));
  state.clientPoint = (x, y) => {
    const r = canvas.getBoundingClientRect();
    return [r.left + px(x) * r.width / canvas.width, r.top + py(y) * r.height / canvas.height];
  };
  function toField(ev) {
    const r = canvas.getBoundingClientRect();
    const x = (ev.clientX - r.left) * canvas.width / r.width, y = (ev.clientY - r.top) * canvas.height / r.height;
    return [(x - view.cx) / view.scale, (view.cy - y) / view.scale];
  }

  // --- placing the ball by dragging it ---------------------------------------------------------
  canvas.addEventListener("mousedown", (ev) => {
    if (!state.latest || !state.hello || !state.hello.controls.place) return;
    const [x, y] = toField(ev), b = state.latest.data.ball;
    if (Math.hypot(x - b[0], y - b[1]) < 0.4) { state.drag = [x, y]; canvas.classList.add("dragging"); }
  });
  canvas.addEventListener("mousemove", (ev) => { if (state.drag) { state.drag = toField(ev); redraw(); } });
  window.addEventListener("mouseup", (ev) => {
    if (!state.drag) return;
    const [x, y] = toField(ev);
    state.drag = null;
    canvas.classList.remove("dragging");
    control({ place_ball: { x: Math.round(x * 1000) / 1000, y: Math.round(y * 1000) / 1000 } });
    redraw();
  });

  // --- drawing, once per animation frame, the latest frame only ----------------------------------
  function scheduleDraw() {
    if (state.drawPending) return;
    state.drawPending = true;
    requestAnimationFrame(() => {
      state.drawPending = false;
      if (!state.latest || !state.hello) return;
      redraw();
      const f = state.latest;
      state.drawnSeq = f.seq;
      state.frames += 1;
      body.dataset.simTime = String(f.data.t);
      body.dataset.frames = String(state.frames);
      body.dataset.cycle = String(f.data.cycle);
      body.dataset.state = f.data.referee.state;
      send({ ack: f.seq });  // drawn: the next frame may come
    });
  }

  function redraw() {
    if (!state.hello) return;
    drawField(state.hello.match.field);
    if (!state.latest) return;
    const d = state.latest.data;
    if (layers.referee) drawSetPiece(d);
    if (layers.truth) drawTruth(d);
    if (layers.detections && d.detections) drawDetections(d.detections);
    if (layers.beliefs) drawBeliefs(d);
    if (layers.intentions) drawIntentions(d);
    if (state.drag) ring(state.drag[0], state.drag[1], state.hello.match.ball_radius_m * 2, "#ffb000", [4, 3]);
    updateHeader(d);
    updateRobots(d);
    if (state.hello.span && document.activeElement !== timeline) timeline.value = d.t;
    if (state.hello.source === "replay") listReplayEvents(d.t);
  }

  function line(x0, y0, x1, y1, colour, width, dash) {
    ctx.beginPath();
    ctx.strokeStyle = colour; ctx.lineWidth = width || 1; ctx.setLineDash(dash || []);
    ctx.moveTo(px(x0), py(y0)); ctx.lineTo(px(x1), py(y1)); ctx.stroke();
    ctx.setLineDash([]);
  }
  function ring(x, y, r, colour, dash, width) {
    ctx.beginPath();
    ctx.strokeStyle = colour; ctx.lineWidth = width || 1.5; ctx.setLineDash(dash || []);
    ctx.arc(px(x), py(y), Math.max(r * view.scale, 2), 0, 2 * Math.PI); ctx.stroke();
    ctx.setLineDash([]);
  }
  function rect(x0, y0, x1, y1) { ctx.strokeRect(px(Math.min(x0, x1)), py(Math.max(y0, y1)), Math.abs(x1 - x0) * view.scale, Math.abs(y1 - y0) * view.scale); }

  function drawField(f) {
    ctx.fillStyle = "#2f6b35";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    const L = f.length_m / 2, W = f.width_m / 2;
    ctx.strokeStyle = "#f4f4f4"; ctx.lineWidth = Math.min(Math.max(1, f.line_width_m * view.scale), 2.5);
    rect(-L, -W, L, W);
    line(0, -W, 0, W, "#f4f4f4", ctx.lineWidth);
    ring(0, 0, f.centre_circle_radius_m, "#f4f4f4", null, ctx.lineWidth);
    ctx.strokeStyle = "#f4f4f4";
    for (const s of [-1, 1]) {
      rect(s * L, -f.penalty_area_width_m / 2, s * (L - f.penalty_area_depth_m), f.penalty_area_width_m / 2);
      rect(s * L, -f.goal_area_width_m / 2, s * (L - f.goal_area_depth_m), f.goal_area_width_m / 2);
      ctx.fillStyle = "#f4f4f4";
      ctx.beginPath(); ctx.arc(px(s * (L - f.penalty_mark_distance_m)), py(0), 2, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "rgba(255,255,255,0.25)";
      ctx.fillRect(px(s > 0 ? L : -L - f.goal_depth_m), py(f.goal_width_m / 2), f.goal_depth_m * view.scale, f.goal_width_m * view.scale);
    }
  }

  function teamColour(team) { return teamColours[state.hello.match.teams[team].color] || "#ccc"; }
  function robotType(team, number) {
    const r = state.hello.match.robots.find((q) => q.team === team && q.number === number);
    return r ? state.hello.match.types[r.type] : { length_m: 0.5, width_m: 0.5 };
  }

  function footprint(x, y, th, type, fill, stroke, dash) {
    ctx.save();
    ctx.translate(px(x), py(y));
    ctx.rotate(-th);
    const l = type.length_m * view.scale, w = type.width_m * view.scale;
    ctx.setLineDash(dash || []);
    if (fill) { ctx.fillStyle = fill; ctx.fillRect(-l / 2, -w / 2, l, w); }
    ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.strokeRect(-l / 2, -w / 2, l, w);
    ctx.beginPath(); ctx.moveTo(0, 0); ctx.lineTo(l / 2 + 4, 0); ctx.stroke();  // heading
    ctx.restore();
  }

  function drawTruth(d) {
    for (const [team, number, x, y, th, active] of d.robots) {
      footprint(x, y, th, robotType(team, number), active ? teamColour(team) : "#777", "#101010");
      if (layers.labels) {
        ctx.fillStyle = "#101010"; ctx.font = "bold 12px system-ui"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
        ctx.fillText(String(number), px(x), py(y));
      }
    }
    const [bx, by] = d.ball;
    ctx.beginPath(); ctx.fillStyle = "#ff8c00";
    ctx.arc(px(bx), py(by), Math.max(state.hello.match.ball_radius_m * view.scale, 4), 0, 2 * Math.PI); ctx.fill();
  }

  /// The 2σ ellipse of a covariance (m²) at (x, y).
  function ellipse(x, y, xx, xy, yy, colour, dash) {
    const tr = xx + yy, det = xx * yy - xy * xy;
    const disc = Math.sqrt(Math.max(tr * tr / 4 - det, 0));
    const l1 = Math.max(tr / 2 + disc, 0), l2 = Math.max(tr / 2 - disc, 0);
    const angle = Math.abs(xy) < 1e-12 ? (xx >= yy ? 0 : Math.PI / 2) : Math.atan2(l1 - xx, xy);
    ctx.beginPath();
    ctx.strokeStyle = colour; ctx.lineWidth = 1.2; ctx.setLineDash(dash || []);
    ctx.ellipse(px(x), py(y), Math.max(2 * Math.sqrt(l1) * view.scale, 2), Math.max(2 * Math.sqrt(l2) * view.scale, 2), -angle, 0, 2 * Math.PI);
    ctx.stroke(); ctx.setLineDash([]);
  }

  function drawBeliefs(d) {
    for (const b of d.beliefs) {
      const colour = teamColour(b.team);
      const truth = d.robots.find((r) => r[0] === b.team && r[1] === b.number);
      footprint(b.pose[0], b.pose[1], b.pose[2], robotType(b.team, b.number), null, colour, [4, 3]);
      ellipse(b.pose[0], b.pose[1], b.cov[0], b.cov[1], b.cov[2], colour);
      if (truth) line(truth[2], truth[3], b.pose[0], b.pose[1], colour, 1, [2, 2]);
      if (b.ball) {
        ring(b.ball[0], b.ball[1], state.hello.match.ball_radius_m, colour, [3, 2]);
        ellipse(b.ball[0], b.ball[1], b.ball[2], b.ball[3], b.ball[4], colour, [3, 2]);
      }
    }
  }

  function drawIntentions(d) {
    ctx.font = "11px system-ui"; ctx.textAlign = "left"; ctx.textBaseline = "top";
    for (const b of d.beliefs) {
      const truth = d.robots.find((r) => r[0] === b.team && r[1] === b.number);
      if (!truth) continue;
      const colour = teamColour(b.team);
      if (b.intention === "APPROACH_BALL") line(truth[2], truth[3], d.ball[0], d.ball[1], colour, 2, [6, 4]);
      const words = (intentionWords[b.intention] || b.intention) + (b.interceptor ? " · names " + b.interceptor : "");
      const tx = px(truth[2]) + 14, ty = py(truth[3]) + 8;
      const w = ctx.measureText(words).width;
      const x = Math.min(Math.max(tx, 2), canvas.width - w - 4), y = Math.min(Math.max(ty, 2), canvas.height - 16);
      ctx.fillStyle = "rgba(0,0,0,0.55)"; ctx.fillRect(x - 2, y - 1, w + 4, 14);
      ctx.fillStyle = colour; ctx.fillText(words, x, y);
    }
  }

  function drawDetections(det) {
    ctx.strokeStyle = "#fff200"; ctx.lineWidth = 1.5;
    const cross = (x, y) => {
      ctx.beginPath(); ctx.moveTo(px(x) - 5, py(y) - 5); ctx.lineTo(px(x) + 5, py(y) + 5);
      ctx.moveTo(px(x) - 5, py(y) + 5); ctx.lineTo(px(x) + 5, py(y) - 5); ctx.stroke();
    };
    for (const r of det.robots) cross(r[2], r[3]);
    for (const b of det.balls) cross(b[0], b[1]);
  }

  function drawSetPiece(d) {
    const r = d.referee;
    if (!r.spot || (r.play !== "PREPARING" && r.play !== "READY" && r.play !== "STOPPED")) return;
    const radius = r.command === "DROP_BALL" ? state.hello.keep_away_m.dropped_ball : state.hello.keep_away_m.set_piece;
    ring(r.spot[0], r.spot[1], radius, "#ffffff", [8, 6], 1.5);
    ctx.beginPath(); ctx.strokeStyle = "#ffffff"; ctx.lineWidth = 2;
    ctx.moveTo(px(r.spot[0]) - 6, py(r.spot[1])); ctx.lineTo(px(r.spot[0]) + 6, py(r.spot[1]));
    ctx.moveTo(px(r.spot[0]), py(r.spot[1]) - 6); ctx.lineTo(px(r.spot[0]), py(r.spot[1]) + 6); ctx.stroke();
  }

  function updateHeader(d) {
    const r = d.referee, teams = state.hello.match.teams;
    document.getElementById("score").textContent = teams[0].name + " " + r.score[0] + " : " + r.score[1] + " " + teams[1].name;
    document.getElementById("clock").textContent = d.t.toFixed(1) + " s · " + r.phase.replace("_", " ").toLowerCase() + " · " + r.state.toLowerCase();
    let words = r.command === "NONE" ? "—" : r.command + (r.team != null ? " " + teams[r.team].name : "");
    const last = [...state.events].reverse().find((e) => e.kind === "REFEREE" && e.command === r.command);
    if (last && r.command !== "NONE") words += " (" + last.text + ")";
    document.getElementById("referee").textContent = words;
  }

  function updateRobots(d) {
    const section = document.getElementById("robots");
    const table = document.createElement("table");
    const head = table.insertRow();
    for (const h of ["robot", "intends", "names", "pose error", "knows ball"]) {
      const th = document.createElement("th"); th.textContent = h; head.appendChild(th);
    }
    for (const b of d.beliefs) {
      const truth = d.robots.find((r) => r[0] === b.team && r[1] === b.number);
      const err = truth ? Math.hypot(truth[2] - b.pose[0], truth[3] - b.pose[1]) : NaN;
      const row = table.insertRow();
      const who = row.insertCell();
      const sw = document.createElement("span");
      sw.className = "swatch"; sw.style.background = teamColour(b.team);  // CSSOM: allowed by the page's CSP
      who.appendChild(sw); who.appendChild(document.createTextNode(" " + b.number));
      for (const text of [intentionWords[b.intention] || b.intention, b.interceptor || "–",
                          isNaN(err) ? "–" : (100 * err).toFixed(0) + " cm", b.ball ? "yes" : "no"]) {
        row.insertCell().textContent = String(text);
      }
    }
    const title = document.createElement("h2"); title.textContent = "Beliefs";
    section.replaceChildren(title, table);
  }
})();
