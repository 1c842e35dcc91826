// fleet_view's page: a WebSocket client of fleet_view (protocol "fleet-view"), a three.js scene of
// the vehicles, their paths and the obstacles, and uPlot charts of gamma and gamma_dot per vehicle.
// window.fleetView.snapshot() is what the browser test (tests/view/check_view.mjs) reads.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { CSS2DRenderer, CSS2DObject } from "three/examples/jsm/renderers/CSS2DRenderer.js";
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";

// The colours of run.mcap's scene and of the plots (matplotlib's tab10), by vehicle id.
const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];
const colour = (id) => PALETTE[(id + 7) % 8];
const TRAIL_POINTS = 4000;  // per vehicle, the newest
const VEHICLE_RADIUS = 0.9;  // [m] drawn (a picture: the scene spans some 200 m)

const $ = (id) => document.getElementById(id);
const state = {
  connected: false, frames: 0, t: 0, mode: "", finished: false, arrivals: [], firstFrameMs: null,
  vehicles: new Map(), obstacles: new Map(), paths: new Map(), previous: new Map(), events: [],
  plot: { ids: [], x: [], byId: new Map(), index: new Map() },
};

// ----- the 3D scene -----------------------------------------------------------------------------
const sceneBox = $("scene");
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
const camera = new THREE.PerspectiveCamera(45, 1, 0.5, 5000);
camera.up.set(0, 0, 1);  // the world frame is z up
camera.position.set(40, -80, 80);
let renderer = null;
let labels = null;
let controls = null;
let userMoved = false;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  sceneBox.appendChild(renderer.domElement);
  labels = new CSS2DRenderer();
  labels.domElement.style.position = "absolute";
  labels.domElement.style.top = "0";
  labels.domElement.style.pointerEvents = "none";
  sceneBox.appendChild(labels.domElement);
  controls = new OrbitControls(camera, renderer.domElement);
  controls.addEventListener("start", () => { userMoved = true; });
  controls.addEventListener("change", () => requestRender());
} catch (e) {
  const note = document.createElement("div");
  note.className = "nogl";
  note.textContent = `WebGL is not available here, so the 3D view is off (${e.message}); the plots still run.`;
  sceneBox.appendChild(note);
  renderer = null;
}
scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.2);
sun.position.set(50, -50, 100);
scene.add(sun);
let ground = null;

function label(text, css, background) {
  const div = document.createElement("div");
  div.className = `label ${css}`;
  div.textContent = text;
  if (background) div.style.background = background;
  return new CSS2DObject(div);
}

function vehicleObject(id) {
  const group = new THREE.Group();
  const body = new THREE.Mesh(new THREE.SphereGeometry(VEHICLE_RADIUS, 20, 14),
                              new THREE.MeshStandardMaterial({ color: colour(id), roughness: 0.5 }));
  group.add(body);
  const tag = label(`UAV ${id}`, "vehicle", colour(id));
  tag.position.set(0, 0, 2.2);
  group.add(tag);
  scene.add(group);
  const trail = new THREE.BufferGeometry();
  trail.setAttribute("position", new THREE.BufferAttribute(new Float32Array(TRAIL_POINTS * 3), 3));
  trail.setDrawRange(0, 0);
  const trailLine = new THREE.Line(trail, new THREE.LineBasicMaterial({ color: colour(id), transparent: true, opacity: 0.55 }));
  trailLine.frustumCulled = false;
  scene.add(trailLine);
  return { group, trail, count: 0, last: null };
}

function addTrailPoint(v, p) {
  if (v.last && Math.hypot(p[0] - v.last[0], p[1] - v.last[1], p[2] - v.last[2]) < 0.2) return;
  const a = v.trail.attributes.position;
  if (v.count === TRAIL_POINTS) {  // full: keep the newest half
    a.array.copyWithin(0, (TRAIL_POINTS / 2) * 3);
    v.count = TRAIL_POINTS / 2;
  }
  a.array.set(p, v.count * 3);
  v.count += 1;
  a.needsUpdate = true;
  v.trail.setDrawRange(0, v.count);
  v.last = p;
}

function pathLine(path, previous) {
  const points = path.points.map((q) => new THREE.Vector3(q[0], q[1], q[2]));
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  const material = previous
    ? new THREE.LineDashedMaterial({ color: 0x888888, dashSize: 1.5, gapSize: 1.0 })
    : new THREE.LineBasicMaterial({ color: colour(path.id) });
  const line = new THREE.Line(geometry, material);
  if (previous) line.computeLineDistances();
  return line;
}

function setPaths(map, paths, previous) {
  for (const line of map.values()) {
    scene.remove(line);
    line.geometry.dispose();
  }
  map.clear();
  for (const path of paths) {
    if (path.points.length < 2) continue;
    const line = pathLine(path, previous);
    scene.add(line);
    map.set(path.id, line);
  }
}

// Frames the paths and vehicles (until the user moves the camera), and lays a grid under them.
function fitView() {
  const box = new THREE.Box3();
  for (const line of state.paths.values()) box.expandByObject(line);
  for (const v of state.vehicles.values()) box.expandByPoint(v.group.position);
  if (box.isEmpty()) return;
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3());
  const span = Math.max(size.x, size.y, 20);
  // Far enough that the paths' bounding sphere fits the narrower field of view, with a margin.
  const radius = Math.max(box.getBoundingSphere(new THREE.Sphere()).radius, 10);
  const halfV = THREE.MathUtils.degToRad(camera.fov / 2);
  const halfMin = Math.min(halfV, Math.atan(Math.tan(halfV) * camera.aspect));
  const distance = (1.05 * radius) / Math.sin(halfMin);
  // The ground grid (5 m squares), laid again when the scene outgrows it (the paths came after the vehicles).
  const extent = Math.ceil((span * 1.4) / 10) * 10;
  if (!ground || extent > ground.extent) {
    if (ground) {
      scene.remove(ground);
      ground.geometry.dispose();
    } else {
      scene.add(new THREE.AxesHelper(5));
    }
    ground = new THREE.GridHelper(extent, extent / 5, 0xb0b8c0, 0xdde2e8);
    ground.extent = extent;
    ground.rotation.x = Math.PI / 2;  // the xy plane
    ground.position.set(Math.round(centre.x / 5) * 5, Math.round(centre.y / 5) * 5, 0);
    scene.add(ground);
  }
  if (userMoved || !controls) return;
  controls.target.copy(centre);
  const view = new THREE.Vector3(-0.15, -0.8, 0.55).normalize().multiplyScalar(distance);  // from the south, above
  camera.position.copy(centre).add(view);
  controls.update();
}

let renderQueued = false;
function requestRender() {
  if (renderQueued || !renderer) return;
  renderQueued = true;
  requestAnimationFrame(() => {
    renderQueued = false;
    renderer.render(scene, camera);
    labels.render(scene, camera);
  });
}

function resize() {
  if (!renderer) return;
  const w = sceneBox.clientWidth, h = sceneBox.clientHeight;
  renderer.setSize(w, h);
  labels.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener("resize", () => { resize(); sizePlots(); });
resize();

// ----- the plots --------------------------------------------------------------------------------
const charts = {};
function makeChart(key, title, unit) {
  const box = $(key);
  const series = [{ label: "t [s]", value: (u, v) => (v == null ? "–" : v.toFixed(2)) }];
  for (const id of state.plot.ids) {
    series.push({ label: `UAV ${id}`, stroke: colour(id), width: 1.5, spanGaps: true,
                  value: (u, v) => (v == null ? "–" : v.toFixed(3)) });
  }
  const data = [state.plot.x, ...state.plot.ids.map((id) => state.plot.byId.get(id)[key])];
  if (charts[key]) charts[key].destroy();
  charts[key] = new uPlot({
    width: box.clientWidth || 480, height: 220, series,
    scales: { x: { time: false } },
    axes: [{ label: "t [s]" }, { label: unit, size: 60 }],
    legend: { live: false },  // the series' names and colours
    cursor: { drag: { x: true, y: false } },
  }, data, box);
  charts[key].fleetTitle = title;
}
function sizePlots() {
  for (const [key, chart] of Object.entries(charts)) chart.setSize({ width: $(key).clientWidth, height: 220 });
}

function addPlotRows(plot) {
  const p = state.plot;
  let newIds = false;
  for (let i = 0; i < plot.t.length; i += 1) {
    const id = plot.id[i];
    if (!p.byId.has(id)) {
      p.byId.set(id, { gamma: new Array(p.x.length).fill(null), gamma_dot: new Array(p.x.length).fill(null) });
      p.ids.push(id);
      p.ids.sort((a, b) => a - b);
      newIds = true;
    }
    const t = plot.t[i];
    let k = p.index.get(t);
    if (k === undefined) {
      if (p.x.length && t < p.x[p.x.length - 1]) continue;  // an older row (best effort: late)
      k = p.x.length;
      p.x.push(t);
      p.index.set(t, k);
      for (const s of p.byId.values()) { s.gamma.push(null); s.gamma_dot.push(null); }
    }
    const s = p.byId.get(id);
    s.gamma[k] = plot.gamma[i];
    s.gamma_dot[k] = plot.gamma_dot[i];
  }
  if (newIds || !charts.gamma) {
    if (!p.ids.length) return;
    makeChart("gamma", "γ", "γ [s]");
    makeChart("gamma_dot", "γ̇", "γ̇ [-]");
  } else if (plot.t.length) {
    for (const key of ["gamma", "gamma_dot"]) {
      charts[key].setData([p.x, ...p.ids.map((id) => p.byId.get(id)[key])]);
    }
  }
}

// ----- the frames -------------------------------------------------------------------------------
function onFrame(f) {
  const now = performance.now();
  if (state.firstFrameMs === null) state.firstFrameMs = now;
  state.frames += 1;
  state.arrivals.push(now);
  while (state.arrivals.length && now - state.arrivals[0] > 2000) state.arrivals.shift();
  state.t = f.t;
  state.mode = f.mode;
  state.finished = f.finished;
  $("title").textContent = f.title;
  const mode = $("mode");
  mode.textContent = f.mode === "replay" ? `REPLAY ${f.speed}×${f.finished ? " · ended" : ""}`
                                         : `LIVE${f.finished ? " · run ended" : ""}`;
  mode.className = `mode ${f.mode}`;
  $("time").textContent = f.t.toFixed(1);
  $("rate").textContent = `${(state.arrivals.length / 2).toFixed(1)} frames/s`;

  let fit = false;
  for (const v of f.vehicles) {
    let shown = state.vehicles.get(v.id);
    if (!shown) {
      shown = vehicleObject(v.id);
      state.vehicles.set(v.id, shown);
      fit = true;
    }
    shown.group.position.set(v.p[0], v.p[1], v.p[2]);
    shown.group.visible = true;
    shown.p = v.p;
    shown.alive = v.alive;
    addTrailPoint(shown, v.p);
  }
  const seen = new Set();
  for (const o of f.obstacles) {
    seen.add(o.id);
    let shown = state.obstacles.get(o.id);
    if (!shown) {
      shown = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 16),
                             new THREE.MeshStandardMaterial({ color: 0xd01818, transparent: true, opacity: 0.8 }));
      const tag = label(`obstacle ${o.id}`, "obstacle");
      tag.position.set(0, 0, 1.8);
      shown.add(tag);
      scene.add(shown);
      state.obstacles.set(o.id, shown);
    }
    shown.scale.setScalar(Math.max(o.r, 0.3));
    shown.children[0].position.set(0, 0, 1.8 / Math.max(o.r, 0.3));
    shown.position.set(o.p[0], o.p[1], o.p[2]);
  }
  for (const [id, shown] of state.obstacles) {
    if (!seen.has(id)) {
      scene.remove(shown);
      shown.children[0].element.remove();
      state.obstacles.delete(id);
    }
  }
  if (f.paths) {
    setPaths(state.paths, f.paths, false);
    setPaths(state.previous, f.previous_paths || [], true);
    fit = true;
  }
  if (f.plot) addPlotRows(f.plot);
  if (f.events && f.events.length) {
    // An event before the clock runs may come more than once (the recorder repeats recorder_ready).
    const key = (e) => `${e.t}|${e.source}|${e.event}|${e.detail}`;
    const known = new Set(state.events.filter((e) => e.t < 0).map(key));
    for (const e of f.events) {
      if (e.t < 0 && known.has(key(e))) continue;
      known.add(key(e));
      state.events.push(e);
    }
    const list = $("events");
    list.replaceChildren(...state.events.slice(-12).reverse().map((e) => {
      const li = document.createElement("li");
      li.textContent = `${e.t < 0 ? "  –  " : e.t.toFixed(1).padStart(6)} ${e.source} ${e.event}${e.detail ? ": " + e.detail : ""}`;
      li.title = li.textContent;
      return li;
    }));
  }
  if (fit) fitView();
  requestRender();
}

function reset() {
  // A new connection is a new cursor: the server sends everything again.
  for (const v of state.vehicles.values()) { v.count = 0; v.last = null; v.trail.setDrawRange(0, 0); }
  state.plot = { ids: [], x: [], byId: new Map(), index: new Map() };
  state.events = [];
}

function connect() {
  const socket = new WebSocket(`ws://${location.host}/`, "fleet-view");
  socket.onopen = () => {
    state.connected = true;
    reset();
    $("status").textContent = "connected";
    $("status").className = "";
  };
  socket.onmessage = (message) => {
    const frame = JSON.parse(message.data);
    if (frame.type !== "frame") return;
    onFrame(frame);
    // Drawn: the server sends the next frame only after this (a busy page gets fewer frames).
    requestAnimationFrame(() => { if (socket.readyState === WebSocket.OPEN) socket.send(`ack ${frame.seq}`); });
  };
  socket.onclose = () => {
    state.connected = false;
    $("status").textContent = "disconnected: retrying…";
    $("status").className = "off";
    setTimeout(connect, 1000);
  };
}
connect();

window.fleetView = {
  snapshot() {
    const vehicles = {};
    for (const [id, v] of state.vehicles) vehicles[id] = v.p;
    return {
      connected: state.connected, frames: state.frames, t: state.t, mode: state.mode, finished: state.finished,
      vehicles, webgl: renderer !== null, paths: state.paths.size, previousPaths: state.previous.size,
      obstacles: state.obstacles.size, events: state.events.length,
      plotPoints: charts.gamma ? charts.gamma.data[0].length : 0,
      plotSeries: charts.gamma ? charts.gamma.series.length - 1 : 0,
      framesPerSecond: state.arrivals.length / 2, firstFrameMs: state.firstFrameMs,
    };
  },
};
