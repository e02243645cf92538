// Browser test of the lyapcert HTML report: Debian's chromium driven by
// playwright-core. For each (report.html, certificate.json) pair given on the
// command line it checks that the page
//  - loads from file:// with no console error, no page error and no network
//    request (only the file's own URL and data: URLs are requested);
//  - draws every chart (each chart's canvas has drawn content);
//  - shows the verifier's verdict on the log drawn when the report carries one
//    (a red page saying so when the certificate does not hold there), else
//    the certificate's;
//  - embeds the certificate unchanged and shows its numbers: every element
//    with data-field matches the value at that path of the JSON file;
//  - draws the ultimate-bound ellipse with the certificate's bound as its
//    half-width in e.
// Usage: node report_browser_test.cjs REPORT.html CERT.json [REPORT.html CERT.json ...]
// Environment: CHROMIUM (default /usr/bin/chromium); NODE_PATH must reach
// playwright-core.
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('fs');
const path = require('path');
const { pathToFileURL } = require('url');
const { launchChromium } = require('./chromium.cjs');

const args = process.argv.slice(2);
if (args.length < 2 || args.length % 2 !== 0) {
  console.error('usage: node report_browser_test.cjs REPORT.html CERT.json [...]');
  process.exit(2);
}
const pairs = [];
for (let i = 0; i < args.length; i += 2) pairs.push({ html: path.resolve(args[i]), json: path.resolve(args[i + 1]) });

function get(obj, p) {
  return p.split('/').reduce((o, k) => (o === undefined || o === null ? undefined : o[k]), obj);
}

let browser;

test.before(async () => {
  browser = await launchChromium();
});

test.after(async () => {
  if (browser) await browser.close();
});

for (const { html, json } of pairs) {
  test(path.basename(html), async (t) => {
    const cert = JSON.parse(fs.readFileSync(json, 'utf8'));
    const url = pathToFileURL(html).href;
    const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
    const page = await context.newPage();
    const requests = [];
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(m.type() + ': ' + m.text()); });
    page.on('pageerror', (e) => problems.push('pageerror: ' + e.message));
    await context.route('**/*', (route) => {
      const u = route.request().url();
      requests.push(u);
      if (u === url || u.startsWith('data:')) return route.continue();
      return route.abort();
    });
    page.on('request', (r) => { if (!requests.includes(r.url())) requests.push(r.url()); });

    await page.goto(url, { waitUntil: 'load' });
    await page.waitForFunction(() => window.lyapcertReport && window.lyapcertReport.ready, null, { timeout: 30000 });
    // Give the charts' deferred rendering a frame.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

    await t.test('no console errors and no network request', () => {
      assert.deepEqual(problems, []);
      const foreign = requests.filter((u) => u !== url && !u.startsWith('data:'));
      assert.deepEqual(foreign, [], 'requests besides the file itself');
      assert.ok(requests.includes(url));
    });

    await t.test('the embedded certificate is the file', async () => {
      const embedded = await page.evaluate(() => JSON.parse(document.getElementById('lyapcert-certificate').textContent));
      assert.deepEqual(embedded, cert);
    });

    // The verifier's verdict on the log drawn, when the report carries one
    // (lyapcert report re-verifies): the page shows it, not the file's.
    const data = await page.evaluate(() => JSON.parse(document.getElementById('lyapcert-data').textContent));
    const check = data.verification || null;
    const verdict = check ? check.verdict : cert.verdict;

    await t.test('verdict', async () => {
      const badge = await page.$eval('#verdict-badge', (e) => ({
        verdict: e.dataset.verdict, source: e.dataset.verdictSource, text: e.textContent, colour: getComputedStyle(e).backgroundColor,
      }));
      assert.equal(badge.verdict, verdict);
      assert.equal(badge.text.replace(' ', '_'), verdict);
      assert.equal(badge.source, check ? 'verifier' : 'certificate');
      assert.equal(await page.$eval('#verdict-reason', (e) => e.textContent), check ? check.reason : cert.reason);
      const red = await page.evaluate(() => document.body.classList.contains('does-not-hold'));
      if (verdict === 'not_certified') assert.equal(badge.colour, 'rgb(207, 34, 46)', 'a red badge');
      if (check) {
        // A certificate that does not hold gets a red page that says so.
        assert.equal(red, !check.holds);
        const sentence = await page.$eval('#verdict-check-sentence', (e) => e.textContent);
        if (check.holds) {
          assert.match(sentence, /the certificate holds/);
        } else {
          assert.match(sentence, /^This certificate does not hold on this log/);
          if (check.issued_verdict !== check.verdict) assert.match(sentence, /The certificate file claims/);
          const top = await page.evaluate(() => getComputedStyle(document.body).borderTopColor);
          assert.equal(top, 'rgb(207, 34, 46)', 'a red page');
        }
      } else {
        assert.equal(red, false);
      }
    });

    await t.test('every chart is drawn', async () => {
      const charts = await page.$$eval('[data-chart]', (boxes) => boxes.map((box) => {
        let inked = 0;
        const colours = new Set();
        for (const canvas of box.querySelectorAll('canvas')) {
          const ctx = canvas.getContext('2d');
          const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
          for (let i = 0; i < data.length; i += 4 * 7) {
            if (data[i + 3] === 0) continue;
            if (data[i] > 245 && data[i + 1] > 245 && data[i + 2] > 245) continue;
            inked++;
            if (colours.size < 64) colours.add((data[i] >> 4) + ',' + (data[i + 1] >> 4) + ',' + (data[i + 2] >> 4));
          }
        }
        // The drawing must fit its panel (charts sized before layout spill over).
        const outer = box.getBoundingClientRect();
        let fits = true;
        for (const canvas of box.querySelectorAll('canvas')) {
          const r = canvas.getBoundingClientRect();
          if (r.left < outer.left - 1 || r.right > outer.right + 1 || r.top < outer.top - 1 || r.bottom > outer.bottom + 1) fits = false;
        }
        return { id: box.dataset.chart, canvases: box.querySelectorAll('canvas').length, inked, colours: colours.size, height: box.clientHeight, fits };
      }));
      const ids = charts.map((c) => c.id);
      const m = cert.axes.length;
      for (let k = 0; k < m; ++k) {
        assert.ok(ids.includes('error-' + k), 'error chart of axis ' + k);
        assert.ok(ids.includes('phase-' + k), 'phase chart of axis ' + k);
      }
      assert.ok(ids.includes('decrease'));
      assert.ok(ids.includes('q-matrix'));
      if (cert.learning && cert.learning.runs && cert.learning.runs.length) assert.ok(ids.includes('training'));
      for (const c of charts) {
        assert.ok(c.canvases > 0, c.id + ': no canvas');
        assert.ok(c.height > 100, c.id + ': collapsed');
        assert.ok(c.inked > 300, c.id + ': only ' + c.inked + ' inked pixels');
        assert.ok(c.colours >= 3, c.id + ': only ' + c.colours + ' colours');
        assert.ok(c.fits, c.id + ': drawn outside its panel');
      }
    });

    await t.test('numbers shown are the certificate\'s', async () => {
      const fields = await page.$$eval('[data-field]', (els) => els.map((e) => ({ field: e.dataset.field, text: e.textContent, value: e.dataset.value })));
      let numeric = 0;
      for (const f of fields) {
        const want = get(cert, f.field);
        assert.notEqual(want, undefined, f.field + ' is not in the certificate');
        if (typeof want === 'number') {
          numeric++;
          assert.equal(Number(f.value), want, f.field + ': data-value');
          const shown = parseFloat(f.text);
          const tol = 5e-4 * Math.abs(want) + 1e-300;
          assert.ok(Math.abs(shown - want) <= tol, f.field + ': shown ' + f.text + ', certificate ' + want);
        } else {
          assert.equal(f.text, String(want), f.field);
        }
      }
      assert.ok(numeric >= 20, 'only ' + numeric + ' numbers checked');
      for (const key of ['lambda', 'lambda_max', 'epsilon', 'level', 'epsilon_max', 'condition_number', 'violations/count']) {
        assert.ok(fields.some((f) => f.field === key), key + ' not shown');
      }
      for (let k = 0; k < cert.ultimate_bound.length; ++k) {
        assert.ok(fields.some((f) => f.field === 'ultimate_bound/' + k + '/bound'), 'bound of axis ' + k + ' not shown');
      }
      for (let i = 0; i < cert.Q.length; ++i) {
        for (let j = 0; j < cert.Q.length; ++j) assert.ok(fields.some((f) => f.field === 'Q/' + i + '/' + j), 'Q entry not shown');
      }
    });

    await t.test('the bound ellipse has the certificate\'s half-width', async () => {
      const extents = await page.evaluate(() => window.lyapcertReport.specs.filter((s) => s.id.startsWith('phase-')).map((s) => s.boundExtent));
      assert.equal(extents.length, cert.axes.length);
      if (!(cert.level > 0)) return;
      extents.forEach((x, k) => {
        const want = cert.ultimate_bound[k].bound;
        // The polygon's vertices sample the ellipse: within 1e-3 of its extreme.
        assert.ok(Math.abs(x - want) <= 1e-3 * want, 'axis ' + k + ': ellipse ' + x + ', certificate ' + want);
      });
    });

    await t.test('witness spans are marked on every time axis', async () => {
      const spans = verdict !== 'certified' && cert.convex && Array.isArray(cert.convex.witness) ? cert.convex.witness : [];
      const marked = await page.evaluate(() => window.lyapcertReport.specs
        .filter((s) => /^(signals-|error-|decrease)/.test(s.id))
        .map((s) => {
          const areas = s.option.series.filter((x) => x.markArea).map((x) => x.markArea.data);
          return { id: s.id, counts: areas.map((a) => a.length), first: areas.length && areas[0].length ? [areas[0][0][0].xAxis, areas[0][0][1].xAxis] : null };
        }));
      assert.ok(marked.length >= 1 + cert.axes.length);
      for (const m of marked) {
        if (spans.length === 0) {
          assert.deepEqual(m.counts, [], m.id + ': spans without a witness');
        } else {
          assert.ok(m.counts.length > 0, m.id + ': witness not marked');
          m.counts.forEach((c) => assert.equal(c, spans.length, m.id));
          assert.deepEqual(m.first, [spans[0].begin, spans[0].end], m.id);
        }
      }
    });

    await context.close();
  });
}
