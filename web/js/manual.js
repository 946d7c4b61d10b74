// Manual driving over WS /api/safety/manual with the dead-man rule: while a key or pad
// button is held, the velocity is re-sent well inside the dead-man time; letting go sends
// a zero command once and then nothing, so the robot stops even if that message is lost.

import { api, ApiError, wsUrl } from "./api.js";
import { notify, report } from "./ui.js";

const KEYS = {
  w: "forward",
  arrowup: "forward",
  s: "back",
  arrowdown: "back",
  a: "left",
  arrowleft: "left",
  d: "right",
  arrowright: "right",
};

export class ManualPad {
  constructor({ modeButton, pad, status, speed, speedValue }) {
    this.modeButton = modeButton;
    this.pad = pad;
    this.statusEl = status;
    this.speed = speed;
    this.speedValue = speedValue;
    this.maxSpeed = 0.8;
    this.maxYaw = 1.0;
    this.deadman = 0.5;
    this.wanted = false; // the operator asked for manual control
    this.ready = false;
    this.socket = null;
    this.held = new Set();
    this.timer = null;
    this.canWrite = false;
    this.mode = "auto";
    this.sent = 0;

    modeButton.addEventListener("click", () => (this.wanted ? this.disable() : this.enable()));
    speed.addEventListener("input", () => {
      speedValue.textContent = Number(speed.value).toFixed(2);
      if (this.held.size) this.send();
    });
    for (const b of pad.querySelectorAll("button[data-dir]")) {
      const dir = b.dataset.dir;
      b.addEventListener("pointerdown", (e) => {
        e.preventDefault();
        if (dir === "stop") this.releaseAll();
        else {
          b.setPointerCapture(e.pointerId);
          this.press(dir);
        }
      });
      const up = () => this.release(dir);
      b.addEventListener("pointerup", up);
      b.addEventListener("pointercancel", up);
      b.addEventListener("lostpointercapture", up);
    }
    document.addEventListener("keydown", (e) => this.onKey(e, true));
    document.addEventListener("keyup", (e) => this.onKey(e, false));
    window.addEventListener("blur", () => this.releaseAll());
    document.addEventListener("visibilitychange", () => {
      if (document.hidden) this.releaseAll();
    });
    this.render();
  }

  configure(cfg) {
    this.maxSpeed = cfg.max_speed;
    this.maxYaw = cfg.max_yaw_rate;
    this.deadman = cfg.deadman;
    this.speed.max = String(cfg.max_speed);
    if (Number(this.speed.value) > cfg.max_speed) this.speed.value = String(cfg.max_speed);
    this.speedValue.textContent = Number(this.speed.value).toFixed(2);
  }

  onSession(session) {
    this.canWrite = session.canWrite;
    if (!this.canWrite && this.wanted) this.disable({ quiet: true });
    this.render();
  }

  showMode(mode, clients) {
    if (mode === this.mode && clients === this.clients) return;
    this.mode = mode;
    this.clients = clients;
    this.render();
  }

  onKey(event, down) {
    const target = event.target;
    if (target && ["INPUT", "SELECT", "TEXTAREA"].includes(target.tagName) && target.type !== "range") return;
    const key = event.key.toLowerCase();
    if (key === " " && this.ready) {
      event.preventDefault();
      if (down) this.releaseAll();
      return;
    }
    const dir = KEYS[key];
    if (!dir) return;
    if (!this.ready) return;
    event.preventDefault();
    if (down) {
      if (!event.repeat) this.press(dir);
    } else this.release(dir);
  }

  async enable() {
    if (!this.canWrite) {
      notify("manual driving: sign in with the operator token first", "warn");
      return;
    }
    this.wanted = true;
    this.render("switching to manual mode…");
    try {
      await api("/api/safety/mode", { method: "POST", body: { mode: "manual" }, what: "manual mode" });
    } catch (err) {
      this.wanted = false;
      report(err);
      this.render();
      return;
    }
    this.open();
  }

  open() {
    const ws = new WebSocket(wsUrl("/api/safety/manual"));
    this.socket = ws;
    ws.onmessage = (event) => {
      let msg;
      try {
        msg = JSON.parse(event.data);
      } catch (err) {
        report(err, "manual driving: unreadable message");
        return;
      }
      if (msg.type === "ready") {
        this.ready = true;
        if (msg.deadman) this.deadman = msg.deadman;
        this.render();
      } else if (msg.type === "error") {
        report(new ApiError(msg.status || 0, msg.detail || "refused", "manual driving"));
      }
    };
    ws.onclose = (event) => {
      if (this.socket !== ws) return;
      this.socket = null;
      this.ready = false;
      this.stopTimer();
      this.held.clear();
      if (this.wanted) {
        this.wanted = false;
        notify(`manual driving: connection closed (code ${event.code}${event.reason ? `: ${event.reason}` : ""}); the robot stops`, "warn");
      }
      this.render();
    };
  }

  async disable({ quiet = false } = {}) {
    this.releaseAll();
    this.wanted = false;
    this.ready = false;
    const ws = this.socket;
    this.socket = null;
    if (ws) ws.close(1000, "operator left manual mode");
    this.render();
    if (quiet) return;
    try {
      await api("/api/safety/mode", { method: "POST", body: { mode: "auto" }, what: "auto mode" });
      notify("back in auto mode", "info");
    } catch (err) {
      report(err);
    }
  }

  press(dir) {
    if (!this.ready) {
      notify("manual driving: take manual control first", "warn");
      return;
    }
    this.held.add(dir);
    this.send();
    if (!this.timer) {
      const period = Math.max(50, Math.min(200, (this.deadman * 1000) / 4));
      this.timer = setInterval(() => this.send(), period);
    }
    this.render();
  }

  release(dir) {
    if (!this.held.delete(dir)) return;
    if (this.held.size) this.send();
    else this.stopNow();
    this.render();
  }

  releaseAll() {
    const had = this.held.size > 0;
    this.held.clear();
    if (had || this.ready) this.stopNow();
    this.render();
  }

  stopNow() {
    this.stopTimer();
    this.transmit(0, 0);
  }

  stopTimer() {
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
  }

  velocity() {
    const v = Math.min(Number(this.speed.value), this.maxSpeed);
    const w = Math.min(this.maxYaw * 0.8, this.maxYaw);
    let lin = 0;
    let ang = 0;
    if (this.held.has("forward")) lin += v;
    if (this.held.has("back")) lin -= v;
    if (this.held.has("left")) ang += w;
    if (this.held.has("right")) ang -= w;
    return [lin, ang];
  }

  send() {
    const [v, w] = this.velocity();
    this.transmit(v, w);
  }

  transmit(v, w) {
    const ws = this.socket;
    if (!ws || ws.readyState !== WebSocket.OPEN || !this.ready) return;
    ws.send(JSON.stringify({ v: Math.round(v * 1000) / 1000, w: Math.round(w * 1000) / 1000 }));
    this.sent += 1;
  }

  render(text) {
    this.modeButton.textContent = this.wanted ? "Back to auto" : "Take manual control";
    this.modeButton.disabled = !this.canWrite;
    this.modeButton.classList.toggle("active", this.wanted);
    for (const b of this.pad.querySelectorAll("button[data-dir]")) {
      b.disabled = !this.ready;
      b.classList.toggle("held", this.held.has(b.dataset.dir));
    }
    let line = text;
    if (!line) {
      if (this.ready) {
        const [v, w] = this.velocity();
        line = this.held.size
          ? `driving: v ${v.toFixed(2)} m/s, ω ${w.toFixed(2)} rad/s`
          : `manual: ready (dead-man ${this.deadman} s), hold a key to drive`;
      } else if (this.wanted) line = "connecting to the manual-drive socket…";
      else if (this.mode === "manual") line = "manual mode (another driver or none connected)";
      else line = "auto mode: the stack drives";
    }
    this.statusEl.textContent = line;
  }
}
