// The live view: the map with everything the stack sees, the camera, the selector's
// answer with override buttons, trial controls, running metrics, e-stop, manual driving.

import { api, ApiError, getToken, wsUrl } from "./api.js";
import { ManualPad } from "./manual.js";
import { MapView } from "./map.js";
import { act, el, fmt, initSession, metricsList, notify, report, session, writing } from "./ui.js";

const $ = (id) => document.getElementById(id);

const view = new MapView($("map"));
let latest = null;
let mapScenario = null;
let mapLoading = null;
let drawQueued = false;
let clickMark = null; // {xy, ok, until}
let lastTrial = null;
let finalShown = null; // the trial whose final metrics are shown

// ------------------------------------------------------------------ live stream

let socket = null;
let retry = 1000;
let lastFrameAt = 0;

function connectLive() {
  if (socket) {
    socket.onclose = null;
    socket.close();
  }
  const status = $("live-status");
  status.textContent = "connecting…";
  status.className = "badge off";
  const ws = new WebSocket(wsUrl("/api/live"));
  socket = ws;
  ws.onopen = () => {
    retry = 1000;
    status.textContent = "live";
    status.className = "badge on";
  };
  ws.onmessage = (event) => {
    let frame;
    try {
      frame = JSON.parse(event.data);
    } catch (err) {
      report(err, "live stream: unreadable frame");
      return;
    }
    if (frame.type === "error") {
      report(new ApiError(frame.status || 0, frame.detail || "refused", "live stream"));
      return;
    }
    latest = frame;
    lastFrameAt = performance.now();
    queueDraw();
  };
  ws.onclose = (event) => {
    if (socket !== ws) return;
    status.textContent = "disconnected";
    status.className = "badge off";
    const refused = event.code === 4401 || event.code === 4403;
    if (!refused) notify(`live stream closed (code ${event.code}); reconnecting`, "warn");
    retry = refused ? 10_000 : Math.min(retry * 2, 8000);
    setTimeout(() => {
      if (socket === ws) connectLive();
    }, retry);
  };
}

setInterval(() => {
  if (socket && socket.readyState === WebSocket.OPEN && lastFrameAt) {
    const stale = performance.now() - lastFrameAt > 3000;
    $("live-status").textContent = stale ? "no frames" : "live";
    $("live-status").className = stale ? "badge warn" : "badge on";
  }
}, 1000);

// ------------------------------------------------------------------ map

async function loadMap(scenario) {
  if (mapLoading === scenario) return;
  mapLoading = scenario;
  try {
    const world = await api(`/api/console/map?scenario=${encodeURIComponent(scenario)}`, {
      what: "map",
    });
    view.setMap(world);
    mapScenario = scenario;
    queueDraw();
  } catch (err) {
    report(err);
    setTimeout(() => {
      if (mapLoading === scenario) mapLoading = null;
    }, 3000);
  }
}

// The chosen candidate's index in the set on screen: a choice's index means the set it was
// made on (its plan stamp), so after a replan no candidate on screen is "the chosen one".
function chosenIndex(s) {
  const sel = s.selection;
  if (!sel) return null;
  if (sel.plan_stamp == null || s.plan_stamp == null) return sel.index;
  return Math.abs(sel.plan_stamp - s.plan_stamp) < 1e-3 ? sel.index : null;
}

const MIN_DRAW_INTERVAL = 66; // [ms] at most ~15 redraws a second, however fast the ticks come
let lastDraw = 0;

function queueDraw() {
  if (drawQueued) return;
  drawQueued = true;
  const wait = Math.max(0, lastDraw + MIN_DRAW_INTERVAL - performance.now());
  setTimeout(() => {
    requestAnimationFrame(() => {
      drawQueued = false;
      lastDraw = performance.now();
      draw();
    });
  }, wait);
}

view.onResize = queueDraw;

function draw() {
  const s = latest;
  if (s && s.scenario && s.scenario !== mapScenario) loadMap(s.scenario);
  view.begin();
  view.drawMap();
  if (!s) return;
  view.drawZones(s.zones);
  view.drawPredictions(s.predictions);
  const chosen = chosenIndex(s);
  view.drawCandidates(s.candidates, { chosen, followed: s.followed, reference: s.reference });
  if (s.subgoal) view.circle(s.subgoal[0], s.subgoal[1], 3, { fill: "#10a050", pixels: true });
  view.drawGoal(s.goal);
  view.drawPeople(s.people);
  view.drawRobot(s.robot, view.map ? view.map.robot : undefined);
  if (clickMark && performance.now() < clickMark.until) {
    const [x, y] = clickMark.xy;
    const color = clickMark.ok === false ? "#d0021b" : "#7d3c98";
    view.circle(x, y, 7, { stroke: color, width: 2, pixels: true });
    if (clickMark.ok === false) view.label(x, y, "refused", { color, dy: 16, bg: "#fff" });
  }
  updatePanels(s);
}

// ------------------------------------------------------------------ panels

let shownPlan = null; // plan stamp of the candidates on screen
let rationaleKey = "";

function updatePanels(s) {
  const r = s.robot || {};
  $("readout-robot").textContent =
    `robot x ${fmt(r.x)} m, y ${fmt(r.y)} m, θ ${fmt(((r.theta || 0) * 180) / Math.PI, 0)}°`;
  $("readout-command").textContent = `command v ${fmt(s.command?.v)} m/s, ω ${fmt(s.command?.w)} rad/s`;
  $("readout-goal").textContent = s.goal
    ? `goal (${fmt(s.goal[0])}, ${fmt(s.goal[1])}), ${fmt(Math.hypot(s.goal[0] - r.x, s.goal[1] - r.y))} m away`
    : "no goal";
  $("readout-tick").textContent = `tick ${s.seq}, t ${fmt(s.stamp, 1)} s`;
  $("readout-robot").dataset.x = r.x;
  $("readout-robot").dataset.y = r.y;

  $("mode-badge").textContent = `${s.mode} mode`;
  $("mode-badge").className = `badge ${s.mode === "manual" ? "warn" : ""}`;
  const state = $("state-badge");
  state.textContent = s.status + (s.error ? `: ${s.error}` : "");
  state.className = `badge ${s.status === "estop" ? "danger" : s.status === "no_path" ? "warn" : ""}`;
  document.body.classList.toggle("estopped", Boolean(s.estop));
  $("estop-state").textContent = s.estop
    ? "E-STOPPED: goals are refused until resumed"
    : s.paused
      ? "paused"
      : `${s.scenario} · ${s.selector} selector${s.override ? " · operator override" : ""}`;

  // the selector's answer
  const sel = s.selection;
  const key = sel ? `${sel.stamp}|${sel.index}|${sel.source}` : "";
  if (key !== rationaleKey) {
    rationaleKey = key;
    const box = $("rationale");
    box.replaceChildren();
    if (!sel) {
      box.textContent = "no selection yet";
      box.className = "rationale muted";
    } else {
      box.className = "rationale";
      box.append(
        el("div", { class: "choice" },
          el("strong", { text: `Path ${sel.label}` }),
          ` chosen by ${sel.selector}${sel.source !== sel.selector ? ` (${sel.source})` : ""} in ${fmt(sel.latency, 2)} s`),
      );
      if (sel.rationale) box.append(el("p", { class: "reason", text: sel.rationale }));
      if (sel.fallback_reason) box.append(el("p", { class: "warn-text", text: `fallback: ${sel.fallback_reason}` }));
      if (sel.descriptions && sel.descriptions.length) {
        const ol = el("ol", { class: "descriptions" });
        for (const d of sel.descriptions) ol.append(el("li", { text: d }));
        box.append(ol);
      }
    }
  }

  // One override button per candidate. The buttons stay in place across replans (only the
  // count changes them), so a click is never lost to a re-render; a click names the
  // candidate set on screen (its plan stamp), so "path 2" means the path 2 the operator
  // saw even if the robot replanned before the click reached the server.
  const box = $("overrides");
  const cands = s.candidates || [];
  shownPlan = s.plan_stamp ?? null;
  const buttons = [...box.querySelectorAll("button.override")];
  const chosen = chosenIndex(s);
  for (let k = buttons.length; k < cands.length; k++) {
    const b = writing(el("button", { type: "button", class: "override", onclick: () => override(b) }));
    box.append(b);
    buttons.push(b);
  }
  for (const b of buttons.splice(cands.length)) b.remove();
  cands.forEach((c, k) => {
    const b = buttons[k];
    const index = String(c.index);
    if (b.dataset.index !== index) {
      b.dataset.index = index;
      b.textContent = `Path ${c.label}`;
    }
    b.title = `follow path ${c.label} (${fmt(c.length, 1)} m)`;
    b.classList.toggle("chosen", chosen === c.index);
    b.classList.toggle("followed", s.followed === c.index);
  });
  const none = box.querySelector(".none");
  if (!cands.length && !none) box.append(el("span", { class: "muted none", text: "no candidates" }));
  else if (cands.length && none) none.remove();
  $("release").classList.toggle("active", Boolean(s.override));

  // trial and metrics
  const info = $("trial-info");
  const metrics = $("metrics");
  if (s.trial) {
    lastTrial = s.trial.id;
    finalShown = null;
    info.replaceChildren(
      el("span", { text: `trial #${s.trial.id} (${s.trial.method}) running, t ${fmt(s.trial.t, 1)} s · ` }),
      el("a", { href: `trial.html?id=${s.trial.id}`, text: "details" }),
    );
    info.className = "";
    metrics.replaceChildren(metricsList(s.trial.metrics));
  } else if (lastTrial && finalShown !== lastTrial) {
    finalShown = lastTrial;
    const id = lastTrial;
    info.replaceChildren(
      el("span", { text: `no trial running · last: ` }),
      el("a", { href: `trial.html?id=${id}`, text: `trial #${id}` }),
    );
    info.className = "muted";
    showFinal(id, info, metrics, 0);
  }
  pad.showMode(s.mode, s.manual_clients);
}

// The stored record has the final metrics (computed from the whole log). The nav loop's
// writer stores them a moment after the live state says the trial ended; until then the
// record still says "running", so ask again (a few times, a quarter second apart).
function showFinal(id, info, metrics, attempt) {
  api(`/api/trials/${id}`, { what: `trial #${id}` })
    .then((t) => {
      if (finalShown !== id) return;
      if (t.status === "running" && attempt < 40) {
        setTimeout(() => showFinal(id, info, metrics, attempt + 1), 250);
        return;
      }
      info.append(el("span", { text: ` · ${t.status}${t.outcome ? ` (${t.outcome})` : ""}, final metrics:` }));
      metrics.replaceChildren(metricsList(t));
    })
    .catch((err) => report(err));
}

// ------------------------------------------------------------------ actions

$("map").addEventListener("click", async (event) => {
  const [x, y] = view.eventToWorld(event);
  const goal = { x: Math.round(x * 100) / 100, y: Math.round(y * 100) / 100 };
  if (!session.canWrite) {
    notify("read-only: sign in with the operator token to set goals", "warn");
    return;
  }
  clickMark = { xy: [goal.x, goal.y], ok: null, until: performance.now() + 4000 };
  queueDraw();
  try {
    await api("/api/goals", { method: "POST", body: goal, what: "set goal" });
    clickMark.ok = true;
    notify(`goal set to (${goal.x}, ${goal.y})`, "ok");
  } catch (err) {
    clickMark.ok = false;
    report(err);
  }
  queueDraw();
});

async function override(button) {
  const index = Number(button.dataset.index);
  const label = index + 1;
  const body = shownPlan === null ? { index } : { index, plan_stamp: shownPlan };
  await act(
    `override to path ${label}`,
    () => api("/api/selections/override", { method: "POST", body, what: `override to path ${label}` }),
    (r) => `following path ${r.label} (operator)`,
  );
}

$("release").addEventListener("click", () =>
  act("release", () => api("/api/selections/release", { method: "POST", what: "release" }), "choice given back to the selector"),
);

async function estop() {
  await act("e-stop", () => api("/api/safety/estop", { method: "POST", what: "e-stop" }), "E-STOP: the robot is stopped");
}
$("estop").addEventListener("click", estop);
$("resume").addEventListener("click", () =>
  act("resume", () => api("/api/safety/resume", { method: "POST", what: "resume" }), "resumed"),
);
document.addEventListener("keydown", (event) => {
  if (event.key === "Escape" && session.canWrite) {
    event.preventDefault();
    estop();
  }
});

function trialBody() {
  const selector = $("selector").value;
  const seed = Number.parseInt($("seed").value || "0", 10);
  return {
    scenario: $("scenario").value,
    selector,
    method: $("method").value.trim() || selector,
    seed: Number.isFinite(seed) ? seed : 0,
  };
}

$("trial-form").addEventListener("submit", async (event) => {
  event.preventDefault();
  const body = trialBody();
  await act(
    "start trial",
    () => api("/api/trials", { method: "POST", body, what: "start trial" }),
    (t) => `trial #${t.id} started: ${t.scenario}, ${t.method}, seed ${t.seed}`,
  );
});

$("stop-trial").addEventListener("click", async () => {
  const id = latest && latest.trial ? latest.trial.id : null;
  if (id == null) {
    notify("stop trial: no trial is running", "warn");
    return;
  }
  await act(
    "stop trial",
    () => api(`/api/trials/${id}/stop`, { method: "POST", what: `stop trial #${id}` }),
    (t) => `trial #${t.id} stopped: NT ${fmt(t.nt, 1)} s, ${t.outcome || t.status}`,
  );
});

$("load-scenario").addEventListener("click", async () => {
  const { scenario, selector, seed } = trialBody();
  await act(
    "load scenario",
    () => api("/api/scenarios/load", { method: "POST", body: { scenario, selector, seed }, what: "load scenario" }),
    (r) => `loaded ${r.scenario} (${r.selector}, seed ${r.seed})`,
  );
});

// ------------------------------------------------------------------ camera

let cameraVersion = null;
let cameraUrl = null;
let cameraBusy = false;

async function refreshCamera() {
  if (cameraBusy || document.hidden) return;
  cameraBusy = true;
  const caption = $("camera-caption");
  try {
    const response = await api("/api/camera/latest.jpg", { raw: true, what: "camera image" });
    const version = response.headers.get("X-Image-Version");
    if (version !== cameraVersion) {
      cameraVersion = version;
      const url = URL.createObjectURL(await response.blob());
      $("camera").src = url;
      if (cameraUrl) URL.revokeObjectURL(cameraUrl);
      cameraUrl = url;
    }
    caption.textContent = `image ${version} · ${new Date().toLocaleTimeString()}`;
    caption.className = "muted";
  } catch (err) {
    if (err instanceof ApiError && err.status === 404) {
      caption.textContent = `camera: ${err.detail}`;
      caption.className = "muted";
    } else {
      caption.textContent = err instanceof ApiError ? err.words : String(err);
      caption.className = "error-text";
      report(err, "camera image");
    }
  } finally {
    cameraBusy = false;
  }
}

// ------------------------------------------------------------------ start

const pad = new ManualPad({
  modeButton: $("drive-mode"),
  pad: $("pad"),
  status: $("drive-status"),
  speed: $("drive-speed"),
  speedValue: $("drive-speed-value"),
});

async function start() {
  await initSession();
  const cfg = session.config;
  if (cfg) {
    pad.configure(cfg);
    if (cfg.viser_port) {
      const link = $("viser-link");
      link.href = `${location.protocol}//${location.hostname}:${cfg.viser_port}/`;
      link.hidden = false;
    } else {
      $("viser-none").hidden = false;
    }
  }
  // the trial form is filled in one step (options and the loaded scenario and selector),
  // so that nothing overwrites what the operator picks afterwards
  const [scenarios, state] = await Promise.all([
    api("/api/scenarios", { what: "scenarios" }).catch((err) => {
      report(err);
      return [];
    }),
    api("/api/state", { what: "state" }).catch((err) => {
      report(err);
      return null;
    }),
  ]);
  $("scenario").replaceChildren(
    ...scenarios.map((sc) => el("option", { value: sc.name, text: sc.name, title: sc.description })),
  );
  $("selector").replaceChildren(...(cfg ? cfg.selectors : []).map((n) => el("option", { value: n, text: n })));
  if (state) {
    latest = latest || state;
    if (state.scenario) $("scenario").value = state.scenario;
    if (state.selector) $("selector").value = state.selector;
    queueDraw();
  }
  $("trial-form").dataset.ready = "";
  session.listeners.push(() => {
    pad.onSession(session);
    if (socket && socket.readyState !== WebSocket.OPEN) connectLive();
  });
  pad.onSession(session);
  connectLive();
  refreshCamera();
  setInterval(refreshCamera, 1000);
}

window.etiquette = { latest: () => latest, view, token: getToken };
start();
