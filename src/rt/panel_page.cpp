// The browser panel's page (rt/panel.hpp): one HTML file with its script, for both sides (the
// hello's description.side: "plant" for `plant-server --panel`, else the controller's run), served by the panel
// with the session's token put in for {{TOKEN}}. The plots are dygraphs (Debian
// libjs-dygraphs), which the panel serves from the installed files: nothing comes from the
// internet. The page changes nothing by itself: every action is a POST the loop's control
// handler answers, and the page shows the answer (an accepted gain change shows the tick the
// loop applied it at, from the log's event; a refused one the reason).
#include <string_view>

namespace hydrosteer::rt {

std::string_view panel_page_html() noexcept {
  return R"PANEL(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>hydrosteer panel</title>
<link rel="stylesheet" href="/dygraph.min.css?token={{TOKEN}}">
<script src="/dygraph.min.js?token={{TOKEN}}"></script>
<style>
body { font-family: sans-serif; margin: 8px; background: #fafafa; color: #222; font-size: 13px; }
h1 { font-size: 17px; margin: 2px 0 6px 0; }
h2 { font-size: 14px; margin: 4px 0; }
#layout { display: grid; grid-template-columns: minmax(600px, 3fr) minmax(330px, 1fr); gap: 8px; }
.box { background: #fff; border: 1px solid #ccc; border-radius: 4px; padding: 6px; margin-bottom: 8px; }
.plot { width: 100%; height: 190px; }
.legend { font-size: 11px; min-height: 14px; }
table { border-collapse: collapse; font-size: 12px; }
td, th { padding: 1px 6px; text-align: right; }
td:first-child, th:first-child { text-align: left; }
#sv-state.running { color: #070; font-weight: bold; } #sv-state.safe, #sv-state.ramping { color: #b00; font-weight: bold; }
#events { max-height: 150px; overflow-y: auto; font-family: monospace; font-size: 11px; }
textarea { width: 100%; height: 120px; font-family: monospace; font-size: 11px; }
#gain-status.accepted { color: #070; } #gain-status.refused { color: #b00; }
button { margin: 2px 4px 2px 0; }
#run-state.ended { color: #b00; font-weight: bold; }
</style></head>
<body>
<h1>hydrosteer panel &mdash; <span id="run-title"></span> &mdash; <span id="run-state">connecting</span></h1>
<div id="layout"><div>
 <div class="box"><h2>Scope (last 10 s) &mdash; t = <span id="scope-t">0</span> s, <span id="samples">0</span> samples, <span id="updates">0</span> updates, <span id="draws">0</span> redraws
  <button id="pause">pause</button><button id="follow">follow (reset zoom)</button>
  <span style="font-size:11px">drag to zoom, double-click to reset</span></h2>
  <div id="plot-position" class="plot"></div><div id="legend-position" class="legend"></div>
  <div id="plot-voltage" class="plot"></div><div id="legend-voltage" class="legend"></div>
  <div id="plot-pressure" class="plot"></div><div id="legend-pressure" class="legend"></div>
 </div>
</div><div>
 <div class="box" id="plant-box" style="display:none"><h2>Plant (true state at the tick it stands at)</h2>
  <table id="plant"></table>
  <p style="font-size:11px">The plant side's panel has no actions: it shows the plant and the link.
  plant-server stops on SIGINT / SIGTERM or after --max-sessions sessions.</p></div>
 <div class="box" id="sv-box"><h2>Supervisor</h2>
  state <span id="sv-state">?</span> <span id="sv-reason"></span> <span id="sv-tick"></span><br>
  <button id="clear-fault">clear fault</button> <button id="stop">stop the run</button>
  <span id="action-status"></span>
  <div id="inject-box" style="display:none">inject <select id="fault-select"></select>
   <button id="fault-inject">inject now</button></div>
  <h2>Events (faults, gains, overruns) with their ticks</h2><div id="events"></div>
 </div>
 <div class="box" id="link-box" style="display:none"><h2>HIL link</h2><table id="link"></table></div>
 <div class="box" id="stats-box"><h2>Loop statistics</h2>
  <table><tr><td>ticks</td><td id="ticks">0</td><td>overruns</td><td id="overruns">0</td></tr>
  <tr><td>records lost</td><td id="records-lost">0</td><td>dropped samples</td><td id="dropped">0</td></tr></table>
  <table id="latency"><tr><th>&micro;s</th><th>p50</th><th>p99</th><th>p99.9</th><th>max</th></tr></table>
 </div>
 <div class="box" id="gains-box"><h2>Gains of the running controller (<span id="controller"></span>)</h2>
  running (as the loop accepted them):<pre id="gains-running" style="font-size:11px;max-height:90px;overflow:auto"></pre>
  <textarea id="gain-text" spellcheck="false"></textarea><br>
  <button id="gain-apply">apply (ctl set-gains)</button> <span id="gain-status"></span>
  <table id="gain-changes"><tr><th>#</th><th>outcome</th><th>tick</th></tr></table>
 </div>
</div></div>
<script>
"use strict";
const TOKEN = "{{TOKEN}}";
const WINDOW_S = 10, KEEP_S = 10;
const rows = [];          // [tick, t, r, y, e, u_cmd, u_written, u_applied, p1, p2, pL] (SI)
let description = {}, plantSide = false, paused = false, following = true, graphs = null, lastTick = -1, updates = 0, draws = 0, drawPending = false;
const pendingGains = {};  // sequence -> text sent, until the loop's event names its tick
const earlyOutcomes = {}; // sequence -> the loop's event, when it came before the POST's answer
const $ = (id) => document.getElementById(id);
const fmt = (x, d) => (x === null || x === undefined || Number.isNaN(x)) ? "-" : Number(x).toFixed(d);

function post(action, body) {
  return fetch("/api/" + action, { method: "POST", credentials: "same-origin",
    headers: { "Content-Type": "application/json", "X-Hydrosteer-Token": TOKEN },
    body: JSON.stringify(body || {}) }).then((r) => r.json());
}

function makeGraphs() {
  const common = { drawPoints: false, connectSeparatedPoints: false, animatedZooms: false,
    xlabel: "t [s]", labelsSeparateLines: false, legend: "always",
    zoomCallback: (lo, hi) => { following = false; } };
  const limit = description.max_control_voltage_V;
  if (plantSide) {  // rows [tick, t, x, v, u_applied, p1, p2, pL, F_load] (SI)
    graphs = {
      position: new Dygraph($("plot-position"), [[0, null, null]], Object.assign({}, common, {
        labels: ["t", "position [mm]", "velocity [mm/s]"], ylabel: "position [mm]",
        y2label: "velocity [mm/s]", labelsDiv: $("legend-position"),
        series: { "velocity [mm/s]": { axis: "y2" } }, colors: ["#06c", "#c60"] })),
      voltage: new Dygraph($("plot-voltage"), [[0, null, null]], Object.assign({}, common, {
        labels: ["t", "applied [V]", "load force [kN]"], ylabel: "applied valve voltage [V]",
        y2label: "load force [kN]", labelsDiv: $("legend-voltage"),
        series: { "load force [kN]": { axis: "y2" } }, colors: ["#00c", "#555"] })),
      pressure: new Dygraph($("plot-pressure"), [[0, null, null, null]], Object.assign({}, common, {
        labels: ["t", "p1 [MPa]", "p2 [MPa]", "load p1-p2 [MPa]"], ylabel: "pressure [MPa]",
        labelsDiv: $("legend-pressure"), colors: ["#a0a", "#0aa", "#333"] })),
    };
    return;
  }
  graphs = {
    position: new Dygraph($("plot-position"), [[0, null, null, null]], Object.assign({}, common, {
      labels: ["t", "reference [mm]", "position [mm]", "error [\u00b5m]"], ylabel: "position [mm]",
      y2label: "tracking error [\u00b5m]", labelsDiv: $("legend-position"),
      series: { "error [\u00b5m]": { axis: "y2" } }, colors: ["#888", "#06c", "#c60"] })),
    voltage: new Dygraph($("plot-voltage"), [[0, null, null, null]], Object.assign({}, common, {
      labels: ["t", "command [V]", "written [V]", "applied [V]"], ylabel: "valve voltage [V]",
      labelsDiv: $("legend-voltage"), colors: ["#c00", "#090", "#00c"],
      valueRange: limit ? [-1.15 * limit, 1.15 * limit] : null,
      underlayCallback: (ctx, area, g) => {
        if (!limit) return;
        ctx.strokeStyle = "#b00"; ctx.setLineDash([4, 3]);
        for (const v of [limit, -limit]) {
          const y = g.toDomYCoord(v); ctx.beginPath(); ctx.moveTo(area.x, y);
          ctx.lineTo(area.x + area.w, y); ctx.stroke();
        }
        ctx.setLineDash([]);
      } })),
    pressure: new Dygraph($("plot-pressure"), [[0, null, null, null]], Object.assign({}, common, {
      labels: ["t", "p1 [MPa]", "p2 [MPa]", "load p1-p2 [MPa]"], ylabel: "pressure [MPa]",
      labelsDiv: $("legend-pressure"), colors: ["#a0a", "#0aa", "#333"] })),
  };
}

// Messages only store data; the plots are redrawn once per animation frame at most, so a
// slow redraw never makes the page fall behind the stream.
function redraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); });
}

function draw() {
  if (!graphs || paused || rows.length === 0) return;
  $("draws").textContent = ++draws;
  const pos = [], volt = [], pres = [];
  for (const r of rows) {
    if (plantSide) {
      pos.push([r[1], r[2] * 1e3, r[3] * 1e3]); volt.push([r[1], r[4], r[8] * 1e-3]);
      pres.push([r[1], r[5] * 1e-6, r[6] * 1e-6, r[7] * 1e-6]);
      continue;
    }
    pos.push([r[1], r[2] * 1e3, r[3] * 1e3, r[4] * 1e6]);
    volt.push([r[1], r[5], r[6], r[7]]);
    pres.push([r[1], r[8] * 1e-6, r[9] * 1e-6, r[10] * 1e-6]);
  }
  const tEnd = rows[rows.length - 1][1];
  const opts = (file) => following ? { file: file, dateWindow: [Math.max(0, tEnd - WINDOW_S), tEnd] }
                                   : { file: file };
  graphs.position.updateOptions(opts(pos));
  graphs.voltage.updateOptions(opts(volt));
  graphs.pressure.updateOptions(opts(pres));
}

function addEvents(events) {
  const box = $("events");
  for (const e of events) {
    const line = document.createElement("div");
    line.className = "event " + e.kind;
    line.textContent = "tick " + e.tick + ": " + e.text;
    box.appendChild(line);
    if (e.kind === "gains_applied" || e.kind === "gains_refused") gainOutcome(e);
  }
  while (box.childNodes.length > 500) box.removeChild(box.firstChild);
  box.scrollTop = box.scrollHeight;
}

function gainRow(seq) {
  let row = $("gain-row-" + seq);
  if (!row) {
    row = document.createElement("tr"); row.id = "gain-row-" + seq;
    row.innerHTML = "<td></td><td class='outcome'></td><td class='tick'></td>";
    row.cells[0].textContent = "#" + seq;
    $("gain-changes").appendChild(row);
  }
  return row;
}

function gainOutcome(e) {
  if (pendingGains[e.code] === undefined) { earlyOutcomes[e.code] = e; }
  const row = gainRow(e.code);
  const applied = e.kind === "gains_applied";
  row.cells[1].textContent = applied ? "applied" : "refused by the running controller";
  row.cells[2].textContent = e.tick;
  if (applied && pendingGains[e.code] !== undefined) $("gains-running").textContent = pendingGains[e.code];
  const status = $("gain-status");
  status.className = applied ? "accepted" : "refused";
  status.textContent = applied ? ("gains #" + e.code + " applied at tick " + e.tick)
                               : ("gains #" + e.code + " refused by the running controller");
  delete pendingGains[e.code];
}

function showTable(table, entries) {
  table.innerHTML = "";
  for (const [k, v] of entries) {
    const row = table.insertRow(); row.insertCell().textContent = k.replace(/_/g, " ");
    row.insertCell().textContent = v === null ? "-" : (typeof v === "number" && !Number.isInteger(v) ? v.toPrecision(6) : v);
  }
}

function showStats(s) {
  if (plantSide) {
    showTable($("plant"), Object.entries(s.plant));
    showTable($("link"), [["session", s.session.state], ["peer", s.session.peer || "-"],
      ["sessions", s.session.sessions], ["tick", s.ticks + " of " + s.session.period_count]]
      .concat(Object.entries(s.link)));
    return;
  }
  $("ticks").textContent = s.ticks; $("overruns").textContent = s.overruns;
  $("records-lost").textContent = s.records_lost; $("dropped").textContent = s.dropped_samples;
  const sv = s.supervisor, state = $("sv-state");
  state.textContent = sv.state; state.className = sv.state;
  $("sv-reason").textContent = sv.reason ? "(" + sv.reason + ")" : "";
  $("sv-tick").textContent = sv.fault_tick >= 0 && sv.state !== "running" ? "since tick " + sv.fault_tick : "";
  const lat = $("latency");
  while (lat.rows.length > 1) lat.deleteRow(1);
  for (const [name, key] of [["wake-up latency", "wakeup_latency_us"], ["period jitter", "period_jitter_us"],
                             ["TET (whole tick)", "tet_us"], ["controller", "controller_tet_us"]]) {
    const p = s[key], row = lat.insertRow();
    row.insertCell().textContent = name;
    for (const v of [p.p50, p.p99, p.p999, p.max]) row.insertCell().textContent = fmt(v, 1);
  }
  if (description.backend === "hil") {
    const link = $("link"); link.innerHTML = "";
    for (const [k, v] of Object.entries(s.link)) {
      const row = link.insertRow(); row.insertCell().textContent = k.replace(/_/g, " ");
      row.insertCell().textContent = v === null ? "-" : (typeof v === "number" && !Number.isInteger(v) ? v.toFixed(1) : v);
    }
  }
}

function addSamples(samples) {
  for (const r of samples) { if (plantSide && r[0] < lastTick) { rows.length = 0; lastTick = -1; }  // a new plant session
    if (r[0] > lastTick) { rows.push(r); lastTick = r[0]; } }
  if (rows.length === 0) return;
  const tEnd = rows[rows.length - 1][1];
  let drop = 0;
  while (drop < rows.length && rows[drop][1] < tEnd - KEEP_S) ++drop;
  if (drop > 0) rows.splice(0, drop);
  $("scope-t").textContent = tEnd.toFixed(2);
  $("samples").textContent = rows.length;
}

function hello(m) {
  description = m.description || {};
  plantSide = description.side === "plant";
  if (plantSide) {
    document.title = "hydrosteer plant panel";
    $("run-title").textContent = "plant side, " + (description.scenario || "") + ", T_c = " + description.period_s +
      " s, listening on " + (description.listen || "");
    for (const id of ["sv-box", "stats-box", "gains-box"]) $(id).style.display = "none";
    $("plant-box").style.display = ""; $("link-box").style.display = "";
    makeGraphs();
    return;
  }
  $("run-title").textContent = (description.backend || "") + " backend, " + (description.controller || "") +
    ", T = " + description.period_s + " s" + (description.scenario ? ", " + description.scenario : "");
  $("controller").textContent = description.controller || "";
  $("gains-running").textContent = description.gains || "";
  if (!$("gain-text").value) $("gain-text").value = description.gains || "";
  $("link-box").style.display = description.backend === "hil" ? "" : "none";
  const faults = description.faults || [];
  if (faults.length > 0) {
    $("inject-box").style.display = "";
    for (const f of faults) {
      const o = document.createElement("option"); o.value = f.name;
      o.textContent = f.name + " (" + f.kind + ", " + f.duration_s + " s)"; $("fault-select").appendChild(o);
    }
  }
  makeGraphs();
}

function connect() {
  const ws = new WebSocket("ws://" + location.host + "/ws?token=" + TOKEN);
  ws.onopen = () => { $("run-state").textContent = "running"; };
  ws.onmessage = (ev) => {
    const m = JSON.parse(ev.data);
    if (m.type === "hello") hello(m);
    $("updates").textContent = ++updates;
    addSamples(m.samples || []); addEvents(m.events || []); showStats(m.stats);
    redraw();
  };
  ws.onclose = () => { $("run-state").textContent = "run ended (the loop stopped)"; $("run-state").className = "ended"; };
  setInterval(() => { if (ws.readyState === 1) ws.send(JSON.stringify({ type: "ping" })); }, 5000);
}

$("pause").onclick = () => { paused = !paused; $("pause").textContent = paused ? "resume" : "pause"; redraw(); };
$("follow").onclick = () => { following = true; paused = false; $("pause").textContent = "pause"; redraw(); };
$("clear-fault").onclick = () => post("clear-fault").then((r) => { $("action-status").textContent = r.message; });
$("stop").onclick = () => post("stop").then((r) => { $("action-status").textContent = r.message; });
$("fault-inject").onclick = () => post("trigger-fault", { fault: $("fault-select").value })
  .then((r) => { $("action-status").textContent = r.message; });
$("gain-apply").onclick = () => {
  const text = $("gain-text").value, status = $("gain-status");
  status.className = ""; status.textContent = "sending...";
  post("set-gains", { text: text }).then((r) => {
    if (r.ok) {
      pendingGains[r.sequence] = text;
      gainRow(r.sequence).cells[1].textContent = "validated, waiting for the loop";
      status.className = "accepted";
      status.textContent = "gains #" + r.sequence + " validated; waiting for the loop's tick";
      if (earlyOutcomes[r.sequence]) { gainOutcome(earlyOutcomes[r.sequence]); delete earlyOutcomes[r.sequence]; }
    } else {
      if (r.sequence !== undefined) {
        const row = gainRow(r.sequence); row.cells[1].textContent = "refused"; row.cells[2].textContent = "-";
      }
      status.className = "refused"; status.textContent = r.message;
    }
  }).catch((e) => { status.className = "refused"; status.textContent = "no answer: " + e; });
};
connect();
</script></body></html>
)PANEL";
}

}  // namespace hydrosteer::rt
