// lyapcert --plots: renders the report's figures (charts.js) to SVG files
// with ECharts' server-side renderer. Run by the lyapcert binary as
//   node plots.cjs <payload.json> <out-dir>
// from a temporary directory holding echarts.js and charts.js (both embedded
// in the binary). Prints one written path per line; exits non-zero on error.
'use strict';
const fs = require('fs');
const path = require('path');

function main() {
  const [payloadPath, outDir] = process.argv.slice(2);
  if (!payloadPath || !outDir) throw new Error('usage: node plots.cjs <payload.json> <out-dir>');
  const echarts = require(path.join(__dirname, 'echarts.js'));
  const charts = require(path.join(__dirname, 'charts.js'));
  const payload = JSON.parse(fs.readFileSync(payloadPath, 'utf8'));
  const width = payload.width || 900;
  const height = payload.height || 420;
  const specs = charts.build(payload.certificate, payload.data, { static: true });
  for (const spec of specs) {
    const h = spec.tall ? Math.round(height * 1.45) : spec.square ? Math.max(height, 380) : height;
    const w = spec.square ? Math.min(width, Math.max(h + 120, 520)) : width;
    const chart = echarts.init(null, null, { renderer: 'svg', ssr: true, width: w, height: h });
    const title = { text: spec.title, left: 10, top: 4, textStyle: { fontSize: 14, fontWeight: 600 } };
    const option = Object.assign({}, spec.option, { title: title });
    // Leave room for the title above the legend.
    option.legend = Object.assign({}, option.legend, { top: 26 });
    const shift = (g) => Object.assign({}, g, { top: typeof g.top === 'number' ? g.top + 26 : g.top });
    option.grid = Array.isArray(option.grid) ? option.grid.map(shift) : shift(option.grid || {});
    chart.setOption(option);
    const file = path.join(outDir, spec.id + '.svg');
    fs.writeFileSync(file, chart.renderToSVGString());
    chart.dispose();
    process.stdout.write(file + '\n');
  }
}

try {
  main();
  process.exit(0);
} catch (e) {
  process.stderr.write('lyapcert plots: ' + (e && e.stack ? e.stack : String(e)) + '\n');
  process.exit(1);
}
