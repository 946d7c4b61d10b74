// What every page shares: the message area (errors in words, never swallowed), the
// sign-in bar with the operator token, and the read-only state of writing controls.

import { api, ApiError, getToken, setToken } from "./api.js";

const MAX_MESSAGES = 8;

/** The words for any error: an ApiError says what failed and the server's reason. */
export function errorWords(err, context) {
  if (err instanceof ApiError) return err.words;
  const text = err && err.message ? err.message : String(err);
  return context ? `${context}: ${text}` : text;
}

/** Show a message in the page's message area; kind: error, warn, info, ok. */
export function notify(text, kind = "error") {
  const box = document.getElementById("messages");
  if (!box) {
    console.warn(text);
    return;
  }
  const first = box.firstElementChild;
  if (first && first.dataset.text === text) {
    const n = Number(first.dataset.count || 1) + 1;
    first.dataset.count = String(n);
    first.querySelector(".count").textContent = ` (×${n})`;
    first.querySelector("time").textContent = new Date().toLocaleTimeString();
    return;
  }
  const item = document.createElement("div");
  item.className = `msg ${kind}`;
  item.dataset.text = text;
  item.setAttribute("role", kind === "error" ? "alert" : "status");
  const time = document.createElement("time");
  time.textContent = new Date().toLocaleTimeString();
  const body = document.createElement("span");
  body.className = "text";
  body.textContent = text;
  const count = document.createElement("span");
  count.className = "count";
  const close = document.createElement("button");
  close.type = "button";
  close.className = "dismiss";
  close.title = "dismiss";
  close.textContent = "×";
  close.addEventListener("click", () => item.remove());
  item.append(time, body, count, close);
  box.prepend(item);
  while (box.children.length > MAX_MESSAGES) box.lastElementChild.remove();
  if (kind === "info" || kind === "ok") setTimeout(() => item.remove(), 8000);
}

/** Report an error in the message area (and return its words). */
export function report(err, context) {
  const words = errorWords(err, context);
  notify(words, "error");
  return words;
}

/** Run an API action from a control: errors are reported, success optionally noted. */
export async function act(what, fn, okText) {
  try {
    const result = await fn();
    if (okText) notify(typeof okText === "function" ? okText(result) : okText, "ok");
    return result;
  } catch (err) {
    report(err, what);
    return undefined;
  }
}

window.addEventListener("unhandledrejection", (event) => {
  notify(errorWords(event.reason, "unexpected error"), "error");
});

// ---------------------------------------------------------------- session

export const session = {
  config: null,
  operator: null,
  canWrite: false,
  listeners: [],
};

/** Mark a control as writing: disabled while this client may not write. */
export function writing(el) {
  el.dataset.write = "";
  el.disabled = !session.canWrite;
  return el;
}

function applyWriteState() {
  document.body.classList.toggle("readonly", !session.canWrite);
  for (const el of document.querySelectorAll("[data-write]")) el.disabled = !session.canWrite;
  const status = document.getElementById("session-status");
  const signout = document.getElementById("signout");
  const form = document.getElementById("signin");
  const signedIn = Boolean(getToken()) && session.canWrite;
  if (status) {
    if (signedIn) status.textContent = `signed in as ${session.operator}`;
    else if (session.canWrite) status.textContent = "local operator (no token needed)";
    else status.textContent = "read-only: sign in to control";
    status.className = session.canWrite ? "write" : "readonly";
  }
  if (signout) signout.hidden = !getToken();
  const noTokenNeeded = session.config && !session.config.token_required && session.canWrite;
  if (form) form.hidden = signedIn || Boolean(noTokenNeeded);
  for (const fn of session.listeners) fn(session);
}

async function checkSession() {
  session.canWrite = false;
  session.operator = null;
  if (getToken()) {
    try {
      const me = await api("/api/console/session", { what: "sign-in" });
      session.operator = me.operator;
      session.canWrite = Boolean(me.write);
    } catch (err) {
      // a refused stored token is dropped (the server's token changed, or it has none)
      if (err instanceof ApiError && (err.status === 401 || err.status === 403)) setToken(null);
      report(err);
    }
  }
  if (!getToken() && session.config && !session.config.token_required) {
    try {
      const me = await api("/api/console/session", { what: "session", token: null });
      session.operator = me.operator;
      session.canWrite = Boolean(me.write);
    } catch (err) {
      report(err);
    }
  }
  applyWriteState();
}

/** Load the console settings and the session; wire the sign-in bar. */
export async function initSession() {
  const form = document.getElementById("signin");
  if (form) {
    form.addEventListener("submit", async (event) => {
      event.preventDefault();
      const input = form.querySelector("input");
      const token = input.value.trim();
      if (!token) {
        notify("sign-in: enter the operator token", "warn");
        return;
      }
      try {
        const me = await api("/api/console/session", { what: "sign-in", token });
        setToken(token);
        input.value = "";
        notify(`signed in as ${me.operator}`, "ok");
      } catch (err) {
        report(err);
      }
      await checkSession();
    });
  }
  const signout = document.getElementById("signout");
  if (signout) {
    signout.addEventListener("click", async () => {
      setToken(null);
      notify("signed out", "info");
      await checkSession();
    });
  }
  try {
    session.config = await api("/api/console/config", { what: "console settings" });
  } catch (err) {
    report(err);
  }
  await checkSession();
  return session;
}

// ---------------------------------------------------------------- formatting

export function fmt(value, digits = 2, unit = "") {
  if (value === null || value === undefined || value === "") return "–";
  if (typeof value === "boolean") return value ? "yes" : "no";
  if (typeof value === "number") {
    if (!Number.isFinite(value)) return String(value);
    return `${value.toFixed(digits)}${unit}`;
  }
  return String(value);
}

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "class") node.className = v;
    else if (k === "text") node.textContent = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else if (k in node && typeof v !== "string") node[k] = v;
    else node.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c !== null && c !== undefined) node.append(c);
  return node;
}

export const METRICS = [
  ["nt", "NT", "s", 1],
  ["psv", "PSV", "s", 1],
  ["tfp", "TFP", "s", 1],
  ["sit", "SIT", "s", 1],
  ["max_sir", "Max SIR", "%", 1],
  ["success", "success", "", 0],
  ["collisions", "collisions", "", 0],
  ["path_length", "path", "m", 1],
  ["min_gap", "min gap", "m", 2],
];

/** A definition list of the trial metrics. */
export function metricsList(metrics) {
  const dl = el("dl", { class: "metrics" });
  for (const [key, label, unit, digits] of METRICS) {
    let v = metrics ? metrics[key] : null;
    if (key === "min_gap" && typeof v === "number" && v >= 1000) v = "nobody";
    const text = typeof v === "number" && key === "collisions" ? String(v) : fmt(v, digits);
    dl.append(
      el("dt", { text: label }),
      el("dd", { text: text + (unit && typeof v === "number" ? ` ${unit}` : ""), "data-metric": key }),
    );
  }
  return dl;
}
