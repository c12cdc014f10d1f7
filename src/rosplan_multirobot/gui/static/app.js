// Scenario tool page: open a world or scenario (from the lists, by path or by upload), edit it on
// the map, set its launch arguments, generate and launch it, watch it run.
// The scenario object built here has the shape of scenarios/*.yaml and keeps every field a loaded
// file had (robot poses, headings, types, capabilities, launch arguments); the server validates it.
// A load that fails leaves the page as it was and shows the server's message.
"use strict";

const INITIAL = JSON.parse(document.getElementById("initial").textContent);
const TOKEN = document.querySelector("meta[name=gui-token]").content;
const S = {
  world: null, worldRef: "", base: "", source: "", domain: null,
  robots: [], extras: {}, goalEnds: {}, doorInit: {}, doorsInFile: new Set(), doorGoal: {},
  visit: [], launch: {}, launchSpecs: [], colours: ["#1f77b4"],
  objects: {}, init: [], goalFacts: [],   // the scenario's objects, init and goals.facts (PDDL)
  cell: 40, live: null, polling: null, generated: null, shownFile: "problem",
  // real paths of the open world and domain, and of each catalog entry: a scenario's relative
  // world: or domain: is matched to its list entry by the file it names
  worldReal: "", domainReal: "", catalogReal: {}, defaultDomain: "", domainInfo: null,
};
const $ = (id) => document.getElementById(id);

async function api(method, path, body) {
  const headers = {"Content-Type": "application/json"};
  if (method === "POST") headers["X-GUI-Token"] = TOKEN;
  let r;
  try {
    r = await fetch(path, {method, headers, body: body === undefined ? undefined : JSON.stringify(body)});
  } catch (e) {
    return {ok: false, kind: "network", error: "the GUI server cannot be reached: " + e.message};
  }
  try {
    return await r.json();
  } catch (e) {
    return {ok: false, kind: "bad_answer", error: `HTTP ${r.status} without a JSON answer`};
  }
}

function status(text, kind) {
  const el = $("status");
  el.textContent = text;
  el.className = kind || "idle";
}

// ---- the world --------------------------------------------------------------------------------
function naturalCompare(a, b) { return a.localeCompare(b, undefined, {numeric: true}); }
function allWaypoints() {
  const wps = Object.assign({}, S.world.waypoints);
  for (const [n, e] of Object.entries(S.extras)) wps[n] = e.cell;
  return Object.keys(wps).sort(naturalCompare).map((n) => [n, wps[n]]);
}
function waypointCell(name) { return S.world.waypoints[name] || (S.extras[name] && S.extras[name].cell); }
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
function cellOf(mx, my) {
  const w = S.world;
  return [Math.floor((mx - w.origin[0]) / w.resolution), Math.floor((my - w.origin[1]) / w.resolution)];
}
function specCell(spec) {   // a robot's or waypoint's cell from its scenario entry
  if (spec.start !== undefined) return waypointCell(spec.start) || [0, 0];
  if (spec.cell) return spec.cell;
  if (spec.pose) return cellOf(spec.pose[0], spec.pose[1]);
  if (spec.position) return cellOf(spec.position[0], spec.position[1]);
  return [0, 0];
}
function robotCell(r) { return specCell(r.spec); }
function robotAt(x, y) { return S.robots.find((r) => { const c = robotCell(r); return c[0] === x && c[1] === y; }); }
function colourOf(name) {
  const names = S.robots.map((r) => r.name).sort(naturalCompare);
  const i = names.indexOf(name);
  return i < 0 ? "#777" : S.colours[i % S.colours.length];
}

function applyWorld(world, ref) {
  S.world = world;
  S.worldRef = ref;
  S.worldReal = world.real_path || "";
  S.walls = new Set(world.walls.map((c) => c[0] + "," + c[1]));
  S.doorInit = {};
  for (const [n, d] of Object.entries(world.doors)) S.doorInit[n] = d.initially;
  S.cell = Math.max(4, Math.floor(Math.min(640 / world.width, 440 / world.height)));
  const map = $("map");
  map.width = world.width * S.cell;
  map.height = world.height * S.cell;
}

function newScenarioOn(world, ref) {
  applyWorld(world, ref);
  Object.assign(S, {base: "", source: "", domain: null, robots: [], extras: {}, goalEnds: {}, doorGoal: {},
                    visit: [], launch: {}, vocabulary: {}, doorsInFile: new Set(), live: null,
                    objects: {}, init: [], goalFacts: [], orders: null});
  showSource(world.real_path || ref);
  loadDomainInfo();
}

function applyScenario(sc, path, world, source) {
  applyWorld(world, sc.world);
  const robots = [], extras = {};
  for (const [n, spec] of Object.entries(sc.waypoints || {})) {
    const entry = Array.isArray(spec) ? {cell: spec} : spec;
    extras[n] = {spec: entry, cell: null};
  }
  Object.assign(S, {base: path, source: source || path, domain: sc.domain === undefined ? null : sc.domain, extras,
                    goalEnds: {}, doorGoal: {}, visit: [], launch: Object.assign({}, sc.launch || {}),
                    // the domain's own names (no editor yet): kept as the file had them
                    vocabulary: Object.assign({}, sc.vocabulary || {}),
                    // an order stream (no editor yet): kept as the file had it
                    orders: sc.orders ? JSON.parse(JSON.stringify(sc.orders)) : null,
                    doorsInFile: new Set(Object.keys(sc.doors || {})), live: null});
  for (const e of Object.values(extras)) e.cell = specCell(e.spec);
  for (const [n, spec] of Object.entries(sc.robots || {})) robots.push({name: n, spec: Object.assign({}, spec)});
  S.robots = robots;
  Object.assign(S.doorInit, sc.doors || {});
  const goals = sc.goals || {};
  Object.assign(S.goalEnds, goals.robots || {});
  Object.assign(S.doorGoal, goals.doors || {});
  S.visit = [...(goals.visit || [])];
  S.objects = Object.assign({}, sc.objects || {});
  S.init = [...(sc.init || [])];
  S.goalFacts = [...(goals.facts || [])];
  $("name").value = sc.name || "";
  showSource(path);
  loadDomainInfo();
}

// ---- the domain: its name, operators and each type's default capabilities ----------------------
async function loadDomainInfo() {
  const path = S.domain === null ? S.defaultDomain : S.domain;
  const types = [...new Set(S.robots.map((r) => r.spec.type).filter(Boolean))].join(",");
  let query = "path=" + encodeURIComponent(path) + "&types=" + encodeURIComponent(types);
  if (S.base) query += "&base=" + encodeURIComponent(S.base);
  if (S.vocabulary && S.vocabulary.robot_key) query += "&robot_key=" + encodeURIComponent(S.vocabulary.robot_key);
  const asked = path;
  const r = await api("GET", "/api/domain?" + query);
  if (asked !== (S.domain === null ? S.defaultDomain : S.domain)) return;   // another was chosen since
  S.domainInfo = r.ok ? r : null;
  S.domainReal = r.ok ? r.real_path : "";
  if (!r.ok) status("domain " + path + ": " + r.error, "error");
  renderRobots();
  syncSelects();
}
function defaultCapabilities(spec) {   // what validation gives a robot without `capabilities`
  const info = S.domainInfo;
  if (!info) return "default: every operator its type may run";
  const type = spec.type || info.robot_type;
  const ops = info.by_type[type];
  if (!ops) return `default: none (${type} is not a type of ${info.name})`;
  return "default: " + (ops.length ? ops.join(" ") : "none") + ` (${info.name})`;
}

function showSource(text) { $("source").textContent = text ? "from " + text : ""; }

async function openWorld(path) {
  const world = await api("GET", "/api/world?path=" + encodeURIComponent(path));
  if (world.ok === false) { status("cannot open world " + path + ": " + world.error, "error"); syncSelects(); return false; }
  newScenarioOn(world, path);
  refresh();
  syncSelects();
  status("opened world " + path, "ok");
  return true;
}

async function openScenario(path) {
  const r = await api("GET", "/api/scenario?path=" + encodeURIComponent(path));
  if (!r.ok) {
    if (r.kind === "wrong_kind" && r.found === "world") return openWorld(path);
    status("cannot open scenario " + path + ": " + r.error, "error"); syncSelects(); return false;
  }
  const world = await api("GET", "/api/world?path=" + encodeURIComponent(r.scenario.world || "") +
                          "&base=" + encodeURIComponent(r.path));
  if (world.ok === false) {
    status("cannot open scenario " + path + ": its world: " + world.error, "error"); syncSelects(); return false;
  }
  applyScenario(r.scenario, r.path, world, path);
  refresh();
  syncSelects();
  status("loaded " + path, "ok");
  return true;
}

function listed(select, ref, real) {   // the entry naming ref, or the same file as real
  const values = [...$(select).options].map((o) => o.value).filter(Boolean);
  if (values.includes(ref)) return ref;
  const same = real && values.find((v) => v === real || S.catalogReal[v] === real);
  if (same) return same;
  if (!real) return "";
  // a file of the open scenario that no list holds: listed by its real path, which opens it
  $(select).appendChild(option(real, ref + " (" + real + ")", false));
  return real;
}
function syncSelects() {   // the lists show what is open, also after a failed load
  $("world").value = listed("world", S.worldRef, S.worldReal);
  $("load").value = listed("load", S.source, S.base);
  $("domain").value = listed("domain", S.domain === null ? S.defaultDomain : S.domain, S.domainReal);
}

async function uploadFiles(files) {
  const uploaded = [];
  for (const file of files) {
    const r = await api("POST", "/api/upload", {name: file.name, text: await file.text()});
    if (!r.ok) { status("upload of " + file.name + " refused: " + r.error, "error"); return; }
    uploaded.push(r);
  }
  await refreshCatalog();
  const scenario = uploaded.find((u) => u.kind === "scenario");
  const target = scenario || uploaded.find((u) => u.kind === "world");
  if (target) await (scenario ? openScenario(target.path) : openWorld(target.path));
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
function liveSnapshot() { return S.live && S.live.live; }
function doorState(name) {   // the simulator's state during a run, else the scenario's initial one
  const live = liveSnapshot();
  return live && live.doors && live.doors[name] ? live.doors[name] : S.doorInit[name];
}

function drawMap() {
  const ctx = $("map").getContext("2d"), cs = S.cell, w = S.world;
  ctx.clearRect(0, 0, w.width * cs, w.height * cs);
  for (let y = 0; y < w.height; y++) for (let x = 0; x < w.width; x++) {
    const [cx, cy] = cellCentre(x, y);
    const door = doorAt(x, y);
    ctx.fillStyle = isWall(x, y) ? "#38424c" : door ? (doorState(door) === "open" ? "#b8e0b8" : "#c0392b") : "#fff";
    ctx.fillRect(cx - cs / 2, cy - cs / 2, cs, cs);
    if (cs >= 8) { ctx.strokeStyle = "#e3e3e3"; ctx.strokeRect(cx - cs / 2, cy - cs / 2, cs, cs); }
    if (door && cs >= 14) { ctx.fillStyle = "#fff"; ctx.font = "bold 12px sans-serif"; ctx.fillText(door, cx - 4, cy + 4); }
  }
  for (const [name, c] of allWaypoints()) {
    const [cx, cy] = cellCentre(c[0], c[1]);
    ctx.fillStyle = S.extras[name] ? "#f39c12" : "#2e86de";
    if (S.visit.includes(name)) { ctx.strokeStyle = "#27ae60"; ctx.lineWidth = 3; ctx.strokeRect(cx - cs / 2 + 2, cy - cs / 2 + 2, cs - 4, cs - 4); ctx.lineWidth = 1; }
    ctx.beginPath(); ctx.arc(cx, cy, Math.max(2, cs * 0.12), 0, 2 * Math.PI); ctx.fill();
    if (cs >= 20) { ctx.fillStyle = "#555"; ctx.font = "10px sans-serif"; ctx.fillText(name, cx - cs / 2 + 2, cy - cs / 2 + 10); }
  }
  const live = liveSnapshot();
  for (const r of S.robots) {
    const colour = colourOf(r.name);
    const end = S.goalEnds[r.name];
    if (end && waypointCell(end)) {  // goal marker: a ring in the robot's colour
      const [gx, gy] = cellCentre(...waypointCell(end));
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
    if (cs >= 16) {
      ctx.fillStyle = "#fff"; ctx.font = "bold 11px sans-serif";
      ctx.fillText(shortName(r.name), pos[0] - 7, pos[1] + 4);
    }
  }
}

function shortName(name) {   // robot12 -> r12, carrier3 -> c3, opener -> op
  if (name.length <= 3) return name;
  const digits = (name.match(/\d+$/) || [""])[0];
  return digits ? name[0] + digits : name.slice(0, 2);
}

function niceStep(span, pixels) {   // a tick step giving ticks at least 60 px apart
  const raw = span / Math.max(1, pixels / 60);
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
}

function drawTimeline() {
  const canvas = $("timeline");
  const live = liveSnapshot();
  const acts = live ? live.actions : [];
  const rows = S.robots.map((r) => r.name);
  for (const a of acts) if (!rows.includes(a.robot)) rows.push(a.robot);
  const rowH = 24, top = 18, left = 70, bottom = 22;
  canvas.width = $("map").width > 640 ? $("map").width : 640;
  canvas.height = top + Math.max(1, rows.length) * rowH + bottom;
  const ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.font = "11px sans-serif";
  if (!live || !acts.length) {
    ctx.fillStyle = "#888";
    ctx.fillText("No plan yet: Launch, then actions appear here as they are dispatched.", 10, 20);
    $("timeline-note").textContent = "";
    return;
  }
  const plans = live.plans.filter((p) => p.first_dispatch !== null);
  const t0 = plans.length ? Math.min(...plans.map((p) => p.first_dispatch)) : live.time;
  const current = live.plans[live.plans.length - 1];
  const planEnd = (p) => p.first_dispatch === null ? 0 : p.first_dispatch +
    Math.max(0, ...acts.filter((a) => a.plan === p.plan).map((a) => a.planned_start + a.planned_duration));
  // the axis spans the whole mission: every plan, what ran, and what the current plan still has
  const tEnd = Math.max(live.time, ...live.plans.map(planEnd), ...acts.map((a) => a.ended || 0));
  const span = Math.max(1, tEnd - t0);
  const width = canvas.width - left - 10;
  const X = (t) => left + (t - t0) / span * width;
  rows.forEach((name, i) => {
    ctx.fillStyle = i % 2 ? "#f7f7f7" : "#fff"; ctx.fillRect(0, top + i * rowH, canvas.width, rowH);
    ctx.fillStyle = colourOf(name); ctx.fillText(name || "(no robot)", 4, top + i * rowH + rowH / 2 + 4);
  });
  // a robot may run several actions at once (open_door while driving): one lane each
  const laneEnds = {}, placed = [];
  for (const a of acts) {
    let start = a.dispatched, end = a.ended !== null ? a.ended : live.time, ghost = false;
    if (start === null) {   // planned, not dispatched: where the plan puts it (current plan only)
      if (a.plan !== current.plan || current.first_dispatch === null) continue;
      start = current.first_dispatch + a.planned_start; end = start + a.planned_duration; ghost = true;
    }
    const lanes = laneEnds[a.robot] = laneEnds[a.robot] || [];
    let lane = lanes.findIndex((t) => t <= start + 1e-6);
    if (lane < 0) { lane = lanes.length; lanes.push(end); } else lanes[lane] = end;
    placed.push([a, start, end, lane, ghost]);
  }
  const fill = {done: "#27ae60", failed: "#c0392b", cancelled: "#95a5a6", running: "#f39c12", dispatched: "#f1c40f"};
  for (const [a, start, end, lane, ghost] of placed) {
    const row = rows.indexOf(a.robot), nLanes = laneEnds[a.robot].length;
    const h = (rowH - 4) / nLanes, y = top + 2 + row * rowH + lane * h;
    const x = X(start), w = Math.max(3, X(end) - X(start));
    if (ghost) { ctx.strokeStyle = "#aaa"; ctx.setLineDash([3, 2]); ctx.strokeRect(x, y, w - 1, h - 1); ctx.setLineDash([]); }
    else { ctx.fillStyle = fill[a.state] || "#999"; ctx.fillRect(x, y, w - 1, h - 1); }
    if (w > 24) {
      ctx.fillStyle = ghost ? "#888" : "#000"; ctx.font = (nLanes > 1 ? 9 : 10) + "px sans-serif";
      ctx.fillText(a.name.replace("_waypoint", "").replace("_door", ""), x + 2, y + h / 2 + 3);
    }
  }
  for (const p of plans) {   // plan boundaries: a replan starts a new plan on the same axis
    const x = X(p.first_dispatch);
    ctx.strokeStyle = "#555"; ctx.setLineDash([4, 3]);
    ctx.beginPath(); ctx.moveTo(x, top - 4); ctx.lineTo(x, canvas.height - bottom); ctx.stroke(); ctx.setLineDash([]);
    ctx.fillStyle = "#333"; ctx.font = "10px sans-serif"; ctx.fillText("plan " + p.plan, x + 2, top - 6);
  }
  ctx.fillStyle = "#666"; ctx.font = "10px sans-serif";
  const step = niceStep(span, width);
  for (let t = 0; t <= span + 1e-9; t += step) {
    const x = X(t0 + t);
    ctx.fillRect(x, canvas.height - bottom, 1, 4);
    ctx.fillText(t.toFixed(step < 1 ? 1 : 0) + " s", x - 8, canvas.height - 6);
  }
  $("timeline-note").textContent = `(${live.plans.length} plan${live.plans.length > 1 ? "s" : ""}, ${span.toFixed(1)} s)`;
}

// ---- side panel -------------------------------------------------------------------------------
function option(value, text, selected) {
  const o = document.createElement("option");
  o.value = value; o.textContent = text; o.selected = selected; return o;
}
function cell(...children) {
  const td = document.createElement("td");
  for (const c of children) td.append(c);
  return td;
}
function input(id, value, size, onchange) {
  const el = document.createElement("input");
  el.id = id; el.value = value; el.size = size; el.onchange = () => onchange(el.value.trim());
  return el;
}

function renderRobots() {
  const wps = allWaypoints().map(([n]) => n);
  const tbody = $("robots").querySelector("tbody");
  tbody.innerHTML = "";
  for (const r of S.robots) {
    const tr = document.createElement("tr");
    const name = document.createElement("b");
    name.textContent = r.name; name.style.color = colourOf(r.name);
    const s = r.spec;
    const start = s.start !== undefined ? s.start : s.cell ? "cell " + s.cell.join(",") : "pose " + s.pose.join(", ");
    const yaw = input("yaw-" + r.name, s.yaw === undefined ? "" : String(s.yaw), 5, (v) => {
      if (v === "") delete s.yaw; else s.yaw = isNaN(Number(v)) ? v : Number(v);
    });
    yaw.placeholder = "0 / north";
    const type = input("type-" + r.name, s.type || "", 6, (v) => {
      if (v) s.type = v; else delete s.type;
      loadDomainInfo();   // the robot key may be read for robots of this type
    });
    type.placeholder = S.domainInfo ? S.domainInfo.robot_type : "robot";
    const caps = input("caps-" + r.name, (s.capabilities || []).join(" "), 18, (v) => {
      if (v) s.capabilities = v.split(/[\s,]+/).filter(Boolean); else delete s.capabilities;
    });
    caps.placeholder = defaultCapabilities(s);
    const sel = document.createElement("select");
    sel.id = "end-" + r.name;
    sel.appendChild(option("", "—", !S.goalEnds[r.name]));
    wps.forEach((w) => sel.appendChild(option(w, w, S.goalEnds[r.name] === w)));
    sel.onchange = () => { if (sel.value) S.goalEnds[r.name] = sel.value; else delete S.goalEnds[r.name]; refresh(); };
    const del = document.createElement("button"); del.textContent = "×"; del.id = "remove-" + r.name;
    del.onclick = () => { removeRobot(r.name); };
    tr.append(cell(name), cell(start), cell(yaw), cell(type), cell(caps), cell(sel), cell(del));
    tbody.appendChild(tr);
  }
}

function renderDoors() {
  const dbody = $("doors").querySelector("tbody");
  dbody.innerHTML = "";
  for (const name of Object.keys(S.world.doors)) {
    const tr = document.createElement("tr");
    const init = document.createElement("select"); init.id = "init-" + name;
    ["closed", "open"].forEach((v) => init.appendChild(option(v, v, S.doorInit[name] === v)));
    init.onchange = () => { S.doorInit[name] = init.value; refresh(); };
    const goal = document.createElement("select"); goal.id = "goal-" + name;
    [["", "—"], ["closed", "closed"], ["open", "open"]].forEach(([v, t]) => goal.appendChild(option(v, t, (S.doorGoal[name] || "") === v)));
    goal.onchange = () => { if (goal.value) S.doorGoal[name] = goal.value; else delete S.doorGoal[name]; };
    const live = document.createElement("span"); live.id = "live-door-" + name;
    const snap = liveSnapshot();
    live.textContent = snap && snap.doors && snap.doors[name] ? snap.doors[name] : "–";
    tr.append(cell(name), cell(init), cell(goal), cell(live));
    dbody.appendChild(tr);
  }
  if (!Object.keys(S.world.doors).length) dbody.innerHTML = "<tr><td>this world has no doors</td></tr>";
}

function renderVisit() {
  const visit = $("visit");
  visit.innerHTML = "";
  for (const [w] of allWaypoints()) {
    const label = document.createElement("label"), box = document.createElement("input");
    box.type = "checkbox"; box.id = "visit-" + w; box.checked = S.visit.includes(w);
    box.onchange = () => {
      S.visit = box.checked ? S.visit.concat([w]) : S.visit.filter((v) => v !== w);
      drawMap();
    };
    label.appendChild(box); label.appendChild(document.createTextNode(w)); visit.appendChild(label);
  }
  const extras = Object.entries(S.extras);
  $("extras").textContent = extras.length ? extras.map(([n, e]) => `${n} [${e.cell}]`).join(", ") : "none";
}

function renderLaunchArgs() {
  const body = $("launch-args").querySelector("tbody");
  body.innerHTML = "";
  for (const spec of S.launchSpecs) {
    const value = S.launch[spec.name] !== undefined ? S.launch[spec.name] : spec.default;
    let el;
    if (spec.kind === "choice") {
      el = document.createElement("select");
      spec.choices.forEach((c) => el.appendChild(option(c, c, c === value)));
      el.onchange = () => { S.launch[spec.name] = el.value; renderLaunchArgs(); };
    } else if (spec.kind === "bool") {
      el = document.createElement("input"); el.type = "checkbox"; el.checked = value === true;
      el.onchange = () => { S.launch[spec.name] = el.checked; renderLaunchArgs(); };
    } else {
      el = document.createElement("input"); el.type = "number"; el.step = "any"; el.value = value;
      if (spec.minimum !== undefined) el.min = spec.minimum;
      if (spec.maximum !== undefined) el.max = spec.maximum;
      el.style.width = "6em";
      el.onchange = () => { if (el.value !== "") S.launch[spec.name] = Number(el.value); renderLaunchArgs(); };
    }
    el.id = "arg-" + spec.name;
    const label = document.createElement("span");
    label.textContent = spec.name; label.title = spec.help;
    if (S.launch[spec.name] !== undefined) label.className = "set";
    const help = document.createElement("span"); help.className = "help"; help.textContent = spec.help;
    const tr = document.createElement("tr");
    tr.append(cell(label), cell(el), cell(help));
    body.appendChild(tr);
  }
}

function refresh() { drawMap(); renderRobots(); renderDoors(); renderVisit(); renderFacts(); renderLaunchArgs(); drawTimeline(); }

// ---- objects, initial facts and goal facts as text ----------------------------------------------
// Objects one PDDL typed list a line ("box1 box2 - item"), facts one literal a line; the server
// reads them against the domain when the scenario is validated, generated or launched.
function objectLines(objects) {
  return Object.entries(objects).map(([t, names]) => names.join(" ") + " - " + t).join("\n");
}
function parseObjectLines(text) {
  const objects = {};
  const lines = text.split("\n").map((l) => l.trim()).filter((l) => l);
  for (const [i, line] of lines.entries()) {
    const m = /^(.+?)\s+-\s+(\S+)$/.exec(line);
    if (!m) throw new Error(`objects line ${i + 1}: expected "name name - type", got "${line}"`);
    (objects[m[2]] = objects[m[2]] || []).push(...m[1].split(/\s+/));
  }
  return objects;
}
function factLines(text) { return text.split("\n").map((l) => l.trim()).filter((l) => l); }
function renderFacts() {
  const boxes = [["objects-text", objectLines(S.objects)], ["init-text", S.init.join("\n")],
                 ["goal-facts-text", S.goalFacts.join("\n")]];
  // a box being typed in keeps its text (and its caret)
  for (const [id, text] of boxes) if (document.activeElement !== $(id)) $(id).value = text;
}
function onFactsEdited() {
  try {
    S.objects = parseObjectLines($("objects-text").value);
  } catch (e) { status(e.message, "error"); return; }
  S.init = factLines($("init-text").value);
  S.goalFacts = factLines($("goal-facts-text").value);
}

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
      delete S.extras[wp]; S.visit = S.visit.filter((v) => v !== wp);
      for (const k of Object.keys(S.goalEnds)) if (S.goalEnds[k] === wp) delete S.goalEnds[k];
      S.robots = S.robots.filter((r2) => r2.spec.start !== wp);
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
    S.robots.push({name, spec: wp ? {start: wp} : {cell: [x, y]}});
    status(`${name} starts at ${wp || "cell " + x + "," + y}`, "ok");
  } else {
    if (waypointAt(x, y)) { status(`cell ${x},${y} already holds ${waypointAt(x, y)}`, "error"); return; }
    const name = newWaypointName(x, y);
    S.extras[name] = {spec: {cell: [x, y]}, cell: [x, y]};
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
  const data = {name: $("name").value.trim(), world: S.worldRef};
  if (S.domain !== null) data.domain = S.domain;
  data.robots = {};
  for (const r of S.robots) data.robots[r.name] = Object.assign({}, r.spec);
  if (Object.keys(S.extras).length) {
    data.waypoints = {};
    for (const [n, e] of Object.entries(S.extras)) data.waypoints[n] = Object.assign({}, e.spec);
  }
  const doors = {};
  for (const [n, d] of Object.entries(S.world.doors))
    if (S.doorInit[n] !== d.initially || S.doorsInFile.has(n)) doors[n] = S.doorInit[n];
  if (Object.keys(doors).length) data.doors = doors;
  data.goals = {};
  if (Object.keys(S.goalEnds).length) data.goals.robots = Object.assign({}, S.goalEnds);
  if (Object.keys(S.doorGoal).length) data.goals.doors = Object.assign({}, S.doorGoal);
  if (S.visit.length) data.goals.visit = [...S.visit];
  if (S.goalFacts.length) data.goals.facts = [...S.goalFacts];
  if (Object.keys(S.objects).length) data.objects = Object.assign({}, S.objects);
  if (S.init.length) data.init = [...S.init];
  if (Object.keys(S.launch).length) data.launch = Object.assign({}, S.launch);
  if (S.vocabulary && Object.keys(S.vocabulary).length) data.vocabulary = Object.assign({}, S.vocabulary);
  if (S.orders) data.orders = JSON.parse(JSON.stringify(S.orders));
  return data;
}
function request() { return S.base ? {scenario: scenario(), base: S.base} : {scenario: scenario()}; }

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
  const r = await api("POST", "/api/validate", request());
  r.ok ? status("valid: " + r.summary, "ok") : status(r.error, "error");
  return r.ok;
}

async function generateScenario() {
  const r = await api("POST", "/api/generate", request());
  if (!r.ok) { status(r.error, "error"); return null; }
  status("generated in " + r.dir + ":\n" + Object.values(r.files).join("\n"), "ok");
  showFiles(r);
  return r;
}

async function launchScenario() {
  const r = await api("POST", "/api/launch", request());
  if (!r.ok) { status(r.error, "error"); return; }
  status("launched: " + r.command + "\nlog: " + r.log, "ok");
  startPolling();
}
function startPolling() { if (!S.polling) S.polling = setInterval(pollLive, 500); }

async function pollLive() {
  const answer = await api("GET", "/api/live");
  if (!answer.ok) return;
  showLive(answer);
  if (answer.live && answer.live.finished && !answer.running) { clearInterval(S.polling); S.polling = null; }
}
function showLive(answer) {   // an /api/live answer: progress line, map, doors, timeline
  S.live = answer;
  const live = answer.live;
  if (live) {
    const c = live.counts;
    $("progress").textContent = `actions ${c.done}/${c.total} done, ${c.running} running, ${c.failed} failed` +
      ` | robots arrived ${live.arrived.length}/${live.robots.length} | ${live.stage}` +
      (live.plans.length > 1 ? ` | plan ${live.plans.length}` : "") +
      (live.finished ? (live.goal_achieved ? " | GOAL ACHIEVED" : " | mission failed: " + live.detail) : "");
  }
  drawMap(); renderDoors(); drawTimeline(); renderOrders(live ? live.orders || [] : []);
}

function renderOrders(orders) {   // the goal orders' queue, live (text only: no markup from the run)
  const body = $("orders").querySelector("tbody");
  body.textContent = "";
  const counts = {};
  for (const o of orders) {
    counts[o.state] = (counts[o.state] || 0) + 1;
    const tr = document.createElement("tr");
    for (const text of [String(o.id), (o.goals || []).join(" "), o.state, o.reason || ""]) {
      const td = document.createElement("td"); td.textContent = text; tr.appendChild(td);
    }
    body.appendChild(tr);
  }
  $("orders-note").textContent = orders.length
    ? "(" + Object.entries(counts).map(([s, n]) => `${n} ${s}`).join(", ") + ")" : "(none)";
}

function fillCatalog(cat) {
  S.launchSpecs = cat.launch_args; S.colours = cat.colours;
  S.catalogReal = cat.real || {}; S.defaultDomain = cat.default_domain;
  const world = $("world"), load = $("load"), domain = $("domain");
  world.innerHTML = ""; load.innerHTML = ""; domain.innerHTML = "";
  world.appendChild(option("", "—", false));
  load.appendChild(option("", "—", false));
  domain.appendChild(option("", "—", false));
  cat.worlds.forEach((w) => world.appendChild(option(w, w, false)));
  cat.scenarios.forEach((s) => load.appendChild(option(s, s, false)));
  cat.domains.forEach((d) => domain.appendChild(option(d, d, false)));
}
async function refreshCatalog() {
  const cat = await api("GET", "/api/catalog");
  if (cat.ok) { fillCatalog(cat); syncSelects(); }
}

function init() {
  // everything for the first paint came with the page: the map is drawn before any request
  fillCatalog(INITIAL.catalog);
  const running = INITIAL.running_scenario;   // opened or reloaded during a run: follow it
  if (running) applyScenario(running.scenario, running.base, INITIAL.world, running.base);
  else if (INITIAL.scenario) applyScenario(INITIAL.scenario.scenario, INITIAL.scenario.path, INITIAL.world, INITIAL.source);
  else newScenarioOn(INITIAL.world, INITIAL.world.path);
  refresh();
  syncSelects();
  if (running) {
    showLive(INITIAL.live);
    status("following the run of " + (running.scenario.name || "the launched scenario") + " (" + running.dir + ")", "ok");
    startPolling();
  }
  if (INITIAL.error) status(INITIAL.error, "error");
  $("world").onchange = () => { if ($("world").value) openWorld($("world").value); };
  $("load").onchange = () => { if ($("load").value) openScenario($("load").value); };
  $("domain").onchange = () => {   // relative to the scenario's folder when one is open
    const chosen = $("domain").value;
    if (!chosen) { syncSelects(); return; }
    S.domain = chosen === S.defaultDomain && S.domain === null ? null : chosen;
    loadDomainInfo();
  };
  $("open").onclick = () => { const p = $("open-path").value.trim(); if (p) openScenario(p); };
  $("open-path").addEventListener("keydown", (ev) => { if (ev.key === "Enter") $("open").click(); });
  $("upload").onchange = () => uploadFiles([...$("upload").files]);
  $("map").addEventListener("click", onMapClick);
  $("map").addEventListener("mousemove", onMapMove);
  for (const id of ["objects-text", "init-text", "goal-facts-text"]) $(id).onchange = onFactsEdited;
  $("validate").onclick = validateScenario;
  $("generate").onclick = generateScenario;
  $("launch").onclick = launchScenario;
  $("stop").onclick = async () => { await api("POST", "/api/stop"); status("stopped", "idle"); };
  document.body.dataset.ready = "1";  // for the headless-browser test
}

window.gui = {S, scenario, cellCentre, pollLive, startPolling, openScenario, openWorld, loadDomainInfo};
init();
