// lyapcert report: the chart definitions (Apache ECharts options), shared by
// the HTML page (page.js, canvas, interactive) and the static figures
// (plots.cjs, server-side SVG). Pure functions of the certificate and of the
// plotted series; every number about the certificate is read from it.
(function (root, factory) {
  if (typeof module === 'object' && module.exports) {
    module.exports = factory();
  } else {
    root.LyapcertCharts = factory();
  }
})(typeof self !== 'undefined' ? self : this, function () {
  'use strict';

  // Unquoted family names: ECharts' SVG output does not escape quotes.
  const FONT = 'system-ui, -apple-system, Segoe UI, Noto Sans, DejaVu Sans, Helvetica, Arial, sans-serif';
  const INK = '#1f2328';
  const MUTED = '#59636e';
  const GRID_LINE = '#eef1f4';
  const GOOD = '#1a7f37';
  const BAD = '#cf222e';
  const ACCENT = '#0969da';
  const WITNESS = 'rgba(207, 34, 46, 0.10)';
  const PALETTE = ['#0969da', '#bf3989', '#1a7f37', '#9a6700', '#8250df', '#0a7f8c', '#cf222e', '#59636e'];
  // Blue (decreasing) through grey to red; a grey middle keeps points near
  // V̇ + λV = 0 visible on white.
  const DIVERGING = ['#2166ac', '#4393c3', '#92c5de', '#b4b9bf', '#f4a582', '#d6604d', '#b2182b'];
  const HEAT = ['#2166ac', '#67a9cf', '#d1e5f0', '#f7f7f7', '#fddbc7', '#ef8a62', '#b2182b'];

  // Shortest readable form with 4 significant digits; the page and the
  // browser test rely on parseFloat(fmt(x)) being within 5e-4 relative of x.
  function fmt(x) {
    if (x === null || x === undefined) return '—';
    if (typeof x !== 'number') return String(x);
    if (!isFinite(x)) return x > 0 ? '∞' : (x < 0 ? '−∞' : 'NaN');
    if (x === 0) return '0';
    const a = Math.abs(x);
    if (Number.isInteger(x) && a < 1e15) return String(x);
    if (a >= 1e4 && a < 1e6) return String(Math.round(x));
    if (a >= 1e-3 && a < 1e4) {
      let s = x.toPrecision(4);
      if (s.indexOf('e') < 0 && s.indexOf('.') >= 0) s = s.replace(/0+$/, '').replace(/\.$/, '');
      return s;
    }
    return x.toExponential(3).replace(/\.?0+e/, 'e').replace('e+', 'e');
  }

  // "e_z" -> "e_z", "de_z" -> "ė_z" (the certificate's state names).
  function prettyState(name) {
    if (typeof name !== 'string') return String(name);
    if (name.startsWith('de_')) return 'ė_' + name.slice(3);
    if (name.startsWith('dde_')) return 'ë_' + name.slice(4);
    return name;
  }

  function withUnit(label, unit) {
    return unit ? label + ' [' + unit + ']' : label;
  }

  function rateUnit(unit, timeUnit, power) {
    const t = timeUnit || 's';
    const p = power === 2 ? t + '²' : t;
    return unit ? unit + '/' + p : '1/' + p;
  }

  function zip(xs, ys) {
    const n = Math.min(xs.length, ys.length);
    const out = new Array(n);
    for (let i = 0; i < n; ++i) out[i] = [xs[i], ys[i]];
    return out;
  }

  function finite(x) {
    return typeof x === 'number' && isFinite(x);
  }

  // --- small linear algebra on the certificate's Q ------------------------

  function inverse(a) {
    const n = a.length;
    const m = a.map((row, i) => row.concat(Array.from({ length: n }, (_, j) => (i === j ? 1 : 0))));
    for (let c = 0; c < n; ++c) {
      let p = c;
      for (let r = c + 1; r < n; ++r) if (Math.abs(m[r][c]) > Math.abs(m[p][c])) p = r;
      if (m[p][c] === 0) return null;
      [m[c], m[p]] = [m[p], m[c]];
      const d = m[c][c];
      for (let j = 0; j < 2 * n; ++j) m[c][j] /= d;
      for (let r = 0; r < n; ++r) {
        if (r === c) continue;
        const f = m[r][c];
        if (f === 0) continue;
        for (let j = 0; j < 2 * n; ++j) m[r][j] -= f * m[c][j];
      }
    }
    return m.map((row) => row.slice(n));
  }

  function sub2(a, i, j) {
    return [[a[i][i], a[i][j]], [a[j][i], a[j][j]]];
  }

  // Points y on the ellipse yᵀPy = level (P 2x2 symmetric positive definite).
  function ellipse(p, level, count, phase) {
    const r11 = Math.sqrt(p[0][0]);
    const r21 = p[1][0] / r11;
    const r22 = Math.sqrt(p[1][1] - r21 * r21);
    if (!(r11 > 0) || !(r22 > 0) || !(level > 0)) return [];
    const s = Math.sqrt(level);
    const pts = [];
    const k = count || 241;
    for (let i = 0; i < k; ++i) {
      const th = (phase || 0) + (2 * Math.PI * i) / (k - 1);
      const y2 = (s * Math.sin(th)) / r22;
      const y1 = (s * Math.cos(th) - r21 * y2) / r11;
      pts.push([y1, y2]);
    }
    return pts;
  }

  // The (e_k, ė_k) slice of V (other components 0) and the projection of
  // {V ≤ level} onto (e_k, ė_k): {y : yᵀ((Q⁻¹)_SS)⁻¹y ≤ level}. The
  // projection's extent in e_k is sqrt(level·(Q⁻¹)_kk), the ultimate bound.
  function axisGeometry(cert, k) {
    const m = cert.axes.length;
    const q = cert.Q;
    const qi = inverse(q);
    const slice = sub2(q, k, m + k);
    const proj = qi ? inverse(sub2(qi, k, m + k)) : null;
    return { slice: slice, projection: proj };
  }

  function quantile(values, p) {
    const v = values.filter(finite).sort((a, b) => a - b);
    if (v.length === 0) return 0;
    const pos = p * (v.length - 1);
    const lo = Math.floor(pos);
    const hi = Math.min(v.length - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (pos - lo);
  }

  // --- shared option parts -----------------------------------------------

  function base(opts) {
    const o = {
      animation: false,
      backgroundColor: opts.static ? '#ffffff' : 'transparent',
      color: PALETTE,
      textStyle: { fontFamily: FONT, color: INK },
      legend: { top: 0, left: 'center', textStyle: { color: INK, fontSize: 12 }, itemWidth: 18, itemHeight: 10 },
    };
    if (!opts.static) {
      o.toolbox = {
        right: 8,
        top: 0,
        itemSize: 13,
        feature: { dataZoom: { yAxisIndex: 'none', title: { zoom: 'box zoom', back: 'undo zoom' } }, restore: { title: 'reset' }, saveAsImage: { title: 'PNG', pixelRatio: 2 } },
      };
    }
    return o;
  }

  function valueAxis(name, extra) {
    return Object.assign({
      type: 'value',
      name: name,
      nameLocation: 'middle',
      nameGap: 44,
      nameTextStyle: { color: MUTED, fontSize: 12 },
      scale: true,
      axisLine: { lineStyle: { color: '#8c959f' } },
      axisLabel: { color: MUTED, fontSize: 11, formatter: (v) => fmt(v) },
      splitLine: { lineStyle: { color: GRID_LINE } },
    }, extra || {});
  }

  function timeAxis(data, extra) {
    return valueAxis(withUnit('time', data.time_unit), Object.assign({ nameGap: 26, scale: false, min: 'dataMin', max: 'dataMax' }, extra || {}));
  }

  function zooms(opts, xAxisIndex) {
    if (opts.static) return [];
    return [
      { type: 'inside', xAxisIndex: xAxisIndex, filterMode: 'none' },
      { type: 'slider', xAxisIndex: xAxisIndex, filterMode: 'none', height: 18, bottom: 6, borderColor: '#d1d9e0', textStyle: { fontSize: 10 } },
    ];
  }

  function line(name, points, extra) {
    return Object.assign({
      type: 'line', name: name, data: points, showSymbol: false, symbol: 'none',
      lineStyle: { width: 1.3 }, emphasis: { disabled: true }, large: true, clip: true,
    }, extra || {});
  }

  function witnessSpans(cert) {
    const w = cert.convex && Array.isArray(cert.convex.witness) ? cert.convex.witness : [];
    if (cert.verdict === 'certified') return [];
    return w.filter((s) => finite(s.begin) && finite(s.end));
  }

  function witnessArea(cert) {
    const spans = witnessSpans(cert);
    if (spans.length === 0) return undefined;
    return {
      silent: true,
      itemStyle: { color: WITNESS },
      label: { show: false },
      data: spans.map((s) => [{ xAxis: s.begin, name: 'witness' }, { xAxis: Math.max(s.end, s.begin) }]),
    };
  }

  function violationSeries(name, points, extra) {
    return Object.assign({
      type: 'scatter', name: name, data: points, symbolSize: 4, large: points.length > 2000,
      itemStyle: { color: BAD, opacity: 0.85 }, z: 5, emphasis: { disabled: true },
    }, extra || {});
  }

  function axisTooltip(opts) {
    if (opts.static) return undefined;
    return {
      trigger: 'axis',
      axisPointer: { type: 'line', snap: false, lineStyle: { color: '#8c959f' } },
      valueFormatter: (v) => fmt(v),
      confine: true,
    };
  }

  // --- the figures ---------------------------------------------------------

  function signalsChart(cert, data, k, opts) {
    const ax = data.axes[k];
    const s = ax.signals;
    const o = base(opts);
    o.grid = { left: 70, right: 24, top: 34, bottom: opts.static ? 44 : 70 };
    o.tooltip = axisTooltip(opts);
    o.xAxis = timeAxis(data);
    o.yAxis = valueAxis(withUnit(ax.name, ax.unit));
    o.dataZoom = zooms(opts, 0);
    o.series = [
      line('reference r', zip(s.t, s.r), { lineStyle: { width: 1.4, type: 'dashed', color: MUTED }, itemStyle: { color: MUTED }, markArea: witnessArea(cert) }),
      line('state x', zip(s.t, s.x), { lineStyle: { width: 1.4, color: ACCENT }, itemStyle: { color: ACCENT } }),
    ];
    return {
      id: 'signals-' + k, title: 'Reference and state — ' + ax.name, option: o, tall: true,
      caption: 'The logged reference r and measured state x' + (witnessSpans(cert).length ? '; shaded: time spans the convex witness weighs (no quadratic V can decrease there).' : '.'),
    };
  }

  function errorChart(cert, data, k, opts) {
    const ax = data.axes[k];
    const s = ax.error;
    const o = base(opts);
    const bottom = opts.static ? 40 : 66;
    o.grid = [
      { left: 78, right: 24, top: 34, height: '22%' },
      { left: 78, right: 24, top: '38%', height: '22%' },
      { left: 78, right: 24, top: '68%', bottom: bottom },
    ];
    o.tooltip = axisTooltip(opts);
    o.axisPointer = { link: [{ xAxisIndex: 'all' }] };
    o.xAxis = [0, 1, 2].map((g) => timeAxis(data, { gridIndex: g, name: g === 2 ? withUnit('time', data.time_unit) : '', axisLabel: { show: g === 2, color: MUTED, fontSize: 11, formatter: (v) => fmt(v) } }));
    o.yAxis = [
      valueAxis(withUnit('e', ax.unit), { gridIndex: 0, nameGap: 52 }),
      valueAxis(withUnit('ė', rateUnit(ax.unit, data.time_unit, 1)), { gridIndex: 1, nameGap: 52 }),
      valueAxis(withUnit('ë', rateUnit(ax.unit, data.time_unit, 2)), { gridIndex: 2, nameGap: 52 }),
    ];
    o.dataZoom = zooms(opts, [0, 1, 2]);
    const area = witnessArea(cert);
    const bound = (cert.ultimate_bound || [])[k];
    const boundLine = bound && finite(bound.bound) && bound.bound > 0 ? {
      silent: true, symbol: 'none',
      lineStyle: { color: GOOD, type: 'dashed', width: 1.2 },
      label: { formatter: (p) => (p.value > 0 ? '+bound' : '−bound'), color: GOOD, fontSize: 10 },
      data: [{ yAxis: bound.bound, label: { position: 'insideEndTop' } }, { yAxis: -bound.bound, label: { position: 'insideEndBottom' } }],
    } : undefined;
    o.series = [
      line('e = r − x', zip(s.t, s.e), { xAxisIndex: 0, yAxisIndex: 0, itemStyle: { color: ACCENT }, lineStyle: { width: 1.3, color: ACCENT }, markArea: area, markLine: boundLine }),
      line('ė (estimated)', zip(s.t, s.de), { xAxisIndex: 1, yAxisIndex: 1, itemStyle: { color: PALETTE[1] }, lineStyle: { width: 1.2, color: PALETTE[1] }, markArea: area }),
      line('ë (estimated)', zip(s.t, s.dde), { xAxisIndex: 2, yAxisIndex: 2, itemStyle: { color: PALETTE[4] }, lineStyle: { width: 1.1, color: PALETTE[4] }, markArea: area }),
    ];
    const v = data.violations;
    if (v.t.length > 0) o.series.push(violationSeries('violations', zip(v.t, v.e[k]), { xAxisIndex: 0, yAxisIndex: 0 }));
    return {
      id: 'error-' + k, title: 'Tracking error and its estimated derivatives — ' + ax.name, option: o, tall: true,
      caption: 'e = r − x with ė and ë from the local-polynomial differentiator; green dashed: ± the ultimate bound; red: samples that violate V̇ + λV ≤ ε outside the claimed set.',
    };
  }

  function phaseChart(cert, data, k, opts) {
    const ax = data.axes[k];
    const p = ax.phase;
    const m = cert.axes.length;
    const geo = axisGeometry(cert, k);
    const o = base(opts);
    o.grid = { left: 78, right: 110, top: 34, bottom: 52 };
    o.xAxis = valueAxis(withUnit('e_' + ax.name, ax.unit), { nameGap: 28 });
    o.yAxis = valueAxis(withUnit('ė_' + ax.name, rateUnit(ax.unit, data.time_unit, 1)), { nameGap: 56 });
    // Colour by a signed log of V̇ + λV: it spans decades between the
    // noise floor and the transients, and its sign is what matters.
    let c0 = quantile(p.c.map(Math.abs), 0.5);
    if (!(c0 > 0)) c0 = 1;
    const slog = (c) => Math.sign(c) * Math.log10(1 + Math.abs(c) / c0);
    const unslog = (v) => Math.sign(v) * c0 * (Math.pow(10, Math.abs(v)) - 1);
    const points = new Array(p.e.length);
    for (let i = 0; i < p.e.length; ++i) points[i] = [p.e[i], p.de[i], p.c[i], p.t[i], slog(p.c[i])];
    let a = quantile(points.map((q) => Math.abs(q[4])), 0.99);
    if (!(a > 0)) a = 1;
    o.visualMap = {
      type: 'continuous', dimension: 4, seriesIndex: 0, min: -a, max: a, calculable: !opts.static,
      right: 6, top: 'middle', itemHeight: 160, itemWidth: 12,
      text: ['V̇+λV > 0', 'V̇+λV < 0'], textGap: 8, textStyle: { color: MUTED, fontSize: 11 },
      inRange: { color: DIVERGING }, formatter: (v) => fmt(unslog(v)),
    };
    if (!opts.static) {
      o.tooltip = {
        trigger: 'item', confine: true,
        formatter: (it) => {
          if (it.seriesType !== 'scatter' || !Array.isArray(it.value)) return it.seriesName;
          const d = it.value;
          return 't = ' + fmt(d[3]) + ' ' + (data.time_unit || '') + '<br>e = ' + fmt(d[0]) + '<br>ė = ' + fmt(d[1]) +
            (d.length > 2 ? '<br>V̇+λV = ' + fmt(d[2]) : '');
        },
      };
      o.dataZoom = [{ type: 'inside', xAxisIndex: 0, filterMode: 'none' }, { type: 'inside', yAxisIndex: 0, filterMode: 'none' }];
    }
    o.series = [{
      type: 'scatter', name: 'samples', data: points, symbolSize: 3.5, large: points.length > 4000, largeThreshold: 4000,
      itemStyle: { opacity: 0.9 }, emphasis: { disabled: true }, z: 2,
    }];
    // Level sets of V in the slice, geometric between the claimed level and v_max.
    const level = cert.level;
    const vmax = cert.v_max;
    let levels = [];
    if (finite(level) && level > 0 && finite(vmax) && vmax > level) {
      for (let j = 1; j <= 4; ++j) levels.push(level * Math.pow(vmax / level, j / 4));
    } else if (finite(vmax) && vmax > 0) {
      levels = [vmax / 64, vmax / 16, vmax / 4, vmax];
    }
    levels.forEach((c, j) => {
      // Each curve starts (and is labelled) at another angle so labels do not collide.
      o.series.push(line('level sets of V', ellipse(geo.slice, c, 241, 0.35 + 0.42 * j), {
        lineStyle: { width: 1, color: '#8c959f', type: 'dashed' }, itemStyle: { color: '#8c959f' }, z: 3,
        endLabel: { show: true, formatter: 'V=' + fmt(c), color: MUTED, fontSize: 10 },
      }));
    });
    let boundExtent = null;
    if (finite(level) && level > 0 && geo.projection) {
      const pts = ellipse(geo.projection, level);
      boundExtent = pts.reduce((mx, q) => Math.max(mx, Math.abs(q[0])), 0);
      o.series.push(line('ultimate bound {V ≤ level}', pts, { lineStyle: { width: 2.2, color: GOOD }, itemStyle: { color: GOOD }, z: 4 }));
    }
    const v = data.violations;
    if (v.t.length > 0) {
      o.series.push(violationSeries('violations', zip(v.e[k], v.de[k]), {
        symbol: 'circle', symbolSize: 6, itemStyle: { color: 'rgba(0,0,0,0)', borderColor: BAD, borderWidth: 1.2 },
      }));
    }
    const sliceNote = m > 1
      ? ' With ' + m + ' axes the dashed level sets are the slice of V through (e_' + ax.name + ', ė_' + ax.name + ') with the other components at 0; the green curve is the projection of {V ≤ level} onto this plane, whose half-width is the ultimate bound.'
      : ' Dashed: level sets of V; green: the claimed set {V ≤ level}, whose half-width in e is the ultimate bound.';
    return {
      id: 'phase-' + k, title: 'Phase plane (e, ė) — ' + ax.name, option: o, boundExtent: boundExtent,
      caption: 'Samples coloured by V̇ + λV (blue: V decreasing faster than the rate λ, red: not); red rings: violations.' + sliceNote,
    };
  }

  function decreaseChart(cert, data, opts) {
    const d = data.decrease;
    const o = base(opts);
    const bottom = opts.static ? 40 : 66;
    o.grid = [
      { left: 78, right: 120, top: 34, height: '46%' },
      { left: 78, right: 120, top: '64%', bottom: bottom },
    ];
    o.tooltip = axisTooltip(opts);
    o.axisPointer = { link: [{ xAxisIndex: 'all' }] };
    o.xAxis = [
      timeAxis(data, { gridIndex: 0, name: '', axisLabel: { show: false } }),
      timeAxis(data, { gridIndex: 1 }),
    ];
    const tu = data.time_unit || 's';
    o.yAxis = [
      valueAxis('V̇ + λV [V/' + tu + ']', { gridIndex: 0, nameGap: 56 }),
      valueAxis('V (log)', { gridIndex: 1, type: 'log', scale: false, nameGap: 56, axisLabel: { color: MUTED, fontSize: 11, formatter: (v) => fmt(v) } }),
    ];
    const eq = cert.epsilon_quantiles || {};
    const refs = [];
    if (finite(cert.epsilon)) refs.push({ name: 'ε', yAxis: cert.epsilon, lineStyle: { color: BAD, width: 1.6, type: 'solid' }, label: { formatter: 'ε = ' + fmt(cert.epsilon), color: BAD } });
    [['q50', '#8c959f'], ['q90', '#6e7781'], ['q99', '#424a53']].forEach(([key, color]) => {
      if (finite(eq[key])) refs.push({ name: key, yAxis: eq[key], lineStyle: { color: color, type: 'dashed', width: 1 }, label: { formatter: key + ' = ' + fmt(eq[key]), color: color } });
    });
    const area = witnessArea(cert);
    o.series = [
      line('V̇ + λV', zip(d.t, d.c), {
        xAxisIndex: 0, yAxisIndex: 0, itemStyle: { color: '#424a53' }, lineStyle: { width: 1, color: '#424a53' }, markArea: area,
        markLine: { silent: true, symbol: 'none', label: { position: 'end', fontSize: 10 }, data: refs },
      }),
    ];
    const vPoints = zip(d.t, d.V.map((x) => (x > 0 ? x : null)));
    const levelLine = finite(cert.level) && cert.level > 0 ? {
      silent: true, symbol: 'none', label: { position: 'end', fontSize: 10, formatter: 'level = ' + fmt(cert.level), color: GOOD },
      lineStyle: { color: GOOD, width: 1.6 }, data: [{ yAxis: cert.level }],
    } : undefined;
    o.series.push(line('V', vPoints, { xAxisIndex: 1, yAxisIndex: 1, connectNulls: false, itemStyle: { color: ACCENT }, lineStyle: { width: 1.2, color: ACCENT }, markLine: levelLine, markArea: area }));
    const v = data.violations;
    if (v.t.length > 0) {
      o.series.push(violationSeries('violations', zip(v.t, v.c), { xAxisIndex: 0, yAxisIndex: 0 }));
      o.series.push(violationSeries('violations', zip(v.t, v.V.map((x) => (x > 0 ? x : null))), { xAxisIndex: 1, yAxisIndex: 1 }));
    }
    // Open on the body of the distribution: a transient's few huge values
    // would flatten the quantile lines; zoom out to see all.
    const lo = Math.min(quantile(d.c, 0.005), finite(eq.q50) ? eq.q50 : 0, 0);
    const hi = Math.max(quantile(d.c, 0.995), finite(cert.epsilon) ? cert.epsilon : 0, finite(eq.q99) ? eq.q99 : 0);
    const pad = 0.12 * (hi - lo || 1);
    const zoomY = { type: 'inside', yAxisIndex: 0, filterMode: 'none', startValue: lo - pad, endValue: hi + pad, zoomOnMouseWheel: 'shift', moveOnMouseMove: 'shift' };
    o.dataZoom = zooms(opts, [0, 1]).concat(opts.static ? [] : [zoomY]);
    if (opts.static) {
      o.yAxis[0].min = lo - pad;
      o.yAxis[0].max = hi + pad;
      o.yAxis[0].axisLabel = Object.assign({}, o.yAxis[0].axisLabel, { showMinLabel: false, showMaxLabel: false });
    }
    return {
      id: 'decrease', title: 'Decrease condition V̇ + λV over time', option: o, tall: true, wide: true,
      caption: 'Top: V̇ + λV per sample with ε = λ·level (red) and the q50/q90/q99 quantiles over all samples; the view opens on the 0.5–99.5 % range (shift + wheel zooms the value axis). Bottom: V on a log scale with the claimed level; violations (red) are samples above the level where V̇ + λV > ε.',
    };
  }

  function trainingChart(cert, data, opts) {
    const runs = cert.learning && Array.isArray(cert.learning.runs) ? cert.learning.runs : [];
    if (runs.length === 0) return null;
    const o = base(opts);
    o.grid = { left: 78, right: 24, top: 40, bottom: opts.static ? 44 : 70 };
    o.tooltip = axisTooltip(opts);
    o.xAxis = valueAxis('epoch', { nameGap: 26, min: 0, scale: false, minInterval: 1 });
    o.yAxis = valueAxis('mean hinge loss (log)', { type: 'log', scale: false, nameGap: 56, axisLabel: { color: MUTED, fontSize: 11, formatter: (v) => fmt(v) } });
    o.dataZoom = zooms(opts, 0);
    const best = cert.learning.best_run;
    o.series = runs.map((r, i) => {
      const loss = Array.isArray(r.loss) ? r.loss : [];
      const pts = loss.map((x, e) => [e, finite(x) && x > 0 ? x : null]);
      const isBest = i === best;
      const color = isBest ? ACCENT : PALETTE[(i % (PALETTE.length - 1)) + 1];
      return line('run ' + i + (isBest ? ' (best)' : '') + (r.accepted === false ? ' rejected' : ''), pts, {
        itemStyle: { color: color },
        lineStyle: { width: isBest ? 2.4 : 1.1, color: color, type: r.accepted === false ? 'dashed' : 'solid', opacity: isBest ? 1 : 0.75 },
        z: isBest ? 4 : 2,
      });
    });
    // The exact minimum of the learner's own loss (convex solve, neural method); 0 cannot show on a log axis.
    const cx = cert.convex;
    const ref = cx && cx.hinge_status === 'optimal' && finite(cx.hinge_optimum) && cx.hinge_optimum > 0 ? cx.hinge_optimum : null;
    if (ref !== null && o.series.length > 0) {
      o.series[0].markLine = {
        silent: true, symbol: 'none', lineStyle: { color: GOOD, width: 1.6, type: 'dashed' },
        label: { formatter: 'exact optimum ' + fmt(ref), color: GOOD, position: 'insideEndTop' }, data: [{ yAxis: ref }],
      };
    }
    return {
      id: 'training', title: 'Training loss of every restart', option: o,
      caption: 'Mean hinge loss per epoch of each restart (' + (cert.method || '') + ' learner); the best run is drawn bold' +
        (ref !== null ? ', the green line is the exact optimum of the same loss (convex solve)' : '') + '. Only the verifier decides the verdict.',
    };
  }

  function qChart(cert, data, opts) {
    const q = cert.Q;
    const n = q.length;
    const names = (cert.state || []).map(prettyState);
    const cells = [];
    for (let i = 0; i < n; ++i) {
      for (let j = 0; j < n; ++j) {
        const r = q[i][j] / Math.sqrt(q[i][i] * q[j][j]);
        const v = finite(r) ? r : 0;
        // Dark cells get white labels.
        cells.push({ value: [j, n - 1 - i, v, q[i][j]], label: { color: Math.abs(v) > 0.6 ? '#ffffff' : INK } });
      }
    }
    const o = base(opts);
    o.grid = { left: 70, right: 90, top: 30, bottom: 40 };
    o.xAxis = { type: 'category', data: names, position: 'top', axisLabel: { color: INK, fontSize: 12 }, splitArea: { show: false }, axisTick: { show: false } };
    o.yAxis = { type: 'category', data: names.slice().reverse(), axisLabel: { color: INK, fontSize: 12 }, axisTick: { show: false } };
    o.visualMap = {
      min: -1, max: 1, dimension: 2, calculable: false, orient: 'vertical', right: 4, top: 'middle', itemHeight: 140, itemWidth: 12,
      text: ['+1', '−1'], textStyle: { color: MUTED, fontSize: 11 }, inRange: { color: HEAT },
    };
    o.legend = { show: false };
    if (!opts.static) o.tooltip = { trigger: 'item', formatter: (it) => 'Q[' + names[n - 1 - it.value[1]] + ', ' + names[it.value[0]] + '] = ' + fmt(it.value[3]) + '<br>normalised ' + fmt(it.value[2]) };
    o.series = [{
      type: 'heatmap', name: 'Q', data: cells, emphasis: { disabled: true },
      label: { show: n <= 8, formatter: (it) => fmt(it.value[3]), fontSize: n <= 4 ? 12 : 10 },
      itemStyle: { borderColor: '#ffffff', borderWidth: 2 },
    }];
    return {
      id: 'q-matrix', title: 'Q and its cross terms', option: o, square: true,
      caption: 'Colour: Q_ij/√(Q_ii Q_jj) (−1…1); labels: Q_ij in physical units. ' + (cert.axes.length > 1 ? 'Off-diagonal blocks couple the axes.' : 'The off-diagonal entry is the e·ė cross term.'),
    };
  }

  /// Every figure of the report, in page order.
  function build(cert, data, options) {
    // The verifier's verdict on this log, when the report carries one, decides
    // what is marked (witness spans): never the file's claim.
    if (data.verification) cert = Object.assign({}, cert, { verdict: data.verification.verdict });
    const opts = options || {};
    const out = [];
    const m = data.axes.length;
    for (let k = 0; k < m; ++k) {
      if (data.axes[k].signals) out.push(signalsChart(cert, data, k, opts));
      out.push(errorChart(cert, data, k, opts));
    }
    out.push(decreaseChart(cert, data, opts));
    for (let k = 0; k < m; ++k) out.push(phaseChart(cert, data, k, opts));
    const training = trainingChart(cert, data, opts);
    if (training) out.push(training);
    out.push(qChart(cert, data, opts));
    return out;
  }

  return { build: build, fmt: fmt, prettyState: prettyState, inverse: inverse, ellipse: ellipse, axisGeometry: axisGeometry };
});
