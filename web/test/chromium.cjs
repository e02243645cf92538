// Debian's chromium, headless, through playwright-core: the one launch that
// the browser tests and the docs screenshot share. playwright gives chromium
// a fresh temporary --user-data-dir (it refuses one in args) and removes it
// on close; no background networking, so a test sees only the page's own
// requests. Environment: CHROMIUM (default /usr/bin/chromium); NODE_PATH must
// reach playwright-core.
'use strict';
const { chromium } = require('playwright-core');

const LAUNCH_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];

function launchChromium() {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: LAUNCH_ARGS,
    timeout: 60000,
  });
}

module.exports = { launchChromium };
