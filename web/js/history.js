// Trial history: every trial with its metrics, filtered by scenario and method
// (GET /api/trials?scenario&method), sorted by any column (a click on its header).

import { api } from "./api.js";
import { el, fmt, initSession, report } from "./ui.js";

const $ = (id) => document.getElementById(id);
const PAGE = 1000;

let rows = [];
let sortKey = "id";
let sortDir = -1; // newest first
const methods = new Set();

function params() {
  const q = new URLSearchParams({ limit: String(PAGE) });
  const scenario = $("filter-scenario").value;
  const method = $("filter-method").value;
  if (scenario) q.set("scenario", scenario);
  if (method) q.set("method", method);
  return q;
}

function syncUrl() {
  const q = new URLSearchParams();
  if ($("filter-scenario").value) q.set("scenario", $("filter-scenario").value);
  if ($("filter-method").value) q.set("method", $("filter-method").value);
  history.replaceState(null, "", q.toString() ? `?${q}` : location.pathname);
}

async function load() {
  try {
    const all = [];
    let count = 0;
    for (let offset = 0; ; offset += PAGE) {
      const q = params();
      q.set("offset", String(offset));
      const page = await api(`/api/trials?${q}`, { what: "trial list" });
      all.push(...page.data);
      count = page.count;
      if (all.length >= count || page.data.length === 0) break;
    }
    rows = all;
    $("count").textContent = `${count} trial${count === 1 ? "" : "s"}`;
    for (const t of rows) methods.add(t.method);
    fillMethods();
    render();
  } catch (err) {
    report(err);
  }
}

function fillMethods() {
  const select = $("filter-method");
  const current = select.value;
  const known = new Set([...select.options].map((o) => o.value));
  for (const m of [...methods].sort()) {
    if (!known.has(m)) select.append(el("option", { value: m, text: m }));
  }
  select.value = current;
}

function value(trial, key) {
  const v = trial[key];
  if (key === "success") return v == null ? null : v ? 1 : 0;
  return v;
}

function compare(a, b) {
  const va = value(a, sortKey);
  const vb = value(b, sortKey);
  if (va == null && vb == null) return a.id - b.id;
  if (va == null) return 1; // missing values last either way
  if (vb == null) return -1;
  const c = typeof va === "number" && typeof vb === "number" ? va - vb : String(va).localeCompare(String(vb));
  return c === 0 ? sortDir * (a.id - b.id) : sortDir * c;
}

function cell(text, cls) {
  return el("td", { class: cls, text });
}

function render() {
  for (const th of document.querySelectorAll("#trials th")) {
    th.setAttribute("aria-sort", th.dataset.key === sortKey ? (sortDir > 0 ? "ascending" : "descending") : "none");
  }
  const sorted = [...rows].sort(compare);
  const body = document.querySelector("#trials tbody");
  body.replaceChildren(
    ...sorted.map((t) =>
      el(
        "tr",
        { "data-id": String(t.id) },
        el("td", {}, el("a", { href: `trial.html?id=${t.id}`, text: String(t.id) })),
        cell(new Date(t.started_at).toLocaleString(), "text"),
        cell(t.scenario, "text"),
        cell(t.method, "text"),
        cell(t.selector, "text"),
        cell(String(t.seed)),
        cell(t.status, `text status-${t.status}`),
        cell(fmt(t.nt, 1)),
        cell(fmt(t.psv, 1)),
        cell(fmt(t.tfp, 1)),
        cell(fmt(t.sit, 1)),
        cell(fmt(t.max_sir, 1)),
        cell(t.success == null ? "–" : t.success ? "yes" : "no", t.success === false ? "bad" : ""),
        cell(t.collisions == null ? "–" : String(t.collisions), t.collisions ? "bad" : ""),
        cell(fmt(t.path_length, 1)),
      ),
    ),
  );
  $("empty").hidden = sorted.length > 0;
}

for (const th of document.querySelectorAll("#trials th")) {
  th.tabIndex = 0;
  const sort = () => {
    if (sortKey === th.dataset.key) sortDir = -sortDir;
    else {
      sortKey = th.dataset.key;
      sortDir = th.dataset.type === "number" ? -1 : 1;
    }
    render();
  };
  th.addEventListener("click", sort);
  th.addEventListener("keydown", (e) => {
    if (e.key === "Enter" || e.key === " ") {
      e.preventDefault();
      sort();
    }
  });
}

for (const id of ["filter-scenario", "filter-method"]) {
  $(id).addEventListener("change", () => {
    syncUrl();
    load();
  });
}
$("refresh").addEventListener("click", load);
setInterval(() => {
  if ($("auto-refresh").checked && !document.hidden) load();
}, 5000);

async function start() {
  await initSession();
  const q = new URLSearchParams(location.search);
  try {
    const scenarios = await api("/api/scenarios", { what: "scenarios" });
    $("filter-scenario").append(...scenarios.map((s) => el("option", { value: s.name, text: s.name })));
  } catch (err) {
    report(err);
  }
  if (q.get("method")) {
    methods.add(q.get("method"));
    fillMethods();
    $("filter-method").value = q.get("method");
  }
  if (q.get("scenario")) $("filter-scenario").value = q.get("scenario");
  await load();
}

start();
