// The Act page: open a loop, stream its cameras over a websocket, buttons and clicks.
"use strict";
const act = { state: null, frames: 0, times: [], urls: {} };
window.rrsAct = act;

function show(text, error) {
  const m = document.getElementById("message");
  m.textContent = text || "";
  m.className = error ? "error" : "";
}

async function post(path, body) {
  const r = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" },
                                body: JSON.stringify(body) });
  const data = await r.json();
  if (!r.ok) { show(data.error || r.statusText, true); throw new Error(data.error); }
  return data;
}

function cameraBox(name, index) {
  let img = document.getElementById("cam-" + name);
  if (img) return img;
  const box = document.createElement("div");
  box.className = "cam";
  img = document.createElement("img");
  img.id = "cam-" + name;
  img.alt = name;
  img.addEventListener("click", (ev) => {
    const s = act.state;
    if (!s) return;
    const x = Math.floor(ev.offsetX / img.clientWidth * s.resolution);
    const y = Math.floor(ev.offsetY / img.clientHeight * s.resolution);
    post("/api/act/click", { view: name, x: x, y: y }).catch(() => {});
  });
  const caption = document.createElement("span");
  caption.className = "name";
  caption.textContent = name;
  box.append(img, caption);
  document.getElementById("cameras").append(box);
  return img;
}

function drawPlot(values) {
  const c = document.getElementById("plot"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const y = (v) => c.height - 4 - v * (c.height - 8);
  g.strokeStyle = "#c33"; g.setLineDash([4, 3]); g.beginPath();
  g.moveTo(0, y(0.7)); g.lineTo(c.width, y(0.7)); g.stroke(); g.setLineDash([]);
  if (!values.length) return;
  g.strokeStyle = "#1565c0"; g.lineWidth = 2; g.beginPath();
  const n = Math.max(values.length - 1, 1);
  values.forEach((v, i) => { const x = i / n * c.width; i ? g.lineTo(x, y(v)) : g.moveTo(x, y(v)); });
  g.stroke();
}

function fillForm(c) {  // what is open, once per opened loop
  const key = JSON.stringify(c);
  if (act.filled === key) return;
  act.filled = key;
  ["checkpoint", "policy", "robot", "seed", "family", "split", "episode", "resolution",
   "click_masks", "sam2_path"].forEach(
    (k) => { document.getElementById(k).value = c[k] === null ? "" : c[k]; });
}

function render(s) {
  act.state = s;
  if (s.config) fillForm(s.config);
  if (s.message !== undefined) show(s.message, s.error);
  if (!s.opened) return;
  document.getElementById("instruction").textContent = s.instruction;
  const ol = document.getElementById("subtasks");
  ol.innerHTML = "";
  s.subtasks.forEach((t) => {
    const li = document.createElement("li");
    li.textContent = t.action_type + " \u2192 " + (t.retargeted ? "clicked object (" + t.clicked + ")" : t.target);
    li.dataset.index = t.index;
    if (t.index === s.current) li.className = "current";
    else if (t.index < s.current) li.className = "done";
    ol.append(li);
  });
  s.cameras.forEach((c, i) => cameraBox(c, i));
  drawPlot(s.completions);
  const fps = act.fps();
  document.getElementById("stats").textContent =
    `stream ${fps.toFixed(1)} frames/s | step ${s.step_ms ?? "-"} ms | query ${s.query_ms ?? "-"} ms` +
    ` | steps ${s.env_steps} | ${s.running ? "running" : "paused"}`;
}

act.fps = function () {
  const now = performance.now();
  act.times = act.times.filter((t) => now - t < 3000);
  if (act.times.length < 2) return 0;
  return (act.times.length - 1) / ((act.times[act.times.length - 1] - act.times[0]) / 1000);
};

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws/act`);
  ws.binaryType = "arraybuffer";
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") { render(JSON.parse(ev.data)); return; }
    const bytes = new Uint8Array(ev.data);
    const s = act.state;
    if (!s || !s.cameras) return;
    const name = s.cameras[bytes[0]];
    const img = cameraBox(name, bytes[0]);
    const url = URL.createObjectURL(new Blob([bytes.subarray(1)], { type: "image/jpeg" }));
    if (act.urls[name]) URL.revokeObjectURL(act.urls[name]);
    act.urls[name] = url;
    img.src = url;
    if (bytes[0] === 0) { act.frames += 1; act.times.push(performance.now()); }
  };
  ws.onclose = () => setTimeout(connect, 1000);
}

["start", "pause", "stop", "next", "previous", "reset"].forEach((name) => {
  document.getElementById("btn-" + name).addEventListener("click",
    () => post("/api/act/command", { name: name }).catch(() => {}));
});

document.getElementById("open-form").addEventListener("submit", (ev) => {
  ev.preventDefault();
  const v = (id) => document.getElementById(id).value;
  document.getElementById("cameras").innerHTML = "";
  show("opening...", false);
  post("/api/act/open", { checkpoint: v("checkpoint"), policy: v("policy"), robot: v("robot"),
    seed: v("seed"), family: v("family"), split: v("split"), episode: v("episode"),
    resolution: v("resolution"), click_masks: v("click_masks"), sam2_path: v("sam2_path") })
    .catch(() => {});
});

connect();
