// silentrun replay: plays the embedded run on a canvas. No network, no libraries.
(function () {
  'use strict';
  const pageErrors = [];
  window.addEventListener('error', (e) => pageErrors.push('error: ' + e.message));
  document.addEventListener('securitypolicyviolation', (e) =>
    pageErrors.push('csp: ' + e.violatedDirective + ' ' + e.blockedURI));

  const D = JSON.parse(document.getElementById('replay-data').textContent);
  const W = D.region[0], H = D.region[1];
  const NF = D.frame_count, STEP = D.frame_interval_s;
  // Okabe-Ito colours that stand apart from the warm heat map, then black.
  const COLORS = ['#0072B2', '#009E73', '#CC79A7', '#000000', '#7B3294', '#56B4E9', '#1B7837', '#666666'];
  const FONT = 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif';
  // Heat map: ColorBrewer YlOrBr (luminance falls monotonically: reads in greyscale).
  const HEAT_STOPS = ['#ffffe5', '#fff7bc', '#fee391', '#fec44f', '#fe9929', '#ec7014', '#cc4c02', '#993404', '#662506'];
  const LOG_THETA = Math.log10(D.threshold);
  const LOG_HI = LOG_THETA + 1;
  let LOG_LO = LOG_THETA - 2; // set from the field at t0 below
  const M = { l: 60, r: 104, t: 12, b: 46 };

  const hash = new Map(location.hash.replace(/^#/, '').split('&').map((kv) => {
    const i = kv.indexOf('=');
    return i < 0 ? [kv, ''] : [kv.slice(0, i), kv.slice(i + 1)];
  }));
  const canvas = document.getElementById('map');
  // The self-test reads pixels back: tell the browser (it warns otherwise).
  const ctx = canvas.getContext('2d', { willReadFrequently: hash.has('selftest') });
  const slider = document.getElementById('slider');
  const playButton = document.getElementById('play');
  const clock = document.getElementById('clock');
  const speedSelect = document.getElementById('speed');
  const heatBox = document.getElementById('show-heat');
  const currentBox = document.getElementById('show-currents');
  const details = document.getElementById('details');
  const tableBody = document.querySelector('#vehicles tbody');

  const state = { t: D.t0, playing: false, last: null, hover: null, selected: null };
  const view = { s: 1, pw: 0, ph: 0, cw: 0, ch: 0, dpr: 1 };

  const clamp = (x, a, b) => Math.min(b, Math.max(a, x));
  const lerp = (a, b, f) => a + (b - a) * f;
  function lerpAngle(a, b, f) {
    let d = b - a;
    while (d > Math.PI) d -= 2 * Math.PI;
    while (d < -Math.PI) d += 2 * Math.PI;
    return a + d * f;
  }
  function hm(s) {
    const m = Math.floor(s / 60 + 1e-9);
    return Math.floor(m / 60) + ':' + String(m % 60).padStart(2, '0');
  }
  const hmAt = (t) => (t == null ? '\u2014' : hm(t - D.t0));
  const color = (j) => COLORS[j % COLORS.length];
  const X = (x) => M.l + x * view.s;
  const Y = (y) => M.t + (H - y) * view.s;

  function hexRgb(h) {
    const n = parseInt(h.slice(1), 16);
    return [(n >> 16) & 255, (n >> 8) & 255, n & 255];
  }
  const LUT = (function () {
    const stops = HEAT_STOPS.map(hexRgb), out = [];
    for (let i = 0; i < 256; i++) {
      const p = (i / 255) * (stops.length - 1), k = Math.min(Math.floor(p), stops.length - 2), f = p - k;
      out.push([0, 1, 2].map((c) => Math.round(lerp(stops[k][c], stops[k + 1][c], f))));
    }
    return out;
  })();
  const heatColor = (l) => LUT[Math.round(clamp(l, 0, 1) * 255)];

  // ---- time and sampling ----
  const frameTime = (i) => Math.min(D.t0 + i * STEP, D.tf);
  function bracket(t, n, timeOf) {
    if (n <= 1) return [0, 0, 0];
    const j = clamp(Math.floor((t - D.t0) / STEP), 0, n - 2);
    const a = timeOf(j), b = timeOf(j + 1);
    return [j, j + 1, b > a ? clamp((t - a) / (b - a), 0, 1) : 0];
  }
  function sensorAt(s, t) {
    const [i, k, f] = bracket(t, s.x.length, frameTime);
    return [lerp(s.x[i], s.x[k], f), lerp(s.y[i], s.y[k], f)];
  }
  function vehicleAt(v, t) {
    const n = v.x.length;
    if (n === 0) return null;
    if (t >= v.t_end || n === 1) return { x: v.x[n - 1], y: v.y[n - 1], h: v.heading[n - 1], i: n - 1, ended: t >= v.t_end };
    const [i, k, f] = bracket(t, n, (j) => (j === n - 1 ? v.t_end : frameTime(j)));
    return { x: lerp(v.x[i], v.x[k], f), y: lerp(v.y[i], v.y[k], f), h: lerpAngle(v.heading[i], v.heading[k], f), i: i, ended: false };
  }

  // ---- layout ----
  function layout() {
    const stage = document.getElementById('stage');
    const controls = document.getElementById('controls');
    const availW = Math.max(360, stage.clientWidth);
    const availH = Math.max(280, window.innerHeight - controls.offsetHeight - 24);
    view.s = Math.min((availW - M.l - M.r) / W, (availH - M.t - M.b) / H);
    view.pw = W * view.s;
    view.ph = H * view.s;
    view.cw = Math.ceil(view.pw + M.l + M.r);
    view.ch = Math.ceil(view.ph + M.t + M.b);
    view.dpr = window.devicePixelRatio || 1;
    canvas.style.width = view.cw + 'px';
    canvas.style.height = view.ch + 'px';
    canvas.width = Math.round(view.cw * view.dpr);
    canvas.height = Math.round(view.ch * view.dpr);
  }

  // ---- heat map: E_tot = sum K / d^alpha (d in km) on a coarse grid ----
  const heat = { nx: D.heat_grid[0], ny: D.heat_grid[1], t: null, canvas: document.createElement('canvas') };
  heat.canvas.width = heat.nx;
  heat.canvas.height = heat.ny;
  heat.ctx = heat.canvas.getContext('2d');
  heat.img = heat.ctx.createImageData(heat.nx, heat.ny);
  function energy(x, y, pos) {
    let e = 0;
    for (let k = 0; k < D.sensors.length; k++) {
      const s = D.sensors[k];
      const dx = (x - pos[k][0]) / 1000, dy = (y - pos[k][1]) / 1000;
      const d = Math.max(Math.sqrt(dx * dx + dy * dy), 1e-6);
      e += s.alpha === 2 ? s.k / (d * d) : s.k * Math.pow(d, -s.alpha);
    }
    return e;
  }
  // The colour scale: from a round value below the weakest E_tot on the grid at t0
  // (so the quiet background is pale) to 10 theta.
  function setColourRange() {
    if (D.sensors.length === 0) return;
    const pos = D.sensors.map((s) => sensorAt(s, D.t0));
    let lo = Infinity;
    for (let iy = 0; iy < heat.ny; iy++) {
      for (let ix = 0; ix < heat.nx; ix++) lo = Math.min(lo, energy(((ix + 0.5) * W) / heat.nx, H - ((iy + 0.5) * H) / heat.ny, pos));
    }
    const l = Math.log10(niceBelow(lo));
    if (isFinite(l)) LOG_LO = clamp(l, LOG_THETA - 3, LOG_THETA - 0.5);
  }
  function updateHeat(t) {
    if (heat.t === t) return;
    const pos = D.sensors.map((s) => sensorAt(s, t));
    const cw = W / heat.nx, ch = H / heat.ny, px = heat.img.data;
    for (let iy = 0; iy < heat.ny; iy++) {
      const y = H - (iy + 0.5) * ch;
      for (let ix = 0; ix < heat.nx; ix++) {
        const e = energy((ix + 0.5) * cw, y, pos);
        const c = heatColor((Math.log10(e) - LOG_LO) / (LOG_HI - LOG_LO));
        const o = 4 * (iy * heat.nx + ix);
        px[o] = c[0];
        px[o + 1] = c[1];
        px[o + 2] = c[2];
        px[o + 3] = 255;
      }
    }
    heat.ctx.putImageData(heat.img, 0, 0);
    heat.t = t;
  }

  // ---- currents: coarse grid, linear in time ----
  function currentsAt(t) {
    const C = D.currents, n = C.times.length;
    let j = 0;
    while (j < n - 2 && C.times[j + 1] <= t) j++;
    const k = Math.min(j + 1, n - 1);
    const f = k > j && C.times[k] > C.times[j] ? clamp((t - C.times[j]) / (C.times[k] - C.times[j]), 0, 1) : 0;
    return (i) => [lerp(C.u[j][i], C.u[k][i], f), lerp(C.v[j][i], C.v[k][i], f)];
  }
  function niceBelow(x) {
    if (!(x > 0)) return 0;
    const p = Math.pow(10, Math.floor(Math.log10(x)));
    for (const m of [5, 2, 1]) if (m * p <= x) return m * p;
    return p;
  }
  const arrowCell = () => Math.min(view.pw / D.currents.nx, view.ph / D.currents.ny);
  const arrowScale = () => (D.currents.max_speed > 0 ? (0.7 * arrowCell()) / D.currents.max_speed : 0);

  // ---- glyphs (shared by the map and the legend) ----
  function arrow(g, x0, y0, x1, y1, head) {
    const a = Math.atan2(y1 - y0, x1 - x0);
    g.beginPath();
    g.moveTo(x0, y0);
    g.lineTo(x1, y1);
    g.stroke();
    g.beginPath();
    g.moveTo(x1, y1);
    g.lineTo(x1 - head * Math.cos(a - 0.45), y1 - head * Math.sin(a - 0.45));
    g.lineTo(x1 - head * Math.cos(a + 0.45), y1 - head * Math.sin(a + 0.45));
    g.closePath();
    g.fill();
  }
  // A vehicle: filled triangle along the heading (radians from east) and a heading arrow.
  function vehicleGlyph(g, x, y, h, fill, alpha) {
    const c = Math.cos(h), s = -Math.sin(h), L = 11, B = 7;
    g.save();
    g.globalAlpha = alpha;
    g.strokeStyle = '#222';
    g.fillStyle = '#222';
    g.lineWidth = 1.5;
    arrow(g, x + c * L, y + s * L, x + c * (L + 13), y + s * (L + 13), 5);
    g.beginPath();
    g.moveTo(x + c * L, y + s * L);
    g.lineTo(x - c * B - s * B, y - s * B + c * B);
    g.lineTo(x - c * B + s * B, y - s * B - c * B);
    g.closePath();
    g.fillStyle = fill;
    g.fill();
    g.strokeStyle = '#ffffff';
    g.lineWidth = 1.5;
    g.stroke();
    g.restore();
  }
  function sensorGlyph(g, x, y) {
    g.save();
    g.beginPath();
    g.moveTo(x, y - 6);
    g.lineTo(x + 5.5, y + 4);
    g.lineTo(x - 5.5, y + 4);
    g.closePath();
    g.fillStyle = '#ffffff';
    g.fill();
    g.strokeStyle = '#000000';
    g.lineWidth = 1.6;
    g.stroke();
    g.restore();
  }
  function startGlyph(g, x, y, c) {
    g.save();
    g.beginPath();
    g.arc(x, y, 4.5, 0, 2 * Math.PI);
    g.fillStyle = '#ffffff';
    g.fill();
    g.strokeStyle = c;
    g.lineWidth = 2;
    g.stroke();
    g.restore();
  }
  function goalGlyph(g, x, y, c) {
    g.save();
    g.strokeStyle = '#ffffff';
    g.lineWidth = 4;
    g.beginPath();
    g.arc(x, y, 6.5, 0, 2 * Math.PI);
    g.stroke();
    g.strokeStyle = c;
    g.lineWidth = 2;
    g.stroke();
    g.beginPath();
    g.moveTo(x - 9, y);
    g.lineTo(x + 9, y);
    g.moveTo(x, y - 9);
    g.lineTo(x, y + 9);
    g.stroke();
    g.restore();
  }
  function starGlyph(g, x, y, r) {
    g.save();
    g.beginPath();
    for (let i = 0; i < 10; i++) {
      const a = -Math.PI / 2 + (i * Math.PI) / 5, q = i % 2 ? r * 0.45 : r;
      g.lineTo(x + q * Math.cos(a), y + q * Math.sin(a));
    }
    g.closePath();
    g.fillStyle = '#000000';
    g.fill();
    g.strokeStyle = '#ffffff';
    g.lineWidth = 1.5;
    g.stroke();
    g.restore();
  }
  function obstacleStyle(g) {
    g.fillStyle = '#8c8c8c';
    g.strokeStyle = '#111111';
    g.lineWidth = 1.5;
  }
  function radiusStyle(g) {
    g.strokeStyle = 'rgba(0, 0, 0, 0.75)';
    g.lineWidth = 1.2;
    g.setLineDash([5, 4]);
  }

  // ---- drawing ----
  function niceStep(range, target) {
    const raw = range / target, p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  }
  function text(g, s, x, y, align, base, size, weight) {
    g.font = (weight || '') + ' ' + (size || 12) + 'px ' + FONT;
    g.textAlign = align;
    g.textBaseline = base;
    g.fillText(s, x, y);
  }
  function haloText(g, s, x, y, align, base) {
    g.font = '600 12px ' + FONT;
    g.textAlign = align;
    g.textBaseline = base;
    g.lineWidth = 3.5;
    g.strokeStyle = 'rgba(255, 255, 255, 0.9)';
    g.strokeText(s, x, y);
    g.fillStyle = '#000000';
    g.fillText(s, x, y);
  }

  function drawAxes(g) {
    g.strokeStyle = '#222';
    g.lineWidth = 1;
    g.strokeRect(X(0), Y(H), view.pw, view.ph);
    const stepKm = niceStep(Math.max(W, H) / 1000, 9);
    g.fillStyle = '#222';
    g.beginPath();
    for (let k = 0; k * stepKm * 1000 <= W + 1e-6; k++) {
      const x = X(k * stepKm * 1000);
      g.moveTo(x, Y(0));
      g.lineTo(x, Y(0) + 5);
      text(g, String(+(k * stepKm).toFixed(3)), x, Y(0) + 7, 'center', 'top');
    }
    for (let k = 0; k * stepKm * 1000 <= H + 1e-6; k++) {
      const y = Y(k * stepKm * 1000);
      g.moveTo(X(0), y);
      g.lineTo(X(0) - 5, y);
      text(g, String(+(k * stepKm).toFixed(3)), X(0) - 7, y, 'right', 'middle');
    }
    g.stroke();
    text(g, 'x, km (east)', X(W / 2), Y(0) + 26, 'center', 'top', 13);
    g.save();
    g.translate(16, Y(H / 2));
    g.rotate(-Math.PI / 2);
    text(g, 'y, km (north)', 0, 0, 'center', 'middle', 13);
    g.restore();
  }

  function drawColorbar(g) {
    const x = X(W) + 18, w = 14, top = Y(H) + 18, h = Math.min(view.ph * 0.55, 240);
    g.fillStyle = '#222';
    text(g, 'E', x - 2, top - 6, 'left', 'bottom', 13, '600');
    text(g, 'tot', x + 7, top - 3, 'left', 'bottom', 10, '600');
    for (let i = 0; i < h; i++) {
      const c = heatColor(1 - i / (h - 1));
      g.fillStyle = 'rgb(' + c[0] + ',' + c[1] + ',' + c[2] + ')';
      g.fillRect(x, top + i, w, 1.5);
    }
    g.strokeStyle = '#222';
    g.lineWidth = 1;
    g.strokeRect(x, top, w, h);
    g.fillStyle = '#222';
    const ticks = [[LOG_LO, '\u2264']];
    for (let p = Math.ceil(LOG_LO + 0.15); p < LOG_HI - 1e-9; p++) ticks.push([p, '']);
    ticks.push([LOG_HI, '\u2265']);
    for (const [p, prefix] of ticks) {
      const y = top + ((LOG_HI - p) / (LOG_HI - LOG_LO)) * h;
      g.beginPath();
      g.moveTo(x + w, y);
      g.lineTo(x + w + 4, y);
      g.stroke();
      text(g, prefix + String(+Math.pow(10, p).toPrecision(2)), x + w + 6, y, 'left', 'middle', 11);
    }
    const yt = top + ((LOG_HI - LOG_THETA) / (LOG_HI - LOG_LO)) * h;
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(x - 4, yt);
    g.lineTo(x + w + 4, yt);
    g.stroke();
    text(g, '\u03b8', x - 6, yt, 'right', 'middle', 12, '600');
    text(g, 'log scale', x - 2, top + h + 6, 'left', 'top', 11);
    // The current's reference arrow.
    if (currentBox.checked && D.currents.max_speed > 0) {
      const ref = niceBelow(D.currents.max_speed), len = ref * arrowScale(), y0 = top + h + 44;
      text(g, 'current', x - 2, y0 - 10, 'left', 'bottom', 12, '600');
      g.strokeStyle = '#1d2a5a';
      g.fillStyle = '#1d2a5a';
      g.lineWidth = 1.3;
      arrow(g, x, y0, x + len, y0, 5);
      g.fillStyle = '#222';
      text(g, ref + ' m/s', x, y0 + 6, 'left', 'top', 11);
    }
  }

  function drawCurrents(g, t) {
    const C = D.currents, at = currentsAt(t), s = arrowScale();
    g.save();
    g.strokeStyle = 'rgba(20, 40, 110, 0.42)';
    g.fillStyle = 'rgba(20, 40, 110, 0.42)';
    g.lineWidth = 1;
    for (let iy = 0; iy < C.ny; iy++) {
      for (let ix = 0; ix < C.nx; ix++) {
        const [u, v] = at(iy * C.nx + ix);
        const cx = X(((ix + 0.5) * W) / C.nx), cy = Y(((iy + 0.5) * H) / C.ny);
        const dx = u * s, dy = -v * s;
        if (dx * dx + dy * dy < 1) continue;
        arrow(g, cx - dx / 2, cy - dy / 2, cx + dx / 2, cy + dy / 2, Math.min(5, 0.4 * Math.hypot(dx, dy)));
      }
    }
    g.restore();
  }

  function draw() {
    const g = ctx, t = state.t;
    g.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    g.fillStyle = '#ffffff';
    g.fillRect(0, 0, view.cw, view.ch);
    g.save();
    g.beginPath();
    g.rect(X(0), Y(H), view.pw, view.ph);
    g.clip();
    if (heatBox.checked && D.sensors.length > 0) {
      updateHeat(t);
      g.imageSmoothingEnabled = true;
      g.drawImage(heat.canvas, X(0), Y(H), view.pw, view.ph);
    }
    if (currentBox.checked) drawCurrents(g, t);
    // Obstacles, once sensed by some vehicle.
    for (const o of D.obstacles) {
      if (o.sensed_t == null || o.sensed_t > t) continue;
      g.beginPath();
      o.vertices.forEach((p, i) => (i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1]))));
      g.closePath();
      obstacleStyle(g);
      g.fill();
      g.stroke();
    }
    // Sensors and their detection radii (E_i = theta).
    const spos = D.sensors.map((s) => sensorAt(s, t));
    g.save();
    radiusStyle(g);
    D.sensors.forEach((s, i) => {
      g.beginPath();
      g.arc(X(spos[i][0]), Y(spos[i][1]), s.radius_m * view.s, 0, 2 * Math.PI);
      g.stroke();
    });
    g.restore();
    spos.forEach((p) => sensorGlyph(g, X(p[0]), Y(p[1])));
    // Vehicles: start, goal, path so far, detection, the vehicle.
    const now = D.vehicles.map((v) => vehicleAt(v, t));
    D.vehicles.forEach((v, j) => {
      const c = color(j), q = now[j];
      if (v.goal) goalGlyph(g, X(v.goal[0]), Y(v.goal[1]), c);
      startGlyph(g, X(v.start[0]), Y(v.start[1]), c);
      if (!q) return;
      g.beginPath();
      g.moveTo(X(v.x[0]), Y(v.y[0]));
      for (let i = 1; i <= q.i; i++) g.lineTo(X(v.x[i]), Y(v.y[i]));
      g.lineTo(X(q.x), Y(q.y));
      g.lineJoin = 'round';
      g.strokeStyle = 'rgba(255, 255, 255, 0.85)';
      g.lineWidth = 4.5;
      g.stroke();
      g.strokeStyle = c;
      g.lineWidth = 2.2;
      g.stroke();
    });
    D.vehicles.forEach((v) => {
      if (v.detection && v.detection.t <= t) starGlyph(g, X(v.detection.x), Y(v.detection.y), 8);
    });
    D.vehicles.forEach((v, j) => {
      const q = now[j];
      if (!q) return;
      const x = X(q.x), y = Y(q.y), arrived = q.ended && v.metrics && v.metrics.arrived;
      vehicleGlyph(g, x, y, q.h, color(j), arrived ? 0.55 : 1);
      if (j === state.hover || j === state.selected) {
        g.save();
        g.strokeStyle = '#000';
        g.lineWidth = 2;
        g.setLineDash([3, 3]);
        g.beginPath();
        g.arc(x, y, 15, 0, 2 * Math.PI);
        g.stroke();
        g.restore();
      }
      haloText(g, 'V' + j + (arrived ? ' \u2713' : ''), x + 11, y + 9, 'left', 'top');
    });
    g.restore();
    // Time stamp in the plot's corner.
    haloText(g, 't = ' + hm(t - D.t0) + ' h:mm', X(0) + 8, Y(H) + 8, 'left', 'top');
    drawAxes(g);
    drawColorbar(g);
  }

  // ---- panel ----
  function metricsHtml(j) {
    const v = D.vehicles[j], m = v.metrics;
    if (!m) return '<h3>V' + j + '</h3><p>No metrics.</p>';
    const rows = [
      ['exposure', m.exposure_e_m.toFixed(0) + ' E\u00b7m'],
      ['power', m.power_m2_per_s.toFixed(0) + ' m\u00b2/s'],
      ['detected', m.detected ? 'at ' + hmAt(m.detection_time_s) : 'no'],
      ['path length', (m.path_length_m / 1000).toFixed(2) + ' km'],
      ['arrival', m.arrived ? 'at ' + hmAt(m.arrival_time_s) : m.outcome.reason || m.outcome.status],
      ['under way', hm(m.time_under_way_s)],
      ['min separation', m.min_separation_m == null ? '\u2014' : (m.min_separation_m / 1000).toFixed(2) + ' km'],
      ['escapes', String(m.local_minimum_escapes)],
    ];
    const esc = (s) => String(s).replace(/&/g, '&amp;').replace(/</g, '&lt;');
    return '<h3><span class="swatch" style="background:' + color(j) + '"></span>Vehicle V' + j + ' <small>(whole run)</small></h3><dl>' +
      rows.map((r) => '<dt>' + r[0] + '</dt><dd>' + esc(r[1]) + '</dd>').join('') + '</dl>';
  }
  function updatePanel() {
    const j = state.hover != null ? state.hover : state.selected;
    details.innerHTML = j == null ? '<p>Hover or click a vehicle for its metrics.</p>' : metricsHtml(j);
    Array.from(tableBody.rows).forEach((r, i) => r.classList.toggle('active', i === j));
  }
  function buildPanel() {
    const f = D.fleet, n = D.vehicles.length;
    const cap = D.exposure_cap == null ? '' : ', cap ' + D.exposure_cap;
    document.getElementById('summary').textContent =
      D.strategy + ', seed ' + D.seed + '. ' + n + ' vehicles, ' + D.sensors.length + ' sensors, ' +
      D.obstacles.length + ' obstacles; S = ' + (W / 1000).toFixed(2) + ' \u00d7 ' + (H / 1000).toFixed(2) +
      ' km; \u03b8 = ' + D.threshold + cap + '. Fleet: ' + f.arrivals + '/' + n + ' arrived, ' + f.detections +
      ' detected, mean exposure ' + f.exposure_mean_e_m.toFixed(0) + ' E\u00b7m, power ' +
      f.power_paper_km2_per_s.toFixed(3) + ' km\u00b2/s.';
    D.vehicles.forEach((v, j) => {
      const m = v.metrics, tr = tableBody.insertRow();
      const cells = [
        '<span class="swatch" style="background:' + color(j) + '"></span>V' + j,
        m ? (m.arrived ? hmAt(m.arrival_time_s) : m.outcome.status === 'no-goal' ? 'no goal' : 'no') : '',
        m && m.detected ? hmAt(m.detection_time_s) : 'no',
        m ? m.exposure_e_m.toFixed(0) : '',
      ];
      cells.forEach((html, i) => {
        const td = tr.insertCell();
        td.innerHTML = html;
        if (i === 3) td.className = 'num';
      });
      tr.addEventListener('mouseenter', () => { state.hover = j; updatePanel(); draw(); });
      tr.addEventListener('mouseleave', () => { state.hover = null; updatePanel(); draw(); });
      tr.addEventListener('click', () => { state.selected = state.selected === j ? null : j; updatePanel(); draw(); });
    });
    const legend = document.getElementById('legend');
    const item = (label, paint) => {
      const li = document.createElement('li'), c = document.createElement('canvas'), dpr = window.devicePixelRatio || 1;
      c.width = 34 * dpr;
      c.height = 20 * dpr;
      c.style.width = '34px';
      c.style.height = '20px';
      const g = c.getContext('2d');
      g.scale(dpr, dpr);
      paint(g);
      li.appendChild(c);
      li.appendChild(document.createTextNode(label));
      legend.appendChild(li);
    };
    item('vehicle, heading (V\u2713: arrived)', (g) => vehicleGlyph(g, 10, 10, 0, COLORS[0], 1));
    item('path so far', (g) => {
      g.strokeStyle = COLORS[0];
      g.lineWidth = 2.2;
      g.beginPath();
      g.moveTo(3, 14);
      g.bezierCurveTo(12, 2, 20, 18, 31, 6);
      g.stroke();
    });
    item('start', (g) => startGlyph(g, 17, 10, COLORS[0]));
    item('goal', (g) => goalGlyph(g, 17, 10, COLORS[0]));
    item('sensor', (g) => sensorGlyph(g, 17, 11));
    item('detection radius (E\u1d62 = \u03b8)', (g) => {
      radiusStyle(g);
      g.beginPath();
      g.arc(17, 10, 8, 0, 2 * Math.PI);
      g.stroke();
    });
    item('obstacle (shown once sensed)', (g) => {
      obstacleStyle(g);
      g.fillRect(9, 3, 16, 14);
      g.strokeRect(9, 3, 16, 14);
    });
    item('detection of a vehicle', (g) => starGlyph(g, 17, 10, 8));
    item('current (arrows)', (g) => {
      g.strokeStyle = '#1d2a5a';
      g.fillStyle = '#1d2a5a';
      g.lineWidth = 1.3;
      arrow(g, 5, 10, 29, 10, 5);
    });
  }

  // ---- controls ----
  function frameOf(t) {
    return clamp(Math.round((t - D.t0) / STEP), 0, NF - 1);
  }
  function showTime() {
    clock.textContent = hm(state.t - D.t0) + ' / ' + hm(D.tf - D.t0);
  }
  function setTime(t, fromSlider) {
    state.t = clamp(t, D.t0, D.tf);
    if (!fromSlider) slider.value = String(frameOf(state.t));
    showTime();
  }
  function setPlaying(on) {
    state.playing = on;
    state.last = null;
    playButton.innerHTML = on ? '&#10074;&#10074; Pause' : '&#9654; Play';
    if (on) {
      if (state.t >= D.tf) setTime(D.t0);
      requestAnimationFrame(tick);
    }
  }
  function tick(ts) {
    if (!state.playing) return;
    if (state.last != null) setTime(state.t + ((ts - state.last) / 1000) * Number(speedSelect.value));
    state.last = ts;
    draw();
    if (state.t >= D.tf) setPlaying(false);
    else requestAnimationFrame(tick);
  }
  function vehicleNear(px, py) {
    let best = null, bestD = 16;
    D.vehicles.forEach((v, j) => {
      const q = vehicleAt(v, state.t);
      if (!q) return;
      const d = Math.hypot(X(q.x) - px, Y(q.y) - py);
      if (d < bestD) { bestD = d; best = j; }
    });
    return best;
  }

  slider.max = String(Math.max(0, NF - 1));
  slider.addEventListener('input', () => {
    setTime(frameTime(Number(slider.value)), true);
    draw();
  });
  playButton.addEventListener('click', () => setPlaying(!state.playing));
  heatBox.addEventListener('change', draw);
  currentBox.addEventListener('change', draw);
  canvas.addEventListener('mousemove', (e) => {
    const j = vehicleNear(e.offsetX, e.offsetY);
    if (j !== state.hover) { state.hover = j; updatePanel(); draw(); }
  });
  canvas.addEventListener('mouseleave', () => { state.hover = null; updatePanel(); draw(); });
  canvas.addEventListener('click', (e) => {
    state.selected = vehicleNear(e.offsetX, e.offsetY);
    updatePanel();
    draw();
  });
  document.addEventListener('keydown', (e) => {
    if (e.key === ' ' && e.target === document.body) { e.preventDefault(); setPlaying(!state.playing); }
  });
  window.addEventListener('resize', () => { layout(); draw(); });

  // ---- self-test (replay.html#selftest) ----
  function pixels() {
    return ctx.getImageData(0, 0, canvas.width, canvas.height).data;
  }
  function selftest() {
    const r = { ok: false };
    try {
      slider.value = '0';
      slider.dispatchEvent(new Event('input'));
      const a = pixels();
      let nonBackground = 0;
      for (let i = 0; i < a.length; i += 4) if (a[i] < 250 || a[i + 1] < 250 || a[i + 2] < 250) nonBackground++;
      const later = Math.max(1, Math.round((NF - 1) / 2));
      slider.value = String(later);
      slider.dispatchEvent(new Event('input'));
      const b = pixels();
      let changed = 0;
      for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) changed++;
      r.pixels = a.length / 4;
      r.non_background = nonBackground;
      r.slider_frame = Number(slider.value);
      r.shown_t = state.t;
      r.changed_pixels = changed;
      r.frame_changed = changed > 0;
      r.resources = performance.getEntriesByType('resource').length;
      r.frames = NF;
      r.vehicles = D.vehicles.length;
      r.sensors = D.sensors.length;
      r.obstacles = D.obstacles.length;
      r.page_errors = pageErrors.slice();
      r.ok = nonBackground > 0 && r.frame_changed && r.resources === 0 && r.page_errors.length === 0;
    } catch (e) {
      r.error = String((e && e.stack) || e);
    }
    const out = document.getElementById('selftest-result');
    out.textContent = JSON.stringify(r);
    out.hidden = false;
    document.title = 'selftest ' + (r.ok ? 'ok' : 'FAILED');
  }

  buildPanel();
  setColourRange();
  layout();
  setTime(hash.has('t') && isFinite(Number(hash.get('t'))) ? D.t0 + Number(hash.get('t')) : D.t0);
  draw();
  updatePanel();
  if (hash.has('selftest')) requestAnimationFrame(() => setTimeout(selftest, 0));
})();
