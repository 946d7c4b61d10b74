// The top-down map on a canvas: the map frame (x right, y up, metres) fitted into the
// canvas, and drawing of walls, props, zones, people, paths, the robot and the goal.

export const COLORS = {
  background: "#f7f7f4",
  bounds: "#c9c9c0",
  wall: "#3b3b3b",
  glass: "#6fb7d6",
  prop: "#b08a5a",
  person: "#2a6fdb",
  prediction: "rgba(42, 111, 219, 0.35)",
  candidate: "#8a8f98",
  chosen: "#e07b00",
  followed: "#10a050",
  reference: "rgba(224, 123, 0, 0.45)",
  robot: "#c0392b",
  goal: "#7d3c98",
  trajectory: "#c0392b",
};

const ZONE_PALETTE = ["#e74c3c", "#9b59b6", "#16a085", "#f39c12", "#2c3e50", "#d35400"];

export function zoneColor(kind) {
  let h = 0;
  for (const ch of String(kind)) h = (h * 31 + ch.charCodeAt(0)) >>> 0;
  return ZONE_PALETTE[h % ZONE_PALETTE.length];
}

export class MapView {
  constructor(canvas, { padding = 24, maxHeight = 640, minHeight = 260 } = {}) {
    this.canvas = canvas;
    this.maxHeight = maxHeight;
    this.minHeight = minHeight;
    this.ctx = canvas.getContext("2d");
    this.padding = padding;
    this.map = null;
    this.scale = 1;
    this.ox = 0;
    this.oy = 0;
    this.onResize = null;
    new ResizeObserver(() => {
      this.fit();
      if (this.onResize) this.onResize();
    }).observe(canvas);
  }

  setMap(map) {
    this.map = map;
    this.fit();
  }

  /** Bounds [x0, x1, y0, y1] of the map (a default square without one). */
  bounds() {
    return this.map ? this.map.bounds : [-5, 5, -5, 5];
  }

  fit() {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth || 600;
    const [bx0, bx1, by0, by1] = this.bounds();
    // the canvas takes the height the map's aspect asks for, within limits
    const want = Math.round((w - 2 * this.padding) * ((by1 - by0) / (bx1 - bx0)) + 2 * this.padding);
    const fitted = Math.max(this.minHeight, Math.min(this.maxHeight, want));
    if (Math.abs(this.canvas.clientHeight - fitted) > 1) this.canvas.style.height = `${fitted}px`;
    const h = fitted;
    if (this.canvas.width !== Math.round(w * dpr)) this.canvas.width = Math.round(w * dpr);
    if (this.canvas.height !== Math.round(h * dpr)) this.canvas.height = Math.round(h * dpr);
    const [x0, x1, y0, y1] = this.bounds();
    const p = this.padding;
    this.scale = Math.max(1e-3, Math.min((w - 2 * p) / (x1 - x0), (h - 2 * p) / (y1 - y0)));
    // centre the map in the canvas
    this.ox = (w - this.scale * (x1 - x0)) / 2 - this.scale * x0;
    this.oy = (h + this.scale * (y1 - y0)) / 2 + this.scale * y0;
    this.dpr = dpr;
  }

  /** Map frame [m] -> canvas CSS pixels. */
  toScreen(x, y) {
    return [this.ox + this.scale * x, this.oy - this.scale * y];
  }

  /** Canvas CSS pixels -> map frame [m]. */
  toWorld(px, py) {
    return [(px - this.ox) / this.scale, (this.oy - py) / this.scale];
  }

  /** The map point under a mouse event. */
  eventToWorld(event) {
    const r = this.canvas.getBoundingClientRect();
    return this.toWorld(event.clientX - r.left, event.clientY - r.top);
  }

  begin() {
    const { ctx } = this;
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.fillStyle = COLORS.background;
    ctx.fillRect(0, 0, this.canvas.clientWidth, this.canvas.clientHeight);
    return ctx;
  }

  polyline(points, { color = "#000", width = 1.5, dash = [], close = false, fill } = {}) {
    if (!points || points.length < 2) return;
    const { ctx } = this;
    ctx.beginPath();
    points.forEach(([x, y], i) => {
      const [px, py] = this.toScreen(x, y);
      if (i === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    });
    if (close) ctx.closePath();
    if (fill) {
      ctx.fillStyle = fill;
      ctx.fill();
    }
    ctx.setLineDash(dash);
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.stroke();
    ctx.setLineDash([]);
  }

  label(x, y, text, { color = "#222", dx = 0, dy = 0, font = "12px system-ui, sans-serif", bg } = {}) {
    const { ctx } = this;
    const [px, py] = this.toScreen(x, y);
    ctx.font = font;
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    if (bg) {
      const w = ctx.measureText(text).width + 6;
      ctx.fillStyle = bg;
      ctx.fillRect(px + dx - w / 2, py + dy - 8, w, 16);
    }
    ctx.fillStyle = color;
    ctx.fillText(text, px + dx, py + dy);
  }

  circle(x, y, r, { fill, stroke, width = 1.5, pixels = false } = {}) {
    const { ctx } = this;
    const [px, py] = this.toScreen(x, y);
    ctx.beginPath();
    ctx.arc(px, py, pixels ? r : r * this.scale, 0, 2 * Math.PI);
    if (fill) {
      ctx.fillStyle = fill;
      ctx.fill();
    }
    if (stroke) {
      ctx.strokeStyle = stroke;
      ctx.lineWidth = width;
      ctx.stroke();
    }
  }

  arrow(x, y, dx, dy, { color = "#000", width = 1.5 } = {}) {
    const len = Math.hypot(dx, dy);
    if (len < 1e-3) return;
    const { ctx } = this;
    const [ax, ay] = this.toScreen(x, y);
    const [bx, by] = this.toScreen(x + dx, y + dy);
    const ang = Math.atan2(by - ay, bx - ax);
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
    ctx.moveTo(bx, by);
    ctx.lineTo(bx - 7 * Math.cos(ang - 0.4), by - 7 * Math.sin(ang - 0.4));
    ctx.moveTo(bx, by);
    ctx.lineTo(bx - 7 * Math.cos(ang + 0.4), by - 7 * Math.sin(ang + 0.4));
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.stroke();
  }

  /** Bounds, props and walls of the loaded map. */
  drawMap() {
    const m = this.map;
    if (!m) return;
    const [x0, x1, y0, y1] = m.bounds;
    this.polyline(
      [
        [x0, y0],
        [x1, y0],
        [x1, y1],
        [x0, y1],
      ],
      { color: COLORS.bounds, width: 1, close: true, fill: "#ffffff" },
    );
    this.grid();
    for (const p of m.props || []) {
      this.polyline(p.polygon, {
        color: "#6b5230",
        width: 1,
        close: true,
        fill: p.color ? rgb(p.color, 0.75) : "rgba(176, 138, 90, 0.75)",
      });
    }
    for (const w of m.walls || []) {
      this.polyline([w.a, w.b], {
        color: w.glass ? COLORS.glass : COLORS.wall,
        width: Math.max(2, 0.1 * this.scale),
      });
    }
  }

  /** A 1 m grid inside the bounds, with the metre marks on the edges. */
  grid() {
    const [x0, x1, y0, y1] = this.map.bounds;
    const step = this.scale < 12 ? 5 : this.scale < 30 ? 2 : 1;
    const lines = [];
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) lines.push([[x, y0], [x, y1]]);
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) lines.push([[x0, y], [x1, y]]);
    for (const l of lines) this.polyline(l, { color: "#ecece6", width: 1 });
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      this.label(x, y0, `${x}`, { color: "#999", dy: 10, font: "10px system-ui, sans-serif" });
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      this.label(x0, y, `${y}`, { color: "#999", dx: -12, font: "10px system-ui, sans-serif" });
    }
  }

  drawZones(zones) {
    for (const z of zones || []) {
      const c = zoneColor(z.kind);
      this.polyline(z.polygon, { color: c, width: 1, close: true, fill: hexAlpha(c, 0.16), dash: [4, 3] });
      const [cx, cy] = centroid(z.polygon);
      this.label(cx, cy, z.kind.replaceAll("_", " "), { color: c, font: "10px system-ui, sans-serif" });
    }
  }

  drawPeople(people, { ids = true, velocity = true, color = COLORS.person, radius = 0.25 } = {}) {
    for (const p of people || []) {
      const [x, y] = p.xy;
      this.circle(x, y, radius, { fill: hexAlpha(color, p.dynamic === false ? 0.35 : 0.8), stroke: color });
      if (velocity && p.v) this.arrow(x, y, p.v[0], p.v[1], { color });
      if (ids) this.label(x, y, String(p.id), { color: "#fff", font: "bold 11px system-ui, sans-serif" });
    }
  }

  drawPredictions(predictions) {
    if (!predictions) return;
    for (const p of predictions.people || []) {
      this.polyline(p.mean, { color: COLORS.prediction, width: 2, dash: [3, 3] });
      const spread = p.spread || 0;
      const n = p.mean.length;
      for (const k of [Math.floor(n / 2), n - 1]) {
        if (k > 0 && spread > 0) {
          this.circle(p.mean[k][0], p.mean[k][1], spread, { stroke: COLORS.prediction, width: 1 });
        }
      }
    }
  }

  /** Candidate paths, numbered; the chosen one orange, the followed one green. */
  drawCandidates(candidates, { chosen = null, followed = null, reference = null } = {}) {
    if (reference) this.polyline(reference, { color: COLORS.reference, width: 7 });
    const order = [...(candidates || [])].sort(
      (a, b) => rank(a.index, chosen, followed) - rank(b.index, chosen, followed),
    );
    for (const c of order) {
      const isFollowed = c.index === followed;
      const isChosen = c.index === chosen;
      const color = isFollowed ? COLORS.followed : isChosen ? COLORS.chosen : COLORS.candidate;
      this.polyline(c.points, {
        color,
        width: isFollowed || isChosen ? 3.5 : 1.5,
        dash: isChosen && !isFollowed ? [8, 4] : [],
      });
      const pts = c.points;
      if (pts.length) {
        // labels spread along the paths so that neighbours do not hide each other
        const at = 0.3 + 0.14 * (c.index % 5);
        const [lx, ly] = pts[Math.min(pts.length - 1, Math.floor(pts.length * at))];
        this.circle(lx, ly, 9, { fill: "#fff", stroke: color, width: 2, pixels: true });
        this.label(lx, ly, String(c.label ?? c.index + 1), { color, font: "bold 11px system-ui, sans-serif" });
      }
    }
  }

  drawRobot(pose, size = { length: 0.7, width: 0.5 }, { color = COLORS.robot, alpha = 0.85 } = {}) {
    if (!pose || pose.x == null) return;
    const { x, y, theta } = pose;
    const c = Math.cos(theta || 0);
    const s = Math.sin(theta || 0);
    const hl = size.length / 2;
    const hw = size.width / 2;
    const corners = [
      [hl, hw],
      [-hl, hw],
      [-hl, -hw],
      [hl, -hw],
    ].map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
    this.polyline(corners, { color, width: 2, close: true, fill: hexAlpha(color, alpha * 0.5) });
    this.polyline(
      [
        [x, y],
        [x + c * hl * 1.4, y + s * hl * 1.4],
      ],
      { color, width: 2.5 },
    );
  }

  drawGoal(goal, { color = COLORS.goal } = {}) {
    if (!goal) return;
    const [x, y] = goal;
    this.circle(x, y, 0.3, { stroke: color, width: 2.5 });
    this.circle(x, y, 3, { fill: color, pixels: true });
    this.label(x, y, "goal", { color, dy: -18, font: "bold 11px system-ui, sans-serif" });
  }
}

function rank(index, chosen, followed) {
  if (index === followed) return 2;
  if (index === chosen) return 1;
  return 0;
}

export function centroid(points) {
  let sx = 0;
  let sy = 0;
  for (const [x, y] of points) {
    sx += x;
    sy += y;
  }
  return [sx / points.length, sy / points.length];
}

export function hexAlpha(hex, alpha) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${(n >> 16) & 255}, ${(n >> 8) & 255}, ${n & 255}, ${alpha})`;
}

function rgb(color, alpha) {
  const [r, g, b] = color.map((v) => (v <= 1 ? Math.round(v * 255) : Math.round(v)));
  return `rgba(${r}, ${g}, ${b}, ${alpha})`;
}
