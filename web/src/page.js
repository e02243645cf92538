// lyapcert report: builds the page from the embedded certificate (verbatim
// JSON) and the plotted series, then draws the charts of charts.js.
(function () {
  'use strict';
  const C = window.LyapcertCharts;
  const fmt = C.fmt;

  function readJson(id) {
    return JSON.parse(document.getElementById(id).textContent);
  }

  function el(tag, attrs, children) {
    const e = document.createElement(tag);
    if (attrs) {
      for (const [k, v] of Object.entries(attrs)) {
        if (v === undefined || v === null) continue;
        if (k === 'text') e.textContent = v;
        else if (k === 'class') e.className = v;
        else e.setAttribute(k, v);
      }
    }
    (children || []).forEach((c) => {
      if (c === null || c === undefined) return;
      e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
    });
    return e;
  }

  // A number from the certificate: `field` is its path in the JSON
  // ("ultimate_bound/0/bound"); the browser test checks text against it.
  function num(value, field, suffix) {
    const span = el('span', { class: 'num', 'data-field': field, text: fmt(value) });
    if (typeof value === 'number') span.setAttribute('data-value', String(value));
    if (!suffix) return span;
    return el('span', {}, [span, ' ' + suffix]);
  }

  function get(obj, path) {
    return path.split('/').reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), obj);
  }

  function row(label, content, title) {
    return el('tr', {}, [el('th', { text: label, title: title }), el('td', { class: 'num' }, [content])]);
  }

  function verdictWords(v) {
    return { certified: 'certified', not_certified: 'not certified', inconclusive: 'inconclusive' }[v] || String(v);
  }

  function formula(cert) {
    const q = cert.Q;
    const n = q.length;
    const names = (cert.state || []).map(C.prettyState);
    const parts = [];
    for (let i = 0; i < n; ++i) {
      for (let j = i; j < n; ++j) {
        const c = i === j ? q[i][i] : 2 * q[i][j];
        if (c === 0) continue;
        const term = i === j ? names[i] + '²' : names[i] + '·' + names[j];
        const sign = parts.length === 0 ? (c < 0 ? '−' : '') : (c < 0 ? ' − ' : ' + ');
        parts.push(sign + fmt(Math.abs(c)) + ' ' + term);
      }
    }
    return 'V(ξ) = ' + parts.join('');
  }

  function matrixTable(q, names, field) {
    const head = el('tr', {}, [el('th')].concat(names.map((s) => el('th', { text: s }))));
    const rows = q.map((r, i) => el('tr', {}, [el('th', { text: names[i] })].concat(
      r.map((x, j) => el('td', {}, [num(x, field + '/' + i + '/' + j)])))));
    return el('table', { class: 'matrix' }, [el('thead', {}, [head]), el('tbody', {}, rows)]);
  }

  // What re-verification found, in words: a certificate that does not hold
  // on this log says so first, whatever the file claims.
  function verificationSentence(cert, check) {
    const claims = check.issued_verdict && check.issued_verdict !== check.verdict
      ? ' The certificate file claims “' + verdictWords(check.issued_verdict) + '”; that claim is not used.' : '';
    const found = ' On this log: level ' + fmt(check.level) + ', ' + check.violations + ' violations of ' +
      check.samples_outside + ' samples outside the claimed set.';
    const text = check.holds
      ? 'Re-verified on this log with this verifier’s thresholds: the certificate holds.' + claims + found
      : 'This certificate does not hold on this log: re-verified with this verifier’s thresholds, the verdict is “' +
        verdictWords(check.verdict) + '”.' + claims + found;
    const t = check.thresholds || {};
    const used = 'Thresholds used: violation budget ' + fmt(t.violation_budget) + ', confidence ' + fmt(t.confidence) +
      ', certifying limit ' + fmt(t.max_violation_bound) + ', max bound ratio ' + fmt(t.max_bound_ratio) +
      ', max condition ' + fmt(t.max_condition) + ', min signal-to-noise ' + fmt(t.min_signal_to_noise) + '.';
    const diffs = Array.isArray(check.threshold_differences) ? check.threshold_differences : [];
    return el('div', { class: 'check', id: 'verdict-check', 'data-holds': String(!!check.holds) }, [
      el('p', { id: 'verdict-check-sentence', text: text }),
      el('p', { class: 'headline', text: used + (diffs.length ? ' The certificate was issued with other thresholds (not used):' : ' The certificate was issued with the same thresholds.') }),
      diffs.length ? el('ul', { class: 'headline', id: 'threshold-differences' }, diffs.map((d) => el('li', { text: d }))) : null,
    ]);
  }

  function header(cert, data, root) {
    const input = cert.input || {};
    const span = Array.isArray(input.time_span) ? input.time_span : null;
    root.appendChild(el('h1', { text: data.title }));
    // The log drawn may not be the one the certificate was issued on.
    const other = input.file && data.source && input.file !== data.source;
    root.appendChild(el('p', { class: 'subtitle' }, [
      'Log ', el('code', { text: data.source || input.file || '' }),
      other ? ' (' + data.samples + ' samples) · certificate issued on ' : '',
      other ? el('code', { text: input.file }) : null,
      ' · ', num(cert.samples, 'samples'), ' samples',
      span ? ' · t ∈ [' + fmt(span[0]) + ', ' + fmt(span[1]) + '] ' + (data.time_unit || '') : '',
      ' · method ', el('code', { text: cert.method || '' }),
      ' · lyapcert ', el('code', { text: cert.version || '' }),
    ]));
    const lambdaUnit = '1/' + (data.time_unit || 's');
    // The verdict shown is the verifier's on this log (lyapcert report
    // re-verifies with its own thresholds); the file's only when the report
    // carries none (certify --report, where they are the same).
    const check = data.verification || null;
    const verdict = check ? check.verdict : cert.verdict;
    const reason = check ? check.reason : cert.reason;
    if (check && !check.holds) document.body.classList.add('does-not-hold');
    root.appendChild(el('section', { class: 'verdict ' + verdict, id: 'verdict' }, [
      el('span', {
        class: 'badge ' + verdict, id: 'verdict-badge', 'data-verdict': verdict,
        'data-verdict-source': check ? 'verifier' : 'certificate', text: verdictWords(verdict),
      }),
      el('div', { class: 'reason' }, [
        check ? verificationSentence(cert, check) : null,
        el('div', { id: 'verdict-reason', text: reason || '' }),
        el('div', { class: 'headline' }, [
          check ? 'As issued: ' : '', 'λ = ', num(cert.lambda, 'lambda', lambdaUnit), ' · best certifiable rate λ_max = ', num(cert.lambda_max, 'lambda_max', lambdaUnit),
          ' · ε = ', num(cert.epsilon, 'epsilon'), ' · violations ', num(get(cert, 'violations/count'), 'violations/count'),
          ' of ', num(get(cert, 'violations/samples_outside'), 'violations/samples_outside'), ' samples outside the claimed set',
        ]),
      ]),
    ]));
  }

  function certificateCards(cert, data, root) {
    root.appendChild(el('h2', { text: 'Certificate' }));
    const cards = el('div', { class: 'cards' });
    const names = (cert.state || []).map(C.prettyState);
    const tu = data.time_unit || 's';
    const stateDef = 'ξ = [' + names.join(', ') + ']';

    cards.appendChild(el('div', { class: 'card wide' }, [
      el('h3', { text: 'Lyapunov function' }),
      el('div', { class: 'formula', id: 'v-formula' }, [formula(cert)]),
      el('div', { class: 'formula' }, [el('span', { class: 'def', text: 'V = ξᵀQξ with ' + stateDef + ', e = r − x per axis; checked on every sample: V̇ + λV ≤ ε = λ·level outside the claimed set {V ≤ level}.' })]),
    ]));

    const bounds = Array.isArray(cert.ultimate_bound) ? cert.ultimate_bound : [];
    const bhead = el('tr', {}, ['axis', 'bound |e| ≤', 'max |e| seen', 'ratio', 'noise σ', 'signal/noise', 'axis verdict'].map((h, i) => el('th', { text: h, class: i > 0 && i < 6 ? 'num' : undefined })));
    // Each axis' verdict is the verifier's on this log when the report has one.
    const checked = data.verification && Array.isArray(data.verification.axes) ? data.verification.axes : [];
    const axisVerdict = (b, k) => {
      const v = checked[k] && checked[k].axis === b.axis ? checked[k].verdict : b.verdict;
      return el('span', { class: 'badge small ' + v, text: verdictWords(v) });
    };
    const brows = bounds.map((b, k) => {
      const unit = (data.axes[k] && data.axes[k].unit) || '';
      return el('tr', {}, [
        el('td', { text: b.axis }),
        el('td', { class: 'num' }, [num(b.bound, 'ultimate_bound/' + k + '/bound', unit)]),
        el('td', { class: 'num' }, [num(b.max_abs_error, 'ultimate_bound/' + k + '/max_abs_error', unit)]),
        el('td', { class: 'num' }, [num(b.ratio, 'ultimate_bound/' + k + '/ratio')]),
        el('td', { class: 'num' }, [num(b.noise_std, 'ultimate_bound/' + k + '/noise_std', unit)]),
        el('td', { class: 'num' }, [num(b.signal_to_noise, 'ultimate_bound/' + k + '/signal_to_noise')]),
        el('td', {}, [axisVerdict(b, k)]),
      ]);
    });
    cards.appendChild(el('div', { class: 'card wide' }, [
      el('h3', { text: 'Ultimate bound per axis' }),
      el('table', {}, [el('thead', {}, [bhead]), el('tbody', {}, brows)]),
      el('p', { class: 'hint', text: 'Once V ≤ level, |e_k| ≤ √(level·(Q⁻¹)_kk): the error the loop is certified to stay within, in the log\'s units' + (data.axes.some((a) => a.unit) ? '.' : ' (no unit was given).') }),
    ]));

    const eq = cert.epsilon_quantiles || {};
    const conf = cert.confidence || {};
    cards.appendChild(el('div', { class: 'card' }, [
      el('h3', { text: 'Decrease condition' }),
      el('table', { class: 'kv' }, [el('tbody', {}, [
        row('decay rate λ', num(cert.lambda, 'lambda', '1/' + tu)),
        row('best certifiable rate λ_max', num(cert.lambda_max, 'lambda_max', '1/' + tu)),
        row('ε = λ·level', num(cert.epsilon, 'epsilon')),
        row('claimed level', num(cert.level, 'level')),
        row('largest V in the log', num(cert.v_max, 'v_max')),
        row('max V̇ + λV (paper ε)', num(cert.epsilon_max, 'epsilon_max')),
        row('V̇ + λV, median (q50)', num(eq.q50, 'epsilon_quantiles/q50')),
        row('V̇ + λV, q90 / q99', el('span', {}, [num(eq.q90, 'epsilon_quantiles/q90'), ' / ', num(eq.q99, 'epsilon_quantiles/q99')])),
        row('cond(Q), unit-RMS coordinates', num(cert.condition_number, 'condition_number')),
      ])]),
    ]));

    const viol = cert.violations || {};
    cards.appendChild(el('div', { class: 'card' }, [
      el('h3', { text: 'Evidence and confidence' }),
      el('table', { class: 'kv' }, [el('tbody', {}, [
        row('samples verified', num(cert.samples, 'samples')),
        row('samples outside {V ≤ level}', num(viol.samples_outside, 'violations/samples_outside')),
        row('violations', num(viol.count, 'violations/count')),
        row('violation rate', num(cert.violation_rate, 'violation_rate')),
        row('rate upper bound at ' + fmt(conf.level) + ' confidence', num(conf.violation_rate_upper, 'confidence/violation_rate_upper')),
        row('effective (decorrelated) samples', num(conf.effective_samples, 'confidence/effective_samples')),
      ])]),
      el('p', { class: 'hint', id: 'confidence-statement', text: conf.statement || '' }),
    ]));

    const input = cert.input || {};
    const timings = get(cert, 'run_info/timings') || {};
    cards.appendChild(el('div', { class: 'card' }, [
      el('h3', { text: 'Provenance' }),
      el('table', { class: 'kv' }, [el('tbody', {}, [
        row('lyapcert version', el('code', { 'data-field': 'version', text: cert.version || '' })),
        row('schema version', num(cert.schema_version, 'schema_version')),
        row('method', el('code', { text: cert.method || '' })),
        row('seed', num(cert.seed, 'seed')),
        row('input file', el('code', { text: input.file || '' })),
        row('input SHA-256', cert.input_sha256
          ? el('code', { 'data-field': 'input_sha256', class: 'mono', style: 'word-break: break-all; white-space: normal', text: cert.input_sha256 })
          : el('span', { text: '— (data given in memory)' })),
        row('rows read / skipped', el('span', {}, [num(input.rows_read, 'input/rows_read'), ' / ', num(input.rows_skipped, 'input/rows_skipped')])),
        row('segments', num(input.segments, 'input/segments')),
        row('time to learn / verify', el('span', {}, [num(timings.learn, 'run_info/timings/learn'), ' / ', num(timings.verify, 'run_info/timings/verify'), ' s'])),
      ])]),
    ]));

    cards.appendChild(el('div', { class: 'card' + (cert.Q.length > 4 ? ' span2' : '') }, [
      el('h3', { text: 'Q (physical units)' }),
      matrixTable(cert.Q, names, 'Q'),
      el('p', { class: 'hint', text: 'Row/column order ' + stateDef + '; off-diagonal entries are the cross terms.' }),
    ]));

    const notes = Array.isArray(cert.notes) ? cert.notes : [];
    const worst = get(cert, 'violations/worst') || [];
    // Details fill the row beside Q (which takes two columns when large).
    const extra = el('div', { class: 'card' + (cert.Q.length > 4 ? '' : ' span2') }, [el('h3', { text: 'Details' })]);
    if (notes.length) extra.appendChild(el('ul', { class: 'notes' }, notes.map((n) => el('li', { text: n }))));
    if (worst.length) {
      extra.appendChild(el('details', { open: worst.length <= 5 ? '' : null }, [
        el('summary', { text: 'Worst violations (' + worst.length + ')' }),
        el('table', {}, [
          el('thead', {}, [el('tr', {}, [el('th', { text: 'time [' + tu + ']', class: 'num' }), el('th', { text: 'V', class: 'num' }), el('th', { text: 'V̇ + λV − ε', class: 'num' })])]),
          el('tbody', {}, worst.map((w, i) => el('tr', {}, [
            el('td', { class: 'num' }, [num(w.time, 'violations/worst/' + i + '/time')]),
            el('td', { class: 'num' }, [num(w.V, 'violations/worst/' + i + '/V')]),
            el('td', { class: 'num' }, [num(w.excess, 'violations/worst/' + i + '/excess')]),
          ]))),
        ]),
      ]));
    }
    const witness = get(cert, 'convex/witness') || [];
    if (cert.convex) {
      extra.appendChild(el('p', { class: 'hint' }, [
        'Convex solver: ', el('code', { text: String(cert.convex.status || '') }), ' ', cert.convex.message || '',
        witness.length ? ' · witness spans: ' + witness.length + (cert.verdict === 'certified' ? '' : ' (shaded on the time charts)') : '',
      ]));
    }
    extra.appendChild(el('details', {}, [el('summary', { text: 'Options' }), el('pre', { text: JSON.stringify(cert.options || {}, null, 2) })]));
    extra.appendChild(el('details', {}, [el('summary', { text: 'The whole certificate (JSON)' }), el('pre', { id: 'certificate-text', text: JSON.stringify(cert, null, 2) })]));
    cards.appendChild(extra);
    root.appendChild(cards);
  }

  function charts(cert, data, root) {
    root.appendChild(el('h2', { text: 'Evidence from the log' }));
    if (data.decimated) {
      root.appendChild(el('p', { class: 'hint' }, [
        'The log has ' + data.samples + ' samples; the curves are min/max-decimated for plotting (every peak kept)' +
        (data.violations.shown < data.violations.count ? ', and the ' + data.violations.shown + ' largest of ' + data.violations.count + ' violations are drawn.' : ', and every violation is drawn.'),
      ]));
    }
    const grid = el('div', { class: 'panels' });
    root.appendChild(grid);
    const specs = C.build(cert, data, { static: false });
    // Lay out every panel first: a chart takes its container's size at init.
    const boxes = specs.map((s) => {
      const box = el('div', { class: 'chart' + (s.tall ? ' tall' : ''), id: 'chart-' + s.id, 'data-chart': s.id });
      grid.appendChild(el('section', { class: 'panel' + (s.wide ? ' wide' : '') }, [
        el('h3', { text: s.title }), el('p', { class: 'caption', text: s.caption }), box,
      ]));
      return box;
    });
    const instances = specs.map((s, i) => {
      const chart = window.echarts.init(boxes[i], null, { renderer: 'canvas' });
      chart.setOption(s.option);
      return chart;
    });
    window.addEventListener('resize', () => instances.forEach((c) => c.resize()));
    return { specs: specs, instances: instances };
  }

  function main() {
    const cert = readJson('lyapcert-certificate');
    const data = readJson('lyapcert-data');
    const root = document.getElementById('report');
    header(cert, data, root);
    certificateCards(cert, data, root);
    const drawn = charts(cert, data, root);
    root.appendChild(el('footer', { text: 'Written by lyapcert ' + (cert.version || '') + '. Self-contained: opens offline, loads nothing. The certificate is embedded verbatim (script#lyapcert-certificate) and can be re-checked with `lyapcert verify`.' }));
    window.lyapcertReport = { certificate: cert, data: data, specs: drawn.specs, charts: drawn.instances, ready: true };
  }

  main();
})();
