// Browser test of the live monitor dashboard: Debian's chromium driven by
// playwright-core. Starts the driver (a replay of a loop that loses its
// damping at t = 120 s, served on a free loopback port), opens the page and
// checks that
//  - the page and its event stream load with no console or page error and
//    no request outside the monitor's own origin;
//  - the status element shows "certified" (green) once the stable part is
//    replayed, then turns to "not_certified" (the alert, red) after the loop
//    goes unstable, at a log time after the change;
//  - the alert is marked on the timeline: listed under the status, and
//    drawn as a red mark at its time on the λmax and bound plots;
//  - the five plots (error, input, phase, λmax, bound) have drawn content.
// Usage: node monitor_browser_test.cjs DRIVER OUT_DIR [SPEED]
// Environment: CHROMIUM (default /usr/bin/chromium); NODE_PATH must reach
// playwright-core.
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const { spawn } = require('child_process');
const { launchChromium } = require('../test/chromium.cjs');

const [driver, outDir, speed = '10'] = process.argv.slice(2);
if (!driver || !outDir) {
  console.error('usage: node monitor_browser_test.cjs DRIVER OUT_DIR [SPEED]');
  process.exit(2);
}
const CHANGE_TIME = 120;
// Upper bounds on waits (the replay itself takes 17 s at speed 10).
const START_TIMEOUT_MS = 60000;
const STATUS_TIMEOUT_MS = 120000;

let monitor;
let browser;
let stderr = '';

function startMonitor() {
  return new Promise((resolve, reject) => {
    monitor = spawn(driver, [outDir, speed], { stdio: ['ignore', 'pipe', 'pipe'] });
    const timer = setTimeout(() => reject(new Error('no dashboard address:\n' + stderr)), START_TIMEOUT_MS);
    monitor.stdout.resume();
    monitor.stderr.on('data', (chunk) => {
      stderr += chunk.toString();
      const m = stderr.match(/dashboard at (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) {
        clearTimeout(timer);
        resolve(m[1]);
      }
    });
    monitor.on('exit', (code) => reject(new Error(`driver exited early (${code}):\n${stderr}`)));
  });
}

test.before(async () => {
  browser = await launchChromium();
});

test.after(async () => {
  if (browser) await browser.close();
  if (monitor && monitor.exitCode === null) monitor.kill('SIGTERM');
});

test('the status turns from certified to alert while the replayed loop goes unstable', async () => {
  const url = await startMonitor();
  const origin = new URL(url).origin;
  const context = await browser.newContext({ viewport: { width: 1300, height: 1100 } });
  const page = await context.newPage();
  const problems = [];
  const foreign = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push('console: ' + msg.text());
  });
  page.on('pageerror', (err) => problems.push('page: ' + err.message));
  page.on('request', (req) => {
    if (!req.url().startsWith(origin)) foreign.push(req.url());
  });
  await page.goto(url);

  const status = page.locator('#status');
  await page.waitForFunction(
    () => document.getElementById('status').dataset.status === 'certified',
    null, { timeout: STATUS_TIMEOUT_MS });
  const certifiedText = await status.textContent();
  assert.match(certifiedText, /^CERTIFIED/);
  const green = await status.evaluate((el) => getComputedStyle(el).backgroundColor);
  assert.equal(green, 'rgb(26, 127, 55)');
  const tCertified = await page.evaluate(() => {
    const m = document.getElementById('summary').textContent.match(/t = ([0-9.e+-]+) s/);
    return m ? Number(m[1]) : NaN;
  });
  assert.ok(tCertified < CHANGE_TIME, `first certified status at t = ${tCertified}`);

  await page.waitForFunction(
    () => document.getElementById('status').dataset.status === 'not_certified',
    null, { timeout: STATUS_TIMEOUT_MS });
  assert.match(await status.textContent(), /^ALERT: NOT CERTIFIED/);
  const red = await status.evaluate((el) => getComputedStyle(el).backgroundColor);
  assert.equal(red, 'rgb(207, 34, 46)');
  const tAlert = await page.evaluate(() => {
    const m = document.getElementById('summary').textContent.match(/t = ([0-9.e+-]+) s/);
    return m ? Number(m[1]) : NaN;
  });
  // The latency target itself is asserted by the replay tests (as fast as
  // possible, deterministic); here the replay runs at 10x real time beside
  // background learning, and the alert follows the 4 s confirmation.
  assert.ok(tAlert > CHANGE_TIME && tAlert <= CHANGE_TIME + 30, `alert at t = ${tAlert}`);

  // The alert on the timeline: listed, and marked in red at its time.
  const alerts = await page.evaluate(() => {
    const el = document.getElementById('alerts');
    return { count: Number(el.dataset.count), text: el.textContent };
  });
  assert.ok(alerts.count >= 1, `alerts listed: ${JSON.stringify(alerts)}`);
  const tListed = Number((alerts.text.match(/t = ([0-9.e+-]+) s/) || [])[1]);
  assert.ok(tListed > CHANGE_TIME && tListed <= tAlert, `first alert listed at t = ${tListed}`);
  for (const id of ['lambda-plot', 'bound-plot']) {
    const mark = await page.evaluate((cid) => {
      const c = document.getElementById(cid);
      const marks = JSON.parse(c.dataset.alertMarks || '[]');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let red = 0;  // pixels of the alert colour #cf222e
      for (let i = 0; i < d.length; i += 4) {
        if (Math.abs(d[i] - 207) < 8 && Math.abs(d[i + 1] - 34) < 8 && Math.abs(d[i + 2] - 46) < 8 &&
            d[i + 3] > 200) red++;
      }
      return { marks, red };
    }, id);
    assert.ok(mark.marks.some((t) => Math.abs(t - tListed) < 1e-6), `${id}: marks ${mark.marks}`);
    assert.ok(mark.red > 50, `${id}: ${mark.red} red pixels for the alert mark`);
  }

  // Every plot has drawn something (some non-transparent pixel).
  for (const id of ['error-plot', 'input-plot', 'phase-plot', 'lambda-plot', 'bound-plot']) {
    const drawn = await page.evaluate((cid) => {
      const c = document.getElementById(cid);
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 3; i < d.length; i += 4) if (d[i] !== 0) n++;
      return n;
    }, id);
    assert.ok(drawn > 500, `${id}: ${drawn} drawn pixels`);
  }
  if (process.env.MONITOR_SCREENSHOT) await page.screenshot({ path: process.env.MONITOR_SCREENSHOT });
  assert.deepEqual(problems, []);
  assert.deepEqual(foreign, []);
  await context.close();
});
