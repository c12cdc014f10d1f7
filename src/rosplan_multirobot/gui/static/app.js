// Scenario tool page: edit a scenario on the world map, generate and launch it, watch it run.
// The scenario object built here has the shape of scenarios/*.yaml; the server validates it.
"use strict";

const COLOURS = ["#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#42d4f4", "#f032e6",
                 "#9a6324", "#469990", "#800000"];
const S = {
  world: null, worldPath: "", robots: [], extras: {}, goalEnds: {}, doorInit: {}, doorGoal: {},
  visit: new Set(), cell: 40, live: null, polling: null, generated: null, shownFile: "problem",
};
const $ = (id) => document.getElementById(id);

async function api(method, path, body) {
  const r = await fetch(path, {method, headers: {"Content-Type": "application/json"},
                               body: body === undefined ? undefined : JSON.stringify(body)});
  return r.json();
}

function status(text, kind) {
  const el = $("status");
  el.textContent = text;
  el.className = kind || "idle";
}

// ---- the world --------------------------------------------------------------------------------
function allWaypoints() {
  const wps = Object.assign({}, S.world.waypoints, S.extras);
  return Object.keys(wps).sort(naturalCompare).map((n) => [n, wps[n]]);
}
function naturalCompare(a, b) { return a.localeCompare(b, undefined, {numeric: true}); }
function waypointAt(x, y) {
  const hit = allWaypoints().find(([, c]) => c[0] === x && c[1] === y);
  return hit ? hit[0] : null;
}
function isWall(x, y) { return S.walls.has(x + "," + y); }
function doorAt(x, y) {
  for (const [name, d] of Object.entries(S.world.doors))
    if (d.cells.some((c) => c[0] === x && c[1] === y)) return name;
  return null;
}
function robotCell(r) { return r.start ? (S.world.waypoints[r.start] || S.extras[r.start]) : r.cell; }
function robotAt(x, y) { return S.robots.find((r) => { const c = robotCell(r); return c[0] === x && c[1] === y; }); }

async function loadWorld(path) {
  S.world = await api("GET", "/api/world?path=" + encodeURIComponent(path));
  if (S.world.ok === false) { status(S.world.error, "error"); return; }
  S.worldPath = path;
  S.walls = new Set(S.world.walls.map((c) => c[0] + "," + c[1]));
  S.robots = []; S.extras = {}; S.goalEnds = {}; S.doorGoal = {}; S.visit = new Set();
  S.doorInit = {};
  for (const [n, d] of Object.entries(S.world.doors)) S.doorInit[n] = d.initially;
  S.cell = Math.floor(Math.min(640 / S.world.width, 440 / S.world.height));
  const map = $("map");
  map.width = S.world.width * S.cell;
  map.height = S.world.height * S.cell;
  refresh();
}

// cell (x, y), y up, -> canvas pixel of its centre
function cellCentre(x, y) { return [(x + 0.5) * S.cell, (S.world.height - 1 - y + 0.5) * S.cell]; }
function metresToPixel(mx, my) {
  const w = S.world;
  return [(mx - w.origin[0]) / w.resolution * S.cell,
          (w.height - (my - w.origin[1]) / w.resolution) * S.cell];
}
function eventCell(ev) {
  const rect = $("map").getBoundingClientRect();
  const px = ev.clientX - rect.left, py = ev.clientY - rect.top;
  return [Math.floor(px / S.cell), S.world.height - 1 - Math.floor(py / S.cell)];
}

// ---- drawing ----------------------------------------------------------------------------------
function drawMap() {
  const ctx = $("map").getContext("2d"), cs = S.cell, w = S.world;
  ctx.clearRect(0, 0, w.width * cs, w.height * cs);
  for (let y = 0; y < w.height; y++) for (let x = 0; x < w.width; x++) {
    const [cx, cy] = cellCentre(x, y);
    const door = doorAt(x, y);
    ctx.fillStyle = isWall(x, y) ? "#38424c" : door ? (S.doorInit[door] === "open" ? "#b8e0b8" : "#c0392b") : "#fff";
    ctx.fillRect(cx - cs / 2, cy - cs / 2, cs, cs);
    ctx.strokeStyle = "#e3e3e3";
    ctx.strokeRect(cx - cs / 2, cy - cs / 2, cs, cs);
    if (door) { ctx.fillStyle = "#fff"; ctx.font = "bold 12px sans-serif"; ctx.fillText(door, cx - 4, cy + 4); }
  }
  for (const [name, c] of allWaypoints()) {
    const [cx, cy] = cellCentre(c[0], c[1]);
    ctx.fillStyle = S.extras[name] ? "#f39c12" : "#2e86de";
    if (S.visit.has(name)) { ctx.strokeStyle = "#27ae60"; ctx.lineWidth = 3; ctx.strokeRect(cx - cs / 2 + 2, cy - cs / 2 + 2, cs - 4, cs - 4); ctx.lineWidth = 1; }
    ctx.beginPath(); ctx.arc(cx, cy, cs * 0.12, 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = "#555"; ctx.font = "10px sans-serif";
    ctx.fillText(name, cx - cs / 2 + 2, cy - cs / 2 + 10);
  }
  const live = S.live && S.live.live;
  S.robots.forEach((r, i) => {
    const colour = COLOURS[i % COLOURS.length];
    const end = S.goalEnds[r.name];
    if (end) {  // goal marker: a ring in the robot's colour
      const c = S.world.waypoints[end] || S.extras[end];
      const [gx, gy] = cellCentre(c[0], c[1]);
      ctx.strokeStyle = colour; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.arc(gx, gy, cs * 0.38, 0, 2 * Math.PI); ctx.stroke(); ctx.lineWidth = 1;
    }
    if (live && live.paths[r.name]) {  // planned path, cell by cell
      ctx.strokeStyle = colour; ctx.globalAlpha = 0.55; ctx.lineWidth = 4; ctx.beginPath();
      live.paths[r.name].forEach((c, k) => { const [px, py] = cellCentre(c[0], c[1]); k ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
      ctx.stroke(); ctx.globalAlpha = 1; ctx.lineWidth = 1;
    }
    let pos = cellCentre(...robotCell(r));
    if (live && live.poses[r.name]) pos = metresToPixel(...live.poses[r.name]);
    ctx.fillStyle = colour;
    ctx.beginPath(); ctx.arc(pos[0], pos[1], cs * 0.3, 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = "#fff"; ctx.font = "bold 11px sans-serif";
    ctx.fillText(r.name.replace("robot", "r"), pos[0] - 7, pos[1] + 4);
  });
}

function drawTimeline() {
  const canvas = $("timeline"), ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const live = S.live && S.live.live;
  ctx.fillStyle = "#888"; ctx.font = "11px sans-serif";
  if (!live || !live.actions.length) { ctx.fillText("No plan yet: Launch, then actions appear here as they are dispatched.", 10, 20); return; }
  const robots = S.robots.map((r) => r.name);
  const times = live.actions.filter((a) => a.dispatched !== null).map((a) => a.dispatched);
  const t0 = times.length ? Math.min(...times) : live.time;
  const span = Math.max(1, live.time - t0, ...live.actions.map((a) => (a.ended || 0) - t0));
  const left = 60, width = canvas.width - left - 10, rowH = Math.min(40, (canvas.height - 20) / robots.length);
  robots.forEach((name, i) => { ctx.fillStyle = "#333"; ctx.fillText(name, 4, 16 + i * rowH + rowH / 2); });
  // A robot may run several actions at once (open_door while driving): give each a lane.
  const laneEnds = {}, placed = [];
  for (const a of live.actions) {
    if (a.dispatched === null) continue;
    const end = a.ended !== null ? a.ended : live.time;
    const lanes = laneEnds[a.robot] = laneEnds[a.robot] || [];
    let lane = lanes.findIndex((t) => t <= a.dispatched);
    if (lane < 0) { lane = lanes.length; lanes.push(end); } else lanes[lane] = end;
    placed.push([a, end, lane]);
  }
  for (const [a, end, lane] of placed) {
    const row = Math.max(0, robots.indexOf(a.robot)), nLanes = laneEnds[a.robot].length;
    const h = (rowH - 4) / nLanes, top = 6 + row * rowH + lane * h;
    const x = left + (a.dispatched - t0) / span * width, w = Math.max(3, (end - a.dispatched) / span * width);
    ctx.fillStyle = {done: "#27ae60", failed: "#c0392b", running: "#f39c12", dispatched: "#f1c40f"}[a.state] || "#999";
    ctx.fillRect(x, top, w - 1, h - 1);
    ctx.fillStyle = "#000"; ctx.font = (nLanes > 1 ? 9 : 11) + "px sans-serif";
    ctx.fillText(a.name.replace("_waypoint", "").replace("_door", ""), x + 2, top + h / 2 + 3);
  }
  ctx.font = "11px sans-serif";
  ctx.fillStyle = "#666";
  ctx.fillText("0 s", left, canvas.height - 4);
  ctx.fillText(span.toFixed(1) + " s", canvas.width - 40, canvas.height - 4);
}

// ---- side panel -------------------------------------------------------------------------------
function option(value, text, selected) {
  const o = document.createElement("option");
  o.value = value; o.textContent = text; o.selected = selected; return o;
}

function renderPanel() {
  const wps = allWaypoints().map(([n]) => n);
  const tbody = $("robots").querySelector("tbody");
  tbody.innerHTML = "";
  S.robots.forEach((r, i) => {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td style="color:${COLOURS[i % COLOURS.length]}"><b>${r.name}</b></td><td>${r.start || "cell " + r.cell.join(",")}</td>`;
    const sel = document.createElement("select");
    sel.id = "end-" + r.name;
    sel.appendChild(option("", "—", !S.goalEnds[r.name]));
    wps.forEach((w) => sel.appendChild(option(w, w, S.goalEnds[r.name] === w)));
    sel.onchange = () => { if (sel.value) S.goalEnds[r.name] = sel.value; else delete S.goalEnds[r.name]; refresh(); };
    const td = document.createElement("td"); td.appendChild(sel); tr.appendChild(td);
    const del = document.createElement("button"); del.textContent = "×"; del.id = "remove-" + r.name;
    del.onclick = () => { removeRobot(r.name); };
    const td2 = document.createElement("td"); td2.appendChild(del); tr.appendChild(td2);
    tbody.appendChild(tr);
  });
  const dbody = $("doors").querySelector("tbody");
  dbody.innerHTML = "";
  for (const name of Object.keys(S.world.doors)) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${name}</td>`;
    const init = document.createElement("select"); init.id = "init-" + name;
    ["closed", "open"].forEach((v) => init.appendChild(option(v, v, S.doorInit[name] === v)));
    init.onchange = () => { S.doorInit[name] = init.value; refresh(); };
    const goal = document.createElement("select"); goal.id = "goal-" + name;
    [["", "—"], ["closed", "closed"], ["open", "open"]].forEach(([v, t]) => goal.appendChild(option(v, t, (S.doorGoal[name] || "") === v)));
    goal.onchange = () => { if (goal.value) S.doorGoal[name] = goal.value; else delete S.doorGoal[name]; };
    for (const el of [init, goal]) { const td = document.createElement("td"); td.appendChild(el); tr.appendChild(td); }
    dbody.appendChild(tr);
  }
  if (!Object.keys(S.world.doors).length) dbody.innerHTML = "<tr><td>this world has no doors</td></tr>";
  const visit = $("visit");
  visit.innerHTML = "";
  wps.forEach((w) => {
    const label = document.createElement("label"), box = document.createElement("input");
    box.type = "checkbox"; box.id = "visit-" + w; box.checked = S.visit.has(w);
    box.onchange = () => { box.checked ? S.visit.add(w) : S.visit.delete(w); drawMap(); };
    label.appendChild(box); label.appendChild(document.createTextNode(w)); visit.appendChild(label);
  });
  const extras = Object.entries(S.extras);
  $("extras").textContent = extras.length ? extras.map(([n, c]) => `${n} [${c}]`).join(", ") : "none";
}

function refresh() { drawMap(); renderPanel(); drawTimeline(); }

function removeRobot(name) {
  S.robots = S.robots.filter((r) => r.name !== name);
  delete S.goalEnds[name];
  refresh();
}

function nextName(prefix, taken) {
  for (let i = 1; ; i++) if (!taken.has(prefix + i)) return prefix + i;
}
function newWaypointName(x, y) {
  const names = allWaypoints().map(([n]) => n);
  if (names.every((n) => /^wp\d+$/.test(n))) {
    const max = Math.max(-1, ...names.map((n) => parseInt(n.slice(2), 10)));
    return "wp" + (max + 1);
  }
  return `wp${x}_${y}`;
}

function onMapClick(ev) {
  const [x, y] = eventCell(ev);
  const mode = document.querySelector("input[name=mode]:checked").value;
  if (mode === "erase") {
    const r = robotAt(x, y);
    if (r) { removeRobot(r.name); status("removed " + r.name); return; }
    const wp = waypointAt(x, y);
    if (wp && S.extras[wp]) {
      delete S.extras[wp]; S.visit.delete(wp);
      for (const k of Object.keys(S.goalEnds)) if (S.goalEnds[k] === wp) delete S.goalEnds[k];
      S.robots = S.robots.filter((r2) => r2.start !== wp);
      refresh(); status("removed waypoint " + wp); return;
    }
    status("nothing to remove at cell " + x + "," + y, "error"); return;
  }
  if (isWall(x, y)) { status(`cell ${x},${y} is a wall`, "error"); return; }
  const door = doorAt(x, y);
  if (door) { status(`cell ${x},${y} is door ${door}`, "error"); return; }
  if (mode === "robot") {
    const other = robotAt(x, y);
    if (other) { status(`cell ${x},${y}: ${other.name} already starts here`, "error"); return; }
    const name = nextName("robot", new Set(S.robots.map((r) => r.name)));
    const wp = waypointAt(x, y);
    S.robots.push(wp ? {name, start: wp} : {name, cell: [x, y]});
    status(`${name} starts at ${wp || "cell " + x + "," + y}`, "ok");
  } else {
    if (waypointAt(x, y)) { status(`cell ${x},${y} already holds ${waypointAt(x, y)}`, "error"); return; }
    const name = newWaypointName(x, y);
    S.extras[name] = [x, y];
    status(`added waypoint ${name} at cell ${x},${y}`, "ok");
  }
  refresh();
}

function onMapMove(ev) {
  if (!S.world) return;
  const [x, y] = eventCell(ev);
  const wp = waypointAt(x, y);
  $("hover").textContent = `cell ${x},${y}` + (wp ? " " + wp : "");
}

// ---- scenario <-> server ----------------------------------------------------------------------
function scenario() {
  const robots = {};
  for (const r of S.robots) robots[r.name] = r.start ? {start: r.start} : {cell: r.cell};
  const data = {name: $("name").value.trim(), world: S.worldPath, robots, goals: {}};
  if (Object.keys(S.extras).length) {
    data.waypoints = {};
    for (const [n, c] of Object.entries(S.extras)) data.waypoints[n] = {cell: c};
  }
  const doors = {};
  for (const [n, d] of Object.entries(S.world.doors)) if (S.doorInit[n] !== d.initially) doors[n] = S.doorInit[n];
  if (Object.keys(doors).length) data.doors = doors;
  if (Object.keys(S.goalEnds).length) data.goals.robots = Object.assign({}, S.goalEnds);
  if (Object.keys(S.doorGoal).length) data.goals.doors = Object.assign({}, S.doorGoal);
  if (S.visit.size) data.goals.visit = [...S.visit].sort(naturalCompare);
  return data;
}

async function loadScenario(path) {
  const r = await api("GET", "/api/scenario?path=" + encodeURIComponent(path));
  if (!r.ok) { status(r.error, "error"); return; }
  const sc = r.scenario;
  $("world").value = sc.world;
  await loadWorld(sc.world);
  $("name").value = sc.name || "";
  for (const [n, spec] of Object.entries(sc.waypoints || {})) S.extras[n] = spec.cell || spec;
  for (const [n, spec] of Object.entries(sc.robots || {}))
    S.robots.push(spec.start ? {name: n, start: spec.start} : {name: n, cell: spec.cell || [0, 0]});
  Object.assign(S.doorInit, sc.doors || {});
  const goals = sc.goals || {};
  Object.assign(S.goalEnds, goals.robots || {});
  Object.assign(S.doorGoal, goals.doors || {});
  (goals.visit || []).forEach((w) => S.visit.add(w));
  refresh();
  status("loaded " + path, "ok");
}

function showFiles(result) {
  S.generated = result;
  const tabs = $("tabs");
  tabs.innerHTML = "";
  for (const kind of Object.keys(result.texts)) {
    const b = document.createElement("button");
    b.textContent = kind; b.id = "tab-" + kind;
    b.className = kind === S.shownFile ? "active" : "";
    b.onclick = () => { S.shownFile = kind; showFiles(result); };
    tabs.appendChild(b);
  }
  $("file").textContent = result.texts[S.shownFile] || "";
}

async function validateScenario() {
  const r = await api("POST", "/api/validate", {scenario: scenario()});
  r.ok ? status("valid: " + r.summary, "ok") : status(r.error, "error");
  return r.ok;
}

async function generateScenario() {
  const r = await api("POST", "/api/generate", {scenario: scenario()});
  if (!r.ok) { status(r.error, "error"); return null; }
  status("generated in " + r.dir + ":\n" + Object.values(r.files).join("\n"), "ok");
  showFiles(r);
  return r;
}

async function launchScenario() {
  const r = await api("POST", "/api/launch", {scenario: scenario()});
  if (!r.ok) { status(r.error, "error"); return; }
  status("launched: " + r.command + "\nlog: " + r.log, "ok");
  if (!S.polling) S.polling = setInterval(pollLive, 500);
}

async function pollLive() {
  S.live = await api("GET", "/api/live");
  const live = S.live.live;
  if (live) {
    const c = live.counts;
    $("progress").textContent = `actions ${c.done}/${c.total} done, ${c.running} running, ${c.failed} failed` +
      ` | robots arrived ${live.arrived.length}/${live.robots.length} | ${live.stage}` +
      (live.finished ? (live.goal_achieved ? " | GOAL ACHIEVED" : " | mission failed: " + live.detail) : "");
  }
  drawMap(); drawTimeline();
  if (live && live.finished && !S.live.running) { clearInterval(S.polling); S.polling = null; }
}

async function init() {
  const cat = await api("GET", "/api/catalog");
  cat.worlds.forEach((w) => $("world").appendChild(option(w, w, w === "worlds/doors.yaml")));
  cat.scenarios.forEach((s) => $("load").appendChild(option(s, s, false)));
  $("world").onchange = () => loadWorld($("world").value);
  $("load").onchange = () => { if ($("load").value) loadScenario($("load").value); };
  $("map").addEventListener("click", onMapClick);
  $("map").addEventListener("mousemove", onMapMove);
  $("validate").onclick = validateScenario;
  $("generate").onclick = generateScenario;
  $("launch").onclick = launchScenario;
  $("stop").onclick = async () => { await api("POST", "/api/stop"); status("stopped", "idle"); };
  await loadWorld($("world").value);
  document.body.dataset.ready = "1";  // for the headless-browser test
}

window.gui = {S, scenario, cellCentre, pollLive, startPolling: () => { if (!S.polling) S.polling = setInterval(pollLive, 500); }};
init();
