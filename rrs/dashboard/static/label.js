// The Label page: step through a dataset, draw/move/name seed boxes, track, save boxes.yaml.
"use strict";
const lab = { info: null, boxes: [], selected: -1, drag: null, timeline: [] };
window.rrsLabel = lab;
const $ = (id) => document.getElementById(id);
const COLOURS = ["#ff00c8", "#00e5ff", "#ffd600", "#76ff03", "#ff6d00"];

function show(text, error) { $("message").textContent = text || ""; $("message").className = error ? "error" : ""; }

async function call(method, path, body) {
  const r = await fetch(path, { method: method, headers: { "Content-Type": "application/json" },
                                body: body === undefined ? undefined : JSON.stringify(body) });
  const data = await r.json();
  if (!r.ok) { show(data.error || r.statusText, true); throw new Error(data.error); }
  return data;
}

const episode = () => parseInt($("episode").value || "0");
const view = () => $("view").value;
const frame = () => parseInt($("frame").value || "0");
function epInfo() { return lab.info.episodes.find((e) => e.index === episode()); }
function size() { return lab.info.sizes[view()]; }  // [h, w]
function scale() { return $("boxes").width / size()[1]; }

function loadFrame() {
  if (!lab.info) return;
  $("frame-no").textContent = "frame " + frame();
  $("image").src = `/api/label/frame?episode=${episode()}&view=${view()}&frame=${frame()}&t=${Date.now()}`;
  drawBoxes(); drawTimeline();
}

function drawBoxes() {
  const c = $("boxes"), g = c.getContext("2d"), s = scale();
  g.clearRect(0, 0, c.width, c.height);
  lab.boxes.forEach((b, i) => {
    if (b.episode !== episode() || b.view !== view()) return;
    const [x0, y0, x1, y1] = b.box;
    g.lineWidth = i === lab.selected ? 3 : 2;
    g.strokeStyle = COLOURS[i % COLOURS.length];
    g.globalAlpha = b.frame === frame() ? 1.0 : 0.4;
    g.strokeRect(x0 * s, y0 * s, (x1 - x0) * s, (y1 - y0) * s);
    g.fillStyle = g.strokeStyle; g.font = "13px sans-serif";
    g.fillText(b.object + " (f" + b.frame + ")", x0 * s + 2, y0 * s - 4 > 10 ? y0 * s - 4 : y1 * s + 14);
  });
  g.globalAlpha = 1.0;
  const rows = $("box-rows"); rows.innerHTML = "";
  lab.boxes.forEach((b, i) => {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${b.episode}</td><td>${b.view}</td><td>${b.frame}</td><td>${b.object}</td><td>[${b.box.join(", ")}]</td>`;
    if (i === lab.selected) tr.style.background = "#fff3b0";
    tr.addEventListener("click", () => { lab.selected = i; goTo(b.episode, b.view, b.frame); });
    rows.append(tr);
  });
}

function drawTimeline() {
  const t = $("timeline"); t.innerHTML = "";
  const ep = epInfo(); if (!ep) return;
  const w = t.clientWidth, n = ep.length;
  let prev = 0;
  lab.timeline.forEach((s, i) => {
    const d = document.createElement("div");
    d.className = "seg";
    d.style.left = (prev / n * w) + "px";
    d.style.width = ((s.end + 1 - prev) / n * w) + "px";
    d.style.background = ["#9ecae1", "#a1d99b", "#fdae6b", "#bcbddc"][i % 4];
    d.textContent = s.action_type + " " + s.target;
    d.title = `${s.action_type} ${s.target}: frames ${s.start}-${s.end}, interaction ${s.interaction}`;
    t.append(d); prev = s.end + 1;
  });
  const cur = document.createElement("div"); cur.className = "cursor";
  cur.style.left = (frame() / Math.max(n - 1, 1) * (w - 2)) + "px"; t.append(cur);
}

async function syncBoxes() {
  try { lab.boxes = (await call("POST", "/api/label/boxes", { boxes: lab.boxes })).boxes; show("", false); }
  catch (e) { /* the message is shown; keep the boxes as drawn */ }
  drawBoxes();
}

function fillEpisode() {
  const ep = epInfo();
  $("frame").max = ep.length - 1;
  const obj = $("object"); obj.innerHTML = "";
  ep.names.forEach((n) => { const o = document.createElement("option"); o.textContent = n; obj.append(o); });
  call("GET", `/api/label/timeline?episode=${episode()}`).then((d) => { lab.timeline = d.subtasks; drawTimeline(); });
}

function goTo(ep, v, f) {
  $("episode").value = ep; $("view").value = v; fillEpisode(); $("frame").value = f; loadFrame();
}

function opened(info) {
  lab.info = info; lab.boxes = info.boxes; lab.selected = -1;
  $("dataset").value = info.root;
  const eps = $("episode"); eps.innerHTML = "";
  info.episodes.forEach((e) => { const o = document.createElement("option"); o.value = e.index; o.textContent = `${e.index}: ${e.task}`; eps.append(o); });
  const vs = $("view"); vs.innerHTML = "";
  info.views.forEach((v) => { const o = document.createElement("option"); o.textContent = v; vs.append(o); });
  fillEpisode(); loadFrame();
  show(`opened ${info.root}: ${info.episodes.length} episodes, cameras ${info.views.join(", ")}`, false);
}

function pixel(ev) {
  const c = $("boxes"), r = c.getBoundingClientRect(), s = scale(), [h, w] = size();
  const x = Math.min(Math.max(Math.round((ev.clientX - r.left) / r.width * c.width / s), 0), w);
  const y = Math.min(Math.max(Math.round((ev.clientY - r.top) / r.height * c.height / s), 0), h);
  return [x, y];
}

function hit(x, y) {
  for (let i = lab.boxes.length - 1; i >= 0; i--) {
    const b = lab.boxes[i];
    if (b.episode === episode() && b.view === view() && b.frame === frame() &&
        x >= b.box[0] && x < b.box[2] && y >= b.box[1] && y < b.box[3]) return i;
  }
  return -1;
}

$("boxes").addEventListener("mousedown", (ev) => {
  if (!lab.info) return;
  const [x, y] = pixel(ev), i = hit(x, y);
  lab.drag = i >= 0 ? { kind: "move", i: i, x: x, y: y, box: lab.boxes[i].box.slice() } : { kind: "new", x: x, y: y };
  lab.selected = i; drawBoxes();
});
window.addEventListener("mousemove", (ev) => {
  const d = lab.drag; if (!d) return;
  const [x, y] = pixel(ev), [h, w] = size();
  if (d.kind === "move") {
    const b = lab.boxes[d.i], dx = Math.max(-d.box[0], Math.min(w - d.box[2], x - d.x)),
          dy = Math.max(-d.box[1], Math.min(h - d.box[3], y - d.y));
    b.box = [d.box[0] + dx, d.box[1] + dy, d.box[2] + dx, d.box[3] + dy];
  } else {
    d.now = [x, y];
    const c = $("boxes"), g = c.getContext("2d"), s = scale();
    drawBoxes(); g.strokeStyle = "#fff"; g.setLineDash([5, 3]);
    g.strokeRect(Math.min(d.x, x) * s, Math.min(d.y, y) * s, Math.abs(x - d.x) * s, Math.abs(y - d.y) * s);
    g.setLineDash([]); return;
  }
  drawBoxes();
});
window.addEventListener("mouseup", () => {
  const d = lab.drag; lab.drag = null; if (!d) return;
  if (d.kind === "new") {
    if (!d.now) return;
    const [x, y] = d.now, box = [Math.min(d.x, x), Math.min(d.y, y), Math.max(d.x, x), Math.max(d.y, y)];
    if (box[2] - box[0] < 2 || box[3] - box[1] < 2) { show("a box needs at least 2 x 2 pixels", true); return; }
    lab.boxes.push({ episode: episode(), view: view(), frame: frame(), object: $("object").value, box: box });
    lab.selected = lab.boxes.length - 1;
  }
  syncBoxes();
});

$("object").addEventListener("change", () => {
  if (lab.selected >= 0) { lab.boxes[lab.selected].object = $("object").value; syncBoxes(); }
});
$("btn-delete").addEventListener("click", () => {
  if (lab.selected >= 0) { lab.boxes.splice(lab.selected, 1); lab.selected = -1; syncBoxes(); }
});
$("frame").addEventListener("input", loadFrame);
$("btn-prev").addEventListener("click", () => { $("frame").value = Math.max(frame() - 1, 0); loadFrame(); });
$("btn-fwd").addEventListener("click", () => { $("frame").value = Math.min(frame() + 1, parseInt($("frame").max)); loadFrame(); });
$("episode").addEventListener("change", () => { fillEpisode(); $("frame").value = 0; loadFrame(); });
$("view").addEventListener("change", loadFrame);
$("btn-track").addEventListener("click", async () => {
  show("tracking...", false);
  const r = await call("POST", "/api/label/track", { episode: episode(), view: view() });
  show(`tracked ${r.frames} frames: ` + Object.entries(r.found).map(([k, v]) => `${k} found in ${v}`).join(", "), false);
  loadFrame();
});
$("open-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  opened(await call("POST", "/api/label/open", { path: $("dataset").value, registry: $("registry").value }));
});
$("save-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const r = await call("POST", "/api/label/save", { out: $("out").value });
  show(`saved ${r.boxes} and ${r.registry}`, false);
});
fetch("/api/label/info").then(async (r) => { if (r.ok) opened(await r.json()); });
