// Bar charts with uPlot (vendored, web/vendor/uplot).
import uPlot from '../vendor/uplot/uPlot.esm.js';

// A bar chart in `host`: xs (bin centres or counts), ys (heights). Returns the uPlot instance.
export function barChart(host, { xs, ys, xLabel, yLabel, title, color = '#6ab0ff', integerX = false }) {
  host.replaceChildren();
  const width = Math.max(260, host.clientWidth || 400);
  // Half a bin of room on either side, so that the end bars are drawn whole.
  const step = xs.length > 1 ? xs[1] - xs[0] : 1;
  const xRange = xs.length ? [xs[0] - step / 2, xs[xs.length - 1] + step / 2] : [0, 1];
  const opts = {
    title,
    width,
    height: 220,
    legend: { show: false },
    cursor: { drag: { x: false, y: false } },
    scales: { x: { time: false, range: () => xRange }, y: { range: (u, min, max) => [0, Math.max(1, max) * 1.1] } },
    axes: [
      { label: xLabel, stroke: '#c8d1db', grid: { stroke: 'rgba(255,255,255,0.08)' },
        ...(integerX ? { incrs: [1, 2, 5, 10, 20, 50, 100], values: (u, splits) => splits.map((v) => String(Math.round(v))) } : {}) },
      { label: yLabel, stroke: '#c8d1db', grid: { stroke: 'rgba(255,255,255,0.08)' },
        incrs: [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000], values: (u, splits) => splits.map((v) => String(Math.round(v))) },
    ],
    series: [
      {},
      {
        label: yLabel,
        stroke: color,
        fill: color + '99',
        width: 1,
        points: { show: false },
        paths: uPlot.paths.bars({ size: [0.8, 60] }),
      },
    ],
  };
  const chart = new uPlot(opts, [xs, ys], host);
  const ro = new ResizeObserver(() => {
    const w = Math.max(260, host.clientWidth);
    if (Math.abs(w - chart.width) > 2) chart.setSize({ width: w, height: 220 });
  });
  ro.observe(host);
  host.dataset.bars = String(ys.filter((v) => v > 0).length);
  return chart;
}

// A histogram of values into `bins` equal bins over [0, max].
export function histogram(values, bins = 12) {
  const finite = values.filter((v) => Number.isFinite(v));
  const max = finite.length ? Math.max(...finite) : 1;
  const width = max > 0 ? max / bins : 1;
  const xs = [];
  const ys = new Array(bins).fill(0);
  for (let i = 0; i < bins; i++) xs.push((i + 0.5) * width);
  for (const v of finite) ys[Math.min(bins - 1, Math.floor(v / width))] += 1;
  return { xs, ys };
}
