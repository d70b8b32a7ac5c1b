// Interactive plots with the vendored uPlot (global `uPlot`): drag to zoom, double-click to
// reset, the cursor shows values. Colours are the Okabe–Ito palette used by the server's
// SVG plots, which stays distinguishable for colour-blind readers. Numbers on the axes and
// in the legend are written in the page's language (a decimal comma in pt-BR).

import { lang, num } from "./common.js";

const tick = new Intl.NumberFormat(lang, { maximumSignificantDigits: 6, useGrouping: false });
const ticks = (u, splits) => splits.map((v) => (v === null || v === undefined ? "" : tick.format(v)));

export const PALETTE = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];
const DASHES = [[], [6, 3], [2, 2], [8, 3, 2, 3], [4, 4], [1, 3], [10, 4]];

function width(container) {
  return Math.max(280, Math.min(container.clientWidth || 800, 1100));
}

/// A line chart of `series` ({label, y, colour?}) over shared `x` into `container`;
/// `colour` is a palette index, so a run keeps its colour from chart to chart. `logX`
/// spaces the x axis logarithmically (positive x only).
export function lineChart(container, { title, xLabel, yLabel, x, series, height = 320, logX = false }) {
  container.replaceChildren();
  const opts = {
    title,
    width: width(container),
    height,
    // A log axis spans the data, not the decades around it.
    scales: { x: logX ? { time: false, distr: 3, log: 10, range: (u, min, max) => [min, max] } : { time: false } },
    axes: [{ label: xLabel, values: ticks }, { label: yLabel, size: 70, values: ticks }],
    series: [{ label: xLabel, value: (u, v) => num(v, 6) }].concat(
      series.map((s, i) => ({
        label: s.label,
        stroke: PALETTE[(s.colour ?? i) % PALETTE.length],
        dash: DASHES[(s.colour ?? i) % DASHES.length],
        width: 1.6,
        value: (u, v) => num(v, 5),
      })),
    ),
    cursor: { drag: { x: true, y: true } },
  };
  const chart = new uPlot(opts, [x].concat(series.map((s) => s.y)), container);
  window.addEventListener("resize", () => chart.setSize({ width: width(container), height }));
  return chart;
}

/// Several series with their own x into one chart: joins them on the union of x values.
export function joinSeries(list) {
  const xs = Array.from(new Set(list.flatMap((s) => s.x))).sort((a, b) => a - b);
  const index = new Map(xs.map((x, i) => [x, i]));
  const ys = list.map((s) => {
    const y = new Array(xs.length).fill(null);
    s.x.forEach((x, k) => {
      y[index.get(x)] = s.y[k];
    });
    return y;
  });
  return { x: xs, ys };
}
