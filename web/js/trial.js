// One trial: the trajectory plot with people and zones (scrub through time), metrics,
// facts and operator events, the selection timeline with annotated images and
// rationales, and the exports (read with the token, saved as files).

import { api, ApiError, blobUrl, download } from "./api.js";
import { COLORS, MapView } from "./map.js";
import { el, fmt, initSession, metricsList, report } from "./ui.js";

const $ = (id) => document.getElementById(id);
const id = Number.parseInt(new URLSearchParams(location.search).get("id") || "", 10);
const view = new MapView($("plot"), { maxHeight: 600 });

let trial = null;
let samples = [];
let selections = [];
let activeSelection = null;
let tracks = new Map();

function rebuildTracks() {
  tracks = new Map();
  for (const s of samples) {
    for (const p of s.people || []) {
      if (!tracks.has(p.id)) tracks.set(p.id, []);
      tracks.get(p.id).push(p.xy);
    }
  }
}

function sampleIndex() {
  return Math.min(samples.length - 1, Number($("scrub").value));
}

function draw() {
  view.begin();
  view.drawMap();
  const k = sampleIndex();
  const now = samples[k];
  if (now && now.zones) view.drawZones(now.zones);
  for (const points of tracks.values()) view.polyline(points, { color: "rgba(42, 111, 219, 0.35)", width: 1.5 });
  if (activeSelection) {
    const chosen = activeSelection.chosen;
    view.drawCandidates(
      activeSelection.candidates.map((points, index) => ({ index, label: index + 1, points })),
      { chosen, followed: null },
    );
  }
  const traj = samples.map((s) => [s.x, s.y]);
  view.polyline(traj, { color: COLORS.trajectory, width: 2.5 });
  for (const s of samples) {
    if (s.collision) view.circle(s.x, s.y, 6, { stroke: "#d0021b", width: 2, pixels: true });
  }
  if (view.map) view.drawGoal(view.map.goal);
  if (now) {
    view.drawPeople(now.people, { ids: true, velocity: true });
    view.drawRobot({ x: now.x, y: now.y, theta: now.theta }, view.map ? view.map.robot : undefined);
    $("scrub-time").textContent = `${fmt(now.t, 1)} s (sample ${now.seq}, ${now.status || "–"})`;
  } else {
    $("scrub-time").textContent = "no samples";
  }
}

view.onResize = draw;
$("scrub").addEventListener("input", draw);

function renderTrial() {
  document.title = `Etiquette · trial #${trial.id}`;
  $("title").textContent = `Trial #${trial.id}: ${trial.scenario} · ${trial.method}`;
  const badge = $("trial-status");
  badge.textContent = trial.status + (trial.outcome ? ` (${trial.outcome})` : "");
  badge.className = `badge ${trial.status === "running" ? "on" : trial.status === "completed" ? "" : "warn"}`;
  $("metrics").replaceChildren(metricsList(trial));
  const facts = [
    ["selector", trial.selector],
    ["seed", String(trial.seed)],
    ["duration", trial.duration == null ? "–" : `${fmt(trial.duration, 1)} s`],
    ["started", new Date(trial.started_at).toLocaleString()],
    ["ended", trial.ended_at ? new Date(trial.ended_at).toLocaleString() : "–"],
    ["samples", String(trial.samples)],
    ["selections", String(trial.selections)],
    ["notes", trial.notes || "–"],
  ];
  $("facts").replaceChildren(...facts.flatMap(([k, v]) => [el("dt", { text: k }), el("dd", { text: v })]));
  $("events").replaceChildren(
    ...(trial.events || []).map((e) =>
      el("li", { text: `${fmt(e.t, 1)} s · ${e.kind} by ${e.who}${payloadText(e.payload)}` }),
    ),
  );
  if (!(trial.events || []).length) $("events").append(el("li", { class: "muted", text: "none" }));
}

function payloadText(payload) {
  const parts = Object.entries(payload || {})
    .filter(([, v]) => v !== null && v !== undefined)
    .map(([k, v]) => `${k} ${Array.isArray(v) ? JSON.stringify(v) : v}`);
  return parts.length ? ` (${parts.join(", ")})` : "";
}

function nearestSample(t) {
  let best = 0;
  for (let i = 0; i < samples.length; i += 1) {
    if (Math.abs(samples[i].t - t) < Math.abs(samples[best].t - t)) best = i;
  }
  return best;
}

function renderTimeline() {
  $("selection-count").textContent = `${selections.length} choice${selections.length === 1 ? "" : "s"}`;
  const box = $("timeline");
  box.replaceChildren();
  if (!selections.length) {
    box.append(el("p", { class: "muted", text: "no path choices were made in this trial" }));
    return;
  }
  for (const s of selections) {
    const img = el("img", { alt: `annotated camera image of choice ${s.id}` });
    const caption = el("div", { class: "muted" });
    const card = el(
      "article",
      { class: "selection-card", "data-selection": String(s.id) },
      el("div", {}, img, caption),
      el(
        "div",
        {},
        el("div", { class: "head", text: `${fmt(s.t, 1)} s · Path ${s.chosen + 1} of ${s.candidates.length}` }),
        el("div", { class: "muted", text: `${s.selector} (${s.source}), ${fmt(s.latency, 2)} s` }),
        s.rationale ? el("p", { text: s.rationale }) : null,
        s.fallback_reason ? el("p", { class: "warn-text", text: `fallback: ${s.fallback_reason}` }) : null,
        s.descriptions.length ? el("ol", {}, ...s.descriptions.map((d) => el("li", { text: d }))) : null,
      ),
    );
    card.addEventListener("click", () => {
      activeSelection = activeSelection === s ? null : s;
      for (const c of box.children) c.classList.toggle("active", c === card && activeSelection === s);
      if (activeSelection && samples.length) $("scrub").value = String(nearestSample(s.t));
      draw();
    });
    box.append(card);
    if (s.image_hash) {
      loadImage(s.id, img, caption);
    } else {
      img.hidden = true;
      caption.textContent = "no image stored";
    }
  }
}

const imageQueue = [];
let imagesLoading = 0;

function loadImage(selectionId, img, caption) {
  imageQueue.push({ selectionId, img, caption });
  pumpImages();
}

function pumpImages() {
  while (imagesLoading < 3 && imageQueue.length) {
    const { selectionId, img, caption } = imageQueue.shift();
    imagesLoading += 1;
    blobUrl(`/api/selections/${selectionId}/image`, `image of choice ${selectionId}`)
      .then((url) => {
        img.src = url;
      })
      .catch((err) => {
        caption.textContent = err instanceof ApiError ? err.detail : String(err);
        if (!(err instanceof ApiError && err.status === 404)) report(err);
      })
      .finally(() => {
        imagesLoading -= 1;
        pumpImages();
      });
  }
}

async function loadAll(path, what, pageSize) {
  const out = [];
  for (let offset = 0; ; offset += pageSize) {
    const page = await api(`${path}?offset=${offset}&limit=${pageSize}`, { what });
    out.push(...page.data);
    if (out.length >= page.count || page.data.length === 0) return out;
  }
}

async function load(first) {
  trial = await api(`/api/trials/${id}`, { what: `trial #${id}` });
  renderTrial();
  if (first) {
    try {
      view.setMap(await api(`/api/console/map?scenario=${encodeURIComponent(trial.scenario)}`, { what: "map" }));
    } catch (err) {
      report(err);
    }
  }
  const atEnd = Number($("scrub").value) >= samples.length - 1;
  samples = await loadAll(`/api/trials/${id}/samples`, "trajectory samples", 10000);
  rebuildTracks();
  $("scrub").max = String(Math.max(0, samples.length - 1));
  if (first || atEnd) $("scrub").value = String(Math.max(0, samples.length - 1));
  const before = selections.length;
  selections = await loadAll(`/api/trials/${id}/selections`, "selections", 1000);
  if (first || selections.length !== before) renderTimeline();
  draw();
}

$("export-jsonl").addEventListener("click", () =>
  download(`/api/trials/${id}/export.jsonl`, `trial-${id}.jsonl`, "export JSONL").catch((err) => report(err)),
);
$("export-csv").addEventListener("click", () =>
  download(`/api/trials/${id}/export.csv`, `trial-${id}.csv`, "export CSV").catch((err) => report(err)),
);

async function start() {
  await initSession();
  if (!Number.isFinite(id) || id < 1) {
    report(new Error("no trial id in the address (trial.html?id=N)"), "trial");
    return;
  }
  try {
    await load(true);
  } catch (err) {
    report(err);
    return;
  }
  // a running trial is followed until it ends
  const timer = setInterval(async () => {
    if (!trial || trial.status !== "running") {
      clearInterval(timer);
      return;
    }
    try {
      await load(false);
    } catch (err) {
      report(err);
    }
  }, 2000);
}

start();
