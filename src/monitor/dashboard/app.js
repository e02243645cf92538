// lyapcert monitor dashboard: listens to /events (server-sent events) and
// draws the status and four plots on canvases. No other network requests.
'use strict';

const COLORS = {
  certified: '#1a7f37',
  not_certified: '#cf222e',
  inconclusive: '#9a6700',
  not_run: '#57606a',
};
const LABELS = {
  certified: 'CERTIFIED',
  not_certified: 'ALERT: NOT CERTIFIED',
  inconclusive: 'INCONCLUSIVE',
  not_run: 'NOT RUN',
};
const AXIS_COLORS = ['#0969da', '#bf3989', '#1a7f37', '#9a6700', '#6639ba', '#0a7d8c'];
const MAX_HISTORY = 900;

const state = { history: [], latest: null, axis: 0 };

function fmt(x, digits = 3) {
  if (x === null || x === undefined || !Number.isFinite(x)) return '—';
  if (x === 0) return '0';
  const a = Math.abs(x);
  return a >= 1e4 || a < 1e-3 ? x.toExponential(digits - 1) : x.toPrecision(digits);
}

function setStatus(e) {
  const el = document.getElementById('status');
  const status = e.status in LABELS ? e.status : 'not_run';
  el.dataset.status = status;
  el.textContent = LABELS[status] + (e.window_full ? '' : ' (window filling)');
  const axes = e.axes || [];
  // A bound is a claim only when the window is certified.
  const bounds = status !== 'certified' ? [] :
    (e.ultimate_bound || []).map((b, k) => `${axes[k] || 'axis ' + (k + 1)} ≤ ${fmt(b)}`);
  document.getElementById('summary').textContent =
    `t = ${fmt(e.t, 6)} s · λmax = ${fmt(e.lambda_max)} 1/s · ε = ${fmt(e.epsilon)} · ` +
    `ultimate bound ${bounds.join(', ') || '—'} · violations ${fmt(100 * e.violation_rate)} % · ` +
    `${e.samples} samples · ${fmt(e.latency_ms)} ms`;
  document.getElementById('reason').textContent = e.reason || '';
  if (e.source) document.getElementById('source').textContent = e.source;
}

function prepare(canvas) {
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.font = '11px system-ui, sans-serif';
  return ctx;
}

function extent(values, symmetric) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (Number.isFinite(v)) {
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
  }
  if (!Number.isFinite(lo)) return [0, 1];
  if (symmetric) {
    const m = Math.max(Math.abs(lo), Math.abs(hi)) || 1;
    return [-m * 1.05, m * 1.05];
  }
  if (hi === lo) return [lo - 1, hi + 1];
  const pad = 0.05 * (hi - lo);
  return [lo - pad, hi + pad];
}

// A plot frame with a linear map from data to pixels.
function frame(ctx, canvas, xr, yr) {
  const m = { l: 56, r: 10, t: 10, b: 22 };
  const w = canvas.width - m.l - m.r;
  const h = canvas.height - m.t - m.b;
  const X = (x) => m.l + ((x - xr[0]) / (xr[1] - xr[0])) * w;
  const Y = (y) => m.t + h - ((y - yr[0]) / (yr[1] - yr[0])) * h;
  ctx.strokeStyle = '#d0d7de';
  ctx.strokeRect(m.l, m.t, w, h);
  ctx.fillStyle = '#57606a';
  ctx.textAlign = 'right';
  for (let i = 0; i <= 4; i++) {
    const y = yr[0] + ((yr[1] - yr[0]) * i) / 4;
    ctx.fillText(fmt(y), m.l - 4, Y(y) + 3);
  }
  ctx.textAlign = 'center';
  for (let i = 0; i <= 4; i++) {
    const x = xr[0] + ((xr[1] - xr[0]) * i) / 4;
    ctx.fillText(fmt(x, 4), X(x), canvas.height - 6);
  }
  return { X, Y, m, w, h };
}

function polyline(ctx, xs, ys, X, Y, color) {
  ctx.strokeStyle = color;
  ctx.lineWidth = 1.3;
  ctx.beginPath();
  let started = false;
  for (let i = 0; i < xs.length; i++) {
    if (!Number.isFinite(xs[i]) || !Number.isFinite(ys[i])) {
      started = false;
      continue;
    }
    if (started) ctx.lineTo(X(xs[i]), Y(ys[i]));
    else ctx.moveTo(X(xs[i]), Y(ys[i]));
    started = true;
  }
  ctx.stroke();
}

const ALERT_COLOR = '#cf222e';

// The times of the alerts in the history (evaluations that raised one).
function alertTimes() {
  return state.history.filter((e) => e.alert).map((e) => e.t);
}

// Red vertical marks at the alert times inside the plot's time range.
function markAlerts(ctx, f, xr, canvas) {
  const marks = alertTimes().filter((t) => t >= xr[0] && t <= xr[1]);
  ctx.save();
  ctx.strokeStyle = ALERT_COLOR;
  ctx.fillStyle = ALERT_COLOR;
  ctx.lineWidth = 2;
  ctx.textAlign = 'left';
  for (const t of marks) {
    const x = f.X(t);
    ctx.beginPath();
    ctx.moveTo(x, f.m.t);
    ctx.lineTo(x, f.m.t + f.h);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x - 5, f.m.t);
    ctx.lineTo(x + 5, f.m.t);
    ctx.lineTo(x, f.m.t + 7);
    ctx.closePath();
    ctx.fill();
    ctx.fillText('ALERT', x + 4, f.m.t + 16);
  }
  ctx.restore();
  canvas.dataset.alertMarks = JSON.stringify(marks);
}

function updateAlerts() {
  const times = alertTimes();
  const el = document.getElementById('alerts');
  el.dataset.count = String(times.length);
  el.textContent = times.length === 0 ? '' :
    `Alerts: ${times.map((t) => 't = ' + fmt(t, 6) + ' s').join(', ')}`;
}

function drawInput() {
  const canvas = document.getElementById('input-plot');
  const ctx = prepare(canvas);
  const e = state.latest;
  if (!e || !e.recent || e.recent.t.length === 0) return;
  const t = e.recent.t;
  const xr = extent(t, false);
  const f = frame(ctx, canvas, xr, [-1.05, 1.05]);
  const w = e.recent.w || [];
  const names = e.recent.w_names || [];
  ctx.fillStyle = '#57606a';
  ctx.textAlign = 'left';
  if (w.length === 0) {
    ctx.fillText('no input: the reference rests in this window (or errors are given)',
      f.m.l + 6, f.m.t + 14);
  }
  w.forEach((series, j) => {
    let peak = 0;
    for (const v of series) if (Number.isFinite(v)) peak = Math.max(peak, Math.abs(v));
    const scaled = series.map((v) => (peak > 0 ? v / peak : 0));
    const color = AXIS_COLORS[j % AXIS_COLORS.length];
    polyline(ctx, t, scaled, f.X, f.Y, color);
    ctx.fillStyle = color;
    ctx.fillText(`${names[j] || 'w' + (j + 1)} (max |w| ${fmt(peak)})`, f.m.l + 6, f.m.t + 14 + 13 * j);
  });
  markAlerts(ctx, f, xr, canvas);
}

function drawError() {
  const canvas = document.getElementById('error-plot');
  const ctx = prepare(canvas);
  const e = state.latest;
  if (!e || !e.recent || e.recent.t.length === 0) return;
  const t = e.recent.t;
  const all = [].concat(...e.recent.e);
  const xr = extent(t, false);
  const f = frame(ctx, canvas, xr, extent(all, true));
  markAlerts(ctx, f, xr, canvas);
  ctx.strokeStyle = '#afb8c1';
  ctx.beginPath();
  ctx.moveTo(f.m.l, f.Y(0));
  ctx.lineTo(f.m.l + f.w, f.Y(0));
  ctx.stroke();
  e.recent.e.forEach((series, k) => polyline(ctx, t, series, f.X, f.Y, AXIS_COLORS[k % AXIS_COLORS.length]));
  (e.ultimate_bound || []).forEach((b, k) => {
    if (!Number.isFinite(b) || e.status !== 'certified') return;
    ctx.setLineDash([4, 3]);
    ctx.strokeStyle = AXIS_COLORS[k % AXIS_COLORS.length];
    for (const s of [b, -b]) {
      ctx.beginPath();
      ctx.moveTo(f.m.l, f.Y(s));
      ctx.lineTo(f.m.l + f.w, f.Y(s));
      ctx.stroke();
    }
    ctx.setLineDash([]);
  });
}

// V restricted to the (e_k, ė_k) plane: the 2x2 block of Q.
function planeBlock(q, k, m) {
  return [q[k][k], q[k][m + k], q[m + k][k], q[m + k][m + k]];
}

function ellipse(ctx, a, c, X, Y) {
  // Points with [x y] A [x y]^T = c, from the eigen-decomposition of A.
  const [p, r, , s] = a;
  const tr = p + s;
  const det = p * s - r * r;
  const disc = Math.sqrt(Math.max(0, (tr * tr) / 4 - det));
  const l1 = tr / 2 + disc;
  const l2 = tr / 2 - disc;
  if (!(l2 > 0) || !(c > 0)) return;
  const angle = Math.abs(r) < 1e-300 ? (p >= s ? 0 : Math.PI / 2) : Math.atan2(l1 - p, r);
  const ux = Math.cos(angle);
  const uy = Math.sin(angle);
  ctx.beginPath();
  for (let i = 0; i <= 96; i++) {
    const th = (2 * Math.PI * i) / 96;
    const u = Math.sqrt(c / l1) * Math.cos(th);
    const v = Math.sqrt(c / l2) * Math.sin(th);
    const x = u * ux - v * uy;
    const y = u * uy + v * ux;
    if (i === 0) ctx.moveTo(X(x), Y(y));
    else ctx.lineTo(X(x), Y(y));
  }
  ctx.closePath();
}

function drawPhase() {
  const canvas = document.getElementById('phase-plot');
  const ctx = prepare(canvas);
  const e = state.latest;
  if (!e || !e.recent || e.recent.t.length === 0) return;
  const k = Math.min(state.axis, e.recent.e.length - 1);
  const xs = e.recent.e[k];
  const ys = e.recent.e_dot[k];
  const f = frame(ctx, canvas, extent(xs, true), extent(ys, true));
  const m = e.recent.e.length;
  if (e.q && e.q.length === 2 * m) {
    const a = planeBlock(e.q, k, m);
    let vmax = 0;
    for (let i = 0; i < xs.length; i++) {
      const v = a[0] * xs[i] * xs[i] + 2 * a[1] * xs[i] * ys[i] + a[3] * ys[i] * ys[i];
      if (Number.isFinite(v)) vmax = Math.max(vmax, v);
    }
    if (e.level > 0 && e.status === 'certified') {
      ellipse(ctx, a, e.level, f.X, f.Y);
      ctx.fillStyle = 'rgba(26,127,55,0.15)';
      ctx.fill();
      ctx.strokeStyle = COLORS.certified;
      ctx.lineWidth = 1.5;
      ctx.stroke();
    }
    ctx.strokeStyle = '#8c959f';
    ctx.lineWidth = 0.8;
    for (const frac of [1, 0.25, 0.0625]) {
      ellipse(ctx, a, vmax * frac, f.X, f.Y);
      ctx.stroke();
    }
  }
  ctx.fillStyle = AXIS_COLORS[k % AXIS_COLORS.length];
  for (let i = 0; i < xs.length; i++) {
    const alpha = 0.15 + (0.85 * i) / xs.length;
    ctx.globalAlpha = alpha;
    ctx.fillRect(f.X(xs[i]) - 1.5, f.Y(ys[i]) - 1.5, 3, 3);
  }
  ctx.globalAlpha = 1;
  ctx.fillStyle = '#57606a';
  ctx.textAlign = 'left';
  ctx.fillText(`${(e.axes || [])[k] || 'e'}  (horizontal: e, vertical: ė)`, f.m.l + 6, f.m.t + 12);
}

function drawHistory(id, pick, count) {
  const canvas = document.getElementById(id);
  const ctx = prepare(canvas);
  const h = state.history;
  if (h.length === 0) return;
  const t = h.map((e) => e.t);
  const series = [];
  for (let k = 0; k < count; k++) series.push(h.map((e) => pick(e, k)));
  const xr = extent(t, false);
  const f = frame(ctx, canvas, xr, extent([0].concat(...series), false));
  // Status bands behind the curves.
  for (let i = 0; i < h.length; i++) {
    const x0 = f.X(i === 0 ? t[0] : (t[i - 1] + t[i]) / 2);
    const x1 = f.X(i === h.length - 1 ? t[i] : (t[i] + t[i + 1]) / 2);
    ctx.fillStyle = COLORS[h[i].status] || COLORS.not_run;
    ctx.globalAlpha = 0.12;
    ctx.fillRect(x0, f.m.t, Math.max(1, x1 - x0), f.h);
  }
  ctx.globalAlpha = 1;
  series.forEach((s, k) => polyline(ctx, t, s, f.X, f.Y, AXIS_COLORS[k % AXIS_COLORS.length]));
  markAlerts(ctx, f, xr, canvas);
}

function redraw() {
  updateAlerts();
  drawError();
  drawInput();
  drawPhase();
  drawHistory('lambda-plot', (e) => e.lambda_max, 1);
  const m = state.latest && state.latest.ultimate_bound ? state.latest.ultimate_bound.length : 0;
  drawHistory('bound-plot', (e, k) => (e.status === 'certified' ? e.ultimate_bound[k] : NaN), m);
}

function updateAxes(e) {
  const select = document.getElementById('axis');
  const axes = e.axes || [];
  if (select.options.length !== axes.length) {
    select.innerHTML = '';
    axes.forEach((name, k) => {
      const option = document.createElement('option');
      option.value = String(k);
      option.textContent = name;
      select.appendChild(option);
    });
    select.parentElement.hidden = axes.length < 2;
  }
}

function onEvaluation(e) {
  state.latest = e;
  const last = state.history[state.history.length - 1];
  if (!last || last.t !== e.t) state.history.push(e);
  if (state.history.length > MAX_HISTORY) state.history.splice(0, state.history.length - MAX_HISTORY);
  updateAxes(e);
  setStatus(e);
  redraw();
}

function connect() {
  const indicator = document.getElementById('connection');
  const events = new EventSource('/events');
  events.onopen = () => {
    indicator.dataset.state = 'open';
    indicator.textContent = 'live';
  };
  events.onerror = () => {
    indicator.dataset.state = 'closed';
    indicator.textContent = 'disconnected (retrying)';
  };
  events.addEventListener('history', (msg) => {
    state.history = JSON.parse(msg.data);
  });
  events.addEventListener('evaluation', (msg) => onEvaluation(JSON.parse(msg.data)));
}

document.getElementById('axis').addEventListener('change', (ev) => {
  state.axis = Number(ev.target.value);
  redraw();
});
connect();
