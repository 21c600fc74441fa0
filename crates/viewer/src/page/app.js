// daylight view: the page. Plain JavaScript, no libraries, no network
// but the server that sent it. State lives in `S` and in the URL's hash
// (#hour=4000&mode=da&sensor=3&grid=desks), so that a link or a headless
// browser opens the page at a given picture.
"use strict";

// Errors go on the page (and into the title) as well as the console.
function reportError(msg) {
  const e = document.getElementById("errors");
  e.textContent += msg + "\n";
  document.title = "ERROR daylight view";
}
window.addEventListener("error", (ev) => reportError("error: " + ev.message));
window.addEventListener("unhandledrejection", (ev) => reportError("error: " + (ev.reason && ev.reason.message || ev.reason)));

const $ = (id) => document.getElementById(id);

// Falsecolor-style palette (dark violet, blue, cyan, green, yellow,
// orange, red), linear between stops; exact stop colours appear at the
// ends of every legend.
const PALETTE = [
  [0.0, [42, 0, 122]], [0.17, [0, 64, 255]], [0.33, [0, 192, 200]],
  [0.5, [64, 208, 64]], [0.67, [255, 255, 0]], [0.83, [255, 128, 0]], [1.0, [255, 0, 0]],
];
// Diverging palette for differences: blue, white, red.
const DIVERGING = [[0.0, [33, 102, 172]], [0.5, [247, 247, 247]], [1.0, [178, 24, 43]]];
const NIGHT = [40, 40, 48];

function paint(t, pal) {
  pal = pal || PALETTE;
  if (!(t > 0)) return pal[0][1];
  if (t >= 1) return pal[pal.length - 1][1];
  for (let i = 1; i < pal.length; i++) {
    if (t <= pal[i][0]) {
      const [a, ca] = pal[i - 1], [b, cb] = pal[i];
      const f = (t - a) / (b - a);
      return [0, 1, 2].map((k) => Math.round(ca[k] + f * (cb[k] - ca[k])));
    }
  }
  return pal[pal.length - 1][1];
}
const css = (c) => `rgb(${c[0]},${c[1]},${c[2]})`;

const S = {
  index: null, grid: 0, mode: "hour", hour: 0, sensor: null, playing: null,
  compare: "a", da: 300, low: 100, high: 3000, direct: false,
  view: 0, image: 0, shown: null, ready: false,
};

async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(url + ": " + r.status + " " + (await r.text()));
  return await r.arrayBuffer();
}
const floats = (buf, offset, n) => new Float32Array(buf, offset || 0, n);

// ---- hours ----------------------------------------------------------
const CUM = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
function dayOf(h, i) {
  const m = h.month[i];
  if (!m) return Math.floor(i / 24);
  let d = CUM[m - 1] + h.day[i] - 1;
  if (S.leap && m > 2) d += 1;
  return d;
}
const hourOf = (h, i) => (h.month[i] ? Math.floor(h.hour[i]) : i % 24);
function label(i) {
  const h = S.index.sides[0].hours;
  if (!h.month[i]) return "row " + i;
  const hr = h.hour[i], hh = Math.floor(hr), mm = Math.round((hr - hh) * 60);
  const occ = h.occupied ? (h.occupied[i] ? ", occupied" : ", unoccupied") : "";
  return `${h.month[i]}/${h.day[i]} ${String(hh).padStart(2, "0")}:${String(mm).padStart(2, "0")} (row ${i}${occ})`;
}

// ---- data, cached per request ----------------------------------------
const cache = new Map();
function cached(url, make) {
  if (!cache.has(url)) {
    const p = make(url);
    p.catch(() => cache.delete(url));
    cache.set(url, p);
    if (cache.size > 256) cache.delete(cache.keys().next().value);
  }
  return cache.get(url);
}
const gridName = () => S.index.sides[0].grids[S.grid].name;
function sideGrid(side) {
  const f = S.index.sides[side];
  if (!f) return null;
  const i = f.grids.findIndex((g) => g.name === gridName());
  return i < 0 ? null : i;
}
const q = () => (S.direct ? "?direct=1" : "");
function hourValues(side, row) {
  return cached(`/api/${side}/grid/${encodeURIComponent(gridName())}/hour/${row}${q()}`,
    (u) => fetchBytes(u).then((b) => floats(b)));
}
function sensorValues(side, s) {
  return cached(`/api/${side}/grid/${encodeURIComponent(gridName())}/sensor/${s}${q()}`,
    (u) => fetchBytes(u).then((b) => floats(b)));
}
function shareValues(side) {
  const sep = S.direct ? "&" : "?";
  return cached(`/api/${side}/grid/${encodeURIComponent(gridName())}/share${q()}${sep}lux=${S.da}`,
    (u) => fetchBytes(u).then((b) => {
      const n = b.byteLength / 8;
      return { share: floats(b, 0, n), max: floats(b, 4 * n, n) };
    }));
}
const METRICS = ["da", "cda", "udi_below", "udi_within", "udi_above"];
function metricValues(side) {
  return cached(`/api/${side}/grid/${encodeURIComponent(gridName())}/metrics?da=${S.da}&low=${S.low}&high=${S.high}`,
    (u) => fetchBytes(u).then((b) => {
      const n = b.byteLength / 20, out = {};
      METRICS.forEach((m, k) => { out[m] = floats(b, 4 * n * k, n); });
      return out;
    }));
}
async function planValues(side) {
  if (S.mode === "hour") return await hourValues(side, S.hour);
  if (METRICS.includes(S.mode)) return (await metricValues(side))[S.mode];
  // sDA's pass (LM-83: DA at or above 50%) from the DA of the thresholds shown.
  if (S.mode === "sda") return (await metricValues(side)).da.map((v) => (v >= 0.5 ? 1 : 0));
  const g = S.index.sides[side].grids[sideGrid(side)];
  return Float32Array.from(g.metrics[S.mode] || []);
}
const isShare = () => METRICS.includes(S.mode) || /_pct$/.test(S.mode) || S.mode === "sda_pass" || S.mode === "sda";

// ---- scales ------------------------------------------------------------
// Illuminance on a log scale from 10 lux to 10^4 lux; shares 0 to 100%;
// other metrics from 0 to their largest value.
function scaleFor(values, diff) {
  if (diff) {
    let m = 0;
    for (const v of values) if (isFinite(v)) m = Math.max(m, Math.abs(v));
    m = m || 1;
    return { t: (v) => 0.5 + v / (2 * m), ticks: [-m, 0, m], fmt: fmtNum, pal: DIVERGING, unit: unitOf() };
  }
  if (S.mode === "hour") {
    const lo = 10, hi = 10000, L = Math.log10;
    return { t: (v) => (L(Math.max(v, lo)) - L(lo)) / (L(hi) - L(lo)), ticks: [10, 100, 1000, 10000], fmt: fmtNum, unit: "lux", log: true, lo, hi };
  }
  if (S.mode.endsWith("_pct")) return { t: (v) => v / 100, ticks: [0, 25, 50, 75, 100], fmt: (v) => v + "%", unit: "" };
  if (isShare()) return { t: (v) => v, ticks: [0, 0.25, 0.5, 0.75, 1], fmt: (v) => Math.round(v * 100) + "%", unit: "" };
  let m = 0;
  for (const v of values) if (isFinite(v)) m = Math.max(m, v);
  m = m || 1;
  return { t: (v) => v / m, ticks: [0, m / 2, m], fmt: fmtNum, unit: "" };
}
function fmtNum(v) {
  const a = Math.abs(v);
  return a >= 100 ? Math.round(v).toString() : a >= 1 ? v.toFixed(1) : v.toFixed(2);
}
function unitOf() { return S.mode === "hour" ? "lux" : ""; }

function drawLegend(canvas, sc, title) {
  const c = canvas.getContext("2d"), w = canvas.width, x0 = 10, bw = w - 20;
  c.fillStyle = "#fff"; c.fillRect(0, 0, w, canvas.height);
  for (let x = 0; x < bw; x++) {
    c.fillStyle = css(paint(x / (bw - 1), sc.pal));
    c.fillRect(x0 + x, 4, 1, 14);
  }
  c.fillStyle = "#222"; c.font = "11px sans-serif"; c.textAlign = "center";
  for (const v of sc.ticks) {
    const t = Math.min(1, Math.max(0, sc.log ? (Math.log10(v) - Math.log10(sc.lo)) / (Math.log10(sc.hi) - Math.log10(sc.lo)) : sc.t(v)));
    c.fillRect(x0 + t * (bw - 1), 18, 1, 4);
    c.fillText(sc.fmt(v), Math.min(w - 16, Math.max(16, x0 + t * (bw - 1))), 33);
  }
  c.textAlign = "left"; c.fillText(title || sc.unit, x0, 43);
}

// ---- plan ----------------------------------------------------------------
// Cells at the sensors' positions (metrics/<grid>.csv), each a square of
// its area's side (or the grid's spacing); without positions, the sensors
// in rows by number.
function layout(g) {
  if (g.layout) return g.layout;
  let pos = g.positions, size;
  if (!pos) {
    const cols = Math.ceil(Math.sqrt(g.sensors));
    pos = Array.from({ length: g.sensors }, (_, i) => [i % cols, -Math.floor(i / cols), 0]);
    size = 1;
  } else if (g.areas && g.areas[0] > 0) {
    size = Math.sqrt(g.areas[0]);
  } else {
    const xs = [...new Set(pos.map((p) => p[0]))].sort((a, b) => a - b);
    size = Infinity;
    for (let i = 1; i < xs.length; i++) size = Math.min(size, xs[i] - xs[i - 1]);
    if (!isFinite(size) || size <= 0) size = 1;
  }
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const p of pos) { x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); y0 = Math.min(y0, p[1]); y1 = Math.max(y1, p[1]); }
  g.layout = { pos, size, x0: x0 - size / 2, x1: x1 + size / 2, y0: y0 - size / 2, y1: y1 + size / 2 };
  return g.layout;
}

// The boxes of the plan canvas: one per folder drawn.
let planBoxes = [];
function drawPlanInto(c, box, g, values, sc) {
  const L = layout(g), w = box.w, h = box.h;
  const k = Math.min(w / (L.x1 - L.x0), h / (L.y1 - L.y0));
  const ox = box.x + (w - k * (L.x1 - L.x0)) / 2, oy = box.y + (h - k * (L.y1 - L.y0)) / 2;
  box.map = { k, ox, oy, L };
  const cell = Math.max(1, Math.ceil(k * L.size));
  for (let i = 0; i < L.pos.length; i++) {
    const v = values[i];
    c.fillStyle = isFinite(v) ? css(paint(sc.t(v), sc.pal)) : "#999";
    const px = ox + (L.pos[i][0] - L.size / 2 - L.x0) * k, py = oy + (L.y1 - L.pos[i][1] - L.size / 2) * k;
    c.fillRect(Math.floor(px), Math.floor(py), cell, cell);
  }
  if (S.sensor != null && S.sensor < L.pos.length) {
    const p = L.pos[S.sensor];
    c.strokeStyle = "#000"; c.lineWidth = 2;
    c.strokeRect(ox + (p[0] - L.size / 2 - L.x0) * k, oy + (L.y1 - p[1] - L.size / 2) * k, cell, cell);
  }
}

let planShown = null; // what the plan shows, for the CSV
async function drawPlan() {
  const canvas = $("plan"), c = canvas.getContext("2d");
  const two = S.index.sides.length > 1 && sideGrid(1) != null;
  const mode = two ? S.compare : "a";
  let sides = mode === "side" ? [0, 1] : mode === "b" ? [1] : [0];
  let vals = await Promise.all(sides.map(planValues));
  let diff = false;
  if (mode === "diff") {
    const b = await planValues(1), a = vals[0];
    vals = [a.map((v, i) => v - b[i])];
    diff = true;
  }
  const all = vals.length > 1 ? Float32Array.from([...vals[0], ...vals[1]]) : vals[0];
  const sc = scaleFor(all, diff);
  c.fillStyle = "#fff"; c.fillRect(0, 0, canvas.width, canvas.height);
  const n = vals.length, bw = Math.floor(canvas.width / n);
  planBoxes = [];
  vals.forEach((v, j) => {
    const side = mode === "diff" ? 0 : sides[j];
    const g = S.index.sides[side].grids[sideGrid(side)];
    const box = { x: j * bw + 4, y: 16, w: bw - 8, h: canvas.height - 20, side };
    drawPlanInto(c, box, g, v, sc);
    planBoxes.push(box);
    c.fillStyle = "#222"; c.font = "11px sans-serif"; c.textAlign = "left";
    c.fillText(mode === "diff" ? "difference: this - other" : S.index.sides[side].name, box.x, 11);
  });
  const what = $("mode").selectedOptions[0] ? $("mode").selectedOptions[0].textContent : S.mode;
  drawLegend($("legend"), sc, diff ? what + " (difference)" : what);
  const hrs = S.index.sides[0].hours;
  $("plan-note").textContent = S.mode === "hour" ? label(S.hour)
    : METRICS.includes(S.mode) || S.mode === "sda"
      ? (hrs.occupied ? `over the occupied hours (${hrs.occupancy_source})` : "over the lit hours (the run's occupancy is not known)")
      : "";
  planShown = { values: vals, sides: mode === "diff" ? ["difference"] : sides.map((s) => S.index.sides[s].name) };
}

$("plan").addEventListener("click", (ev) => {
  const r = ev.target.getBoundingClientRect(), x = ev.clientX - r.left, y = ev.clientY - r.top;
  for (const b of planBoxes) {
    if (!b.map || x < b.x || x > b.x + b.w) continue;
    const { k, ox, oy, L } = b.map;
    const wx = (x - ox) / k + L.x0, wy = L.y1 - (y - oy) / k;
    let best = null, bd = Infinity;
    L.pos.forEach((p, i) => {
      const d = Math.max(Math.abs(p[0] - wx), Math.abs(p[1] - wy));
      if (d < bd) { bd = d; best = i; }
    });
    if (best != null && bd <= L.size) { S.sensor = best; update(); }
  }
});

// ---- the year: 365 x 24 ----------------------------------------------------
const DAY_W = 2, HOUR_H = 4, X0 = 12;
function drawYearMap(canvas, values, sc, rowsFlags) {
  const c = canvas.getContext("2d"), h = S.index.sides[0].hours;
  const img = c.createImageData(canvas.width, 24 * HOUR_H);
  const d = img.data;
  d.fill(255);
  for (let i = 0; i < values.length && i < h.month.length; i++) {
    const day = dayOf(h, i), hr = hourOf(h, i);
    let col = rowsFlags.night(i) ? NIGHT : paint(sc.t(values[i]), sc.pal);
    if (!rowsFlags.occupied(i) && !rowsFlags.night(i)) col = col.map((v) => Math.round(v * 0.55 + 255 * 0.2));
    for (let dx = 0; dx < DAY_W; dx++)
      for (let dy = 0; dy < HOUR_H; dy++) {
        const x = X0 + day * DAY_W + dx, y = hr * HOUR_H + dy;
        if (x >= canvas.width) continue;
        const o = 4 * (y * canvas.width + x);
        d[o] = col[0]; d[o + 1] = col[1]; d[o + 2] = col[2]; d[o + 3] = 255;
      }
  }
  c.fillStyle = "#fff"; c.fillRect(0, 0, canvas.width, canvas.height);
  c.putImageData(img, 0, 0);
  // Axis: hours 0, 6, 12, 18 and months.
  c.fillStyle = "#222"; c.font = "9px sans-serif"; c.textAlign = "right";
  for (const hr of [0, 6, 12, 18]) c.fillText(String(hr), X0 - 2, hr * HOUR_H + 8);
  c.textAlign = "left";
  "JFMAMJJASOND".split("").forEach((m, k) => c.fillText(m, X0 + CUM[k] * DAY_W + 2, 24 * HOUR_H + 10));
  // The chosen hour.
  const day = dayOf(h, S.hour), hr = hourOf(h, S.hour);
  c.strokeStyle = "#000"; c.lineWidth = 1;
  c.strokeRect(X0 + day * DAY_W - 1.5, hr * HOUR_H - 1.5, DAY_W + 3, HOUR_H + 3);
}
function flags(max) {
  const o = S.index.sides[0].hours.occupied;
  return { night: (i) => max && !(max[i] > 0), occupied: (i) => !o || o[i] === 1 };
}
async function drawYear() {
  const sh = await shareValues(0);
  const sc = { t: (v) => v, pal: PALETTE };
  drawYearMap($("year"), sh.share, sc, flags(sh.max));
  const c = $("year").getContext("2d");
  c.fillStyle = "#555"; c.font = "9px sans-serif"; c.textAlign = "right";
  c.fillText(`dark grey: no light; pale: unoccupied; colour: 0 to 100% of the grid at or above ${S.da} lux`, $("year").width - 2, 24 * HOUR_H + 20);
  S.night = sh.max;
}
function rowAt(canvas, ev) {
  const r = canvas.getBoundingClientRect(), x = ev.clientX - r.left, y = ev.clientY - r.top;
  const day = Math.floor((x - X0) / DAY_W), hr = Math.floor(y / HOUR_H);
  if (day < 0 || hr < 0 || hr > 23) return null;
  const h = S.index.sides[0].hours;
  for (let i = 0; i < h.month.length; i++) if (dayOf(h, i) === day && hourOf(h, i) === hr) return i;
  return null;
}
for (const id of ["year", "sensor"]) {
  $(id).addEventListener("click", (ev) => {
    const i = rowAt($(id), ev);
    if (i != null) { S.hour = i; update(); }
  });
}

// ---- a sensor ----------------------------------------------------------------
let sensorShown = null;
async function drawSensor() {
  const canvas = $("sensor");
  if (S.sensor == null) {
    const c = canvas.getContext("2d");
    c.fillStyle = "#fafafa"; c.fillRect(0, 0, canvas.width, canvas.height);
    return;
  }
  const v = await sensorValues(0, S.sensor);
  const sc = scaleFor([], false);
  const lux = { t: (x) => (Math.log10(Math.max(x, 10)) - 1) / 3, pal: PALETTE };
  drawYearMap(canvas, v, S.mode === "hour" ? sc : lux, flags(S.night));
  const g = S.index.sides[0].grids[S.grid], p = g.positions ? g.positions[S.sensor] : null;
  $("sensor-note").textContent = `sensor ${S.sensor}` + (p ? ` at (${p.map((x) => x.toFixed(2)).join(", ")})` : "") + ": lux, log scale 10 to 10,000";
  let lines = `${label(S.hour)}: ${fmtNum(v[S.hour])} lux`;
  if (METRICS.includes(S.mode) || S.mode === "hour") {
    const m = await metricValues(0);
    lines += "\n" + METRICS.map((k) => `${k} ${(100 * m[k][S.sensor]).toFixed(1)}%`).join(", ");
  }
  for (const [k, arr] of Object.entries(g.metrics)) lines += `\n${k}: ${fmtNum(arr[S.sensor])}`;
  $("sensor-values").textContent = lines;
  sensorShown = v;
}

// ---- strips: shading states, DGP -----------------------------------------------
function drawStrips() {
  const host = $("strips");
  if (host.childElementCount === 0) {
    for (const st of S.index.sides[0].states) {
      const t = document.createElement("div");
      t.textContent = `shading of ${st.group}: ` + st.names.map((n, i) => `${n} = ${["white", "dark"][i] || "state " + i}`).join(", ");
      const cv = document.createElement("canvas");
      cv.width = 742; cv.height = 24 * 2;
      host.append(t, cv);
      const c = cv.getContext("2d"), h = S.index.sides[0].hours;
      c.fillStyle = "#fff"; c.fillRect(0, 0, cv.width, cv.height);
      for (let i = 0; i < st.index.length && i < h.month.length; i++) {
        const k = st.index[i] / Math.max(1, st.names.length - 1);
        const g = Math.round(235 - 200 * k);
        c.fillStyle = `rgb(${g},${g},${g})`;
        c.fillRect(X0 + dayOf(h, i) * DAY_W, hourOf(h, i) * 2, DAY_W, 2);
      }
    }
  }
}
function drawDgp() {
  const canvas = $("dgp"), c = canvas.getContext("2d");
  const gl = S.index.sides[0].glare;
  c.fillStyle = "#fff"; c.fillRect(0, 0, canvas.width, canvas.height);
  if (!gl.length) { canvas.style.display = "none"; return; }
  // The shown view's own table (the run's `<view>.glare.csv`), else the first.
  const views = S.index.sides[0].views, v = views.length ? views[S.view] : null;
  const g = (v && gl.find((t) => t.file === `${v.name}.glare.csv`)) || gl[0];
  const h = S.index.sides[0].hours, dgp = g.dgp;
  for (let i = 0; i < dgp.length && i < h.month.length; i++) {
    if (dgp[i] == null) continue;
    // DGP 0.2 to 0.6 (imperceptible to intolerable).
    c.fillStyle = css(paint((dgp[i] - 0.2) / 0.4));
    c.fillRect(X0 + dayOf(h, i) * DAY_W, hourOf(h, i) * 2, DAY_W, 2);
  }
  c.fillStyle = "#222"; c.font = "9px sans-serif";
  c.fillText(`DGP per hour (${g.file}): 0.2 to 0.6`, X0, 58);
}

// ---- views -------------------------------------------------------------------------
async function drawPicture() {
  const views = S.index.sides[0].views;
  if (!views.length) { $("views-panel").style.display = "none"; return; }
  const v = views[S.view];
  // The image of the chosen hour when there is one, else the one chosen.
  const at = v.images.findIndex((im) => im.row === S.hour);
  if (at >= 0) S.image = at;
  $("image").value = String(S.image);
  const im = v.images[S.image];
  const buf = await cached(`/api/0/image/${encodeURIComponent(im.file)}`, (u) => fetchBytes(u));
  const dv = new DataView(buf), w = dv.getUint32(0, true), h = dv.getUint32(4, true);
  const lum = floats(buf, 8, w * h);
  const canvas = $("picture");
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const scale = Math.max(1, Math.floor(320 / Math.max(w, h)));
  canvas.style.width = w * scale + "px"; canvas.style.height = h * scale + "px";
  const c = canvas.getContext("2d"), img = c.createImageData(w, h), d = img.data;
  const fc = $("falsecolor").checked;
  let hi = 0;
  for (const x of lum) if (x > hi) hi = x;
  const lo = 10, top = Math.max(hi, 100), L = Math.log10;
  const exposure = Math.pow(2, Number($("exposure").value));
  for (let p = 0; p < w * h; p++) {
    let col;
    if (fc) col = paint((L(Math.max(lum[p], lo)) - L(lo)) / (L(top) - L(lo)));
    else {
      const y = Math.min(1, lum[p] * exposure / 179);
      const g = Math.round(255 * Math.pow(y, 1 / 2.2));
      col = [g, g, g];
    }
    d[4 * p] = col[0]; d[4 * p + 1] = col[1]; d[4 * p + 2] = col[2]; d[4 * p + 3] = 255;
  }
  c.putImageData(img, 0, 0);
  const ticks = [10, 100, 1000, 10000, 100000].filter((t) => t <= top);
  drawLegend($("picture-legend"), { t: (v) => (L(v) - L(lo)) / (L(top) - L(lo)), ticks, fmt: fmtNum, log: true, lo, hi: top, pal: PALETTE },
    fc ? "luminance, cd/m2 (log)" : "luminance, cd/m2 (false-colour scale; the picture is exposed)");
  const note = `${im.file}: ${im.month}/${im.day} ${im.hour}:${String(im.minute).padStart(2, "0")}` +
    (at >= 0 ? " (the chosen hour)" : " (not the chosen hour)") + `, largest ${fmtNum(hi)} cd/m2`;
  $("view-note").textContent = note;
  S.shown = im.file;
  // Glare (evaluated by the server as evalglare does) follows the picture
  // without holding it up: a large image takes a while.
  if ($("sources").checked) {
    cached(`/api/0/glare/${encodeURIComponent(im.file)}`, (u) => fetch(u).then((r) => {
      if (!r.ok) throw new Error(u + ": " + r.status);
      return r.json();
    })).then((g) => {
      if (S.shown !== im.file) return;
      c.strokeStyle = "#ff00ff"; c.lineWidth = Math.max(1, w / 128);
      for (const src of g.sources) {
        c.beginPath();
        c.arc(src.x, src.y, Math.max(1.5, Math.sqrt(src.pixels / Math.PI)), 0, 2 * Math.PI);
        c.stroke();
      }
      $("view-note").textContent = note + `; DGP ${g.dgp.toFixed(3)}, Ev ${fmtNum(g.ev)} lux, ${g.sources.length} glare sources (circled)`;
    }).catch((e) => reportError("error: " + e.message));
  }
}

// ---- state, hash, controls --------------------------------------------------------
function writeHash() {
  const p = new URLSearchParams();
  p.set("hour", S.hour); p.set("mode", S.mode); p.set("grid", gridName());
  if (S.sensor != null) p.set("sensor", S.sensor);
  if (S.compare !== "a") p.set("compare", S.compare);
  if ($("falsecolor").checked) p.set("falsecolor", "1");
  history.replaceState(null, "", "#" + p.toString());
}
function readHash() {
  const p = new URLSearchParams(location.hash.slice(1));
  const rows = S.index.sides[0].hours.month.length;
  if (p.has("grid")) { const i = S.index.sides[0].grids.findIndex((g) => g.name === p.get("grid")); if (i >= 0) S.grid = i; }
  if (p.has("hour")) S.hour = Math.min(rows - 1, Math.max(0, parseInt(p.get("hour"), 10) || 0));
  if (p.has("mode")) S.mode = p.get("mode");
  if (p.has("sensor")) S.sensor = parseInt(p.get("sensor"), 10);
  if (p.has("compare")) S.compare = p.get("compare");
  if (p.has("falsecolor")) $("falsecolor").checked = true;
}

let busy = Promise.resolve();
function update(full) {
  writeHash();
  $("when").textContent = label(S.hour);
  busy = busy.then(async () => {
    const plan = drawPlan().then(() => {
      // The first picture is on screen: the time it took, for the record.
      if (window.firstPicture == null) window.firstPicture = performance.now();
    });
    const jobs = [plan, drawSensor(), drawPicture()];
    if (full) jobs.push(drawYear());
    await Promise.all(jobs);
    if (!full && S.yearDrawn) await drawYear();
    S.yearDrawn = true;
  }).catch((e) => reportError("error: " + e.message));
  return busy;
}

function step(by) {
  const n = S.index.sides[0].hours.month.length;
  S.hour = (S.hour + by + n) % n;
  update();
}

function download(name, blob) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
}

function setup() {
  const f = S.index.sides[0];
  $("folder").textContent = f.name + (S.index.sides[1] ? " compared with " + S.index.sides[1].name : "");
  S.leap = f.hours.month.length === 8784;
  S.da = f.thresholds.da; S.low = f.thresholds.udi_low; S.high = f.thresholds.udi_high;
  $("da").value = S.da; $("udi_low").value = S.low; $("udi_high").value = S.high;
  f.grids.forEach((g, i) => $("grid").add(new Option(`${g.name} (${g.sensors} sensors)`, String(i))));
  if (f.grids[0]) {
    for (const k of Object.keys(f.grids[0].metrics)) $("mode").add(new Option("the run's " + k, k));
    $("direct").disabled = !f.grids[0].direct;
  }
  if (S.index.sides.length < 2) $("compare-label").style.display = "none";
  f.views.forEach((v, i) => $("view").add(new Option(v.name, String(i))));
  const fillImages = () => {
    $("image").innerHTML = "";
    (f.views[S.view] || { images: [] }).images.forEach((im, i) => $("image").add(new Option(im.file, String(i))));
  };
  fillImages();
  readHash();
  $("mode").value = S.mode; $("grid").value = String(S.grid); $("compare").value = S.compare;
  $("grid").onchange = () => { S.grid = Number($("grid").value); S.sensor = null; update(true); };
  $("mode").onchange = () => { S.mode = $("mode").value; update(); };
  $("compare").onchange = () => { S.compare = $("compare").value; update(); };
  $("direct").onchange = () => { S.direct = $("direct").checked; update(true); };
  let timer = null;
  const rethreshold = () => {
    clearTimeout(timer);
    timer = setTimeout(() => {
      const da = Number($("da").value), lo = Number($("udi_low").value), hi = Number($("udi_high").value);
      if (da > 0 && lo >= 0 && hi > lo) { S.da = da; S.low = lo; S.high = hi; update(true); }
    }, 250);
  };
  for (const id of ["da", "udi_low", "udi_high"]) $(id).oninput = rethreshold;
  $("prev").onclick = () => step(-1);
  $("next").onclick = () => step(1);
  $("prevday").onclick = () => step(-24);
  $("nextday").onclick = () => step(24);
  $("play").onclick = () => {
    if (S.playing) { clearInterval(S.playing); S.playing = null; $("play").textContent = "play"; return; }
    $("play").textContent = "pause";
    S.playing = setInterval(() => { if (S.night) { let i = S.hour, n = S.night.length; do { i = (i + 1) % n; } while (!(S.night[i] > 0) && i !== S.hour); S.hour = i; update(); } else step(1); }, 400);
  };
  $("view").onchange = () => { S.view = Number($("view").value); S.image = 0; fillImages(); drawDgp(); update(); };
  $("image").onchange = () => {
    S.image = Number($("image").value);
    const im = f.views[S.view].images[S.image];
    if (im.row != null) S.hour = im.row;
    update();
  };
  $("exposure").oninput = () => update();
  $("falsecolor").onchange = () => update();
  $("sources").onchange = () => update();
  $("png").onclick = () => $("plan").toBlob((b) => download(`${gridName()}_${S.mode}_${S.hour}.png`, b), "image/png");
  $("picture-png").onclick = () => $("picture").toBlob((b) => download(`${S.shown || "view"}.png`.replace(/\.(hdr|exr)\.png$/, ".png"), b), "image/png");
  $("csv").onclick = () => {
    let t;
    if (S.sensor != null && sensorShown) {
      const h = f.hours;
      t = "row,month,day,hour,lux\n" + Array.from(sensorShown, (v, i) => `${i},${h.month[i]},${h.day[i]},${h.hour[i]},${v}`).join("\n");
    } else {
      const L = layout(f.grids[S.grid]);
      t = "sensor,x,y," + planShown.sides.map((s) => JSON.stringify(s)).join(",") + "\n" +
        L.pos.map((p, i) => `${i},${p[0]},${p[1]},` + planShown.values.map((v) => v[i]).join(",")).join("\n");
    }
    download(`${gridName()}_${S.sensor != null ? "sensor" + S.sensor : S.mode}.csv`, new Blob([t + "\n"], { type: "text/csv" }));
  };
  document.addEventListener("keydown", (ev) => {
    if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
    if (ev.key === "ArrowRight") step(1);
    if (ev.key === "ArrowLeft") step(-1);
  });
  window.addEventListener("hashchange", () => { readHash(); update(); });
}

async function main() {
  const r = await fetch("/api/index");
  if (!r.ok) throw new Error("/api/index: " + r.status);
  S.index = await r.json();
  if (!S.index.sides[0].grids.length) throw new Error("no sensor grid (<grid>.ill.mtx) in this folder");
  setup();
  drawStrips();
  drawDgp();
  await update(true);
  // Everything is drawn: for tests.
  window.allDrawn = performance.now();
  document.body.dataset.ready = "1";
}
main().catch((e) => reportError("error: " + e.message));
