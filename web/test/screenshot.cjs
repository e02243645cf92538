// Screenshot of a report for the docs: node screenshot.cjs REPORT.html OUT.png [WIDTH HEIGHT]
// (the browser tests' chromium launch, chromium.cjs)
'use strict';
const path = require('path');
const { pathToFileURL } = require('url');
const { launchChromium } = require('./chromium.cjs');

async function main() {
  const [html, png, w, h] = process.argv.slice(2);
  if (!html || !png) throw new Error('usage: node screenshot.cjs REPORT.html OUT.png [WIDTH HEIGHT]');
  const width = Number(w || 1400);
  const height = Number(h || 1700);
  const browser = await launchChromium();
  try {
    const page = await browser.newPage({ viewport: { width, height }, deviceScaleFactor: 1 });
    await page.goto(pathToFileURL(path.resolve(html)).href, { waitUntil: 'load' });
    await page.waitForFunction(() => window.lyapcertReport && window.lyapcertReport.ready);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    await page.screenshot({ path: png, fullPage: false });
  } finally {
    await browser.close();
  }
}

main().catch((e) => { console.error(e); process.exit(1); });
