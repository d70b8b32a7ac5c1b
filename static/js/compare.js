// The compare page: state lives in the address (?runs=…&channel=…&reference=…&align=…),
// so a comparison can be shared by its URL.

import { joinSeries, lineChart } from "./charts.js";
import { api, el, link, num, query, showError } from "./common.js";

const errorBox = document.getElementById("error");
const state = query();
const inputs = {
  runs: document.getElementById("runs"),
  channel: document.getElementById("channel"),
  reference: document.getElementById("reference"),
  align: document.getElementById("align"),
};
inputs.runs.value = state.get("runs") || "";
inputs.channel.value = state.get("channel") || "z_s";
inputs.align.value = state.get("align") || "auto";

function currentQuery() {
  const q = new URLSearchParams();
  q.set("runs", inputs.runs.value.split(",").map((s) => s.trim()).filter(Boolean).join(","));
  q.set("channel", inputs.channel.value);
  if (inputs.reference.value) q.set("reference", inputs.reference.value);
  q.set("align", inputs.align.value);
  return q;
}

function difference(d, digits = 4) {
  if (!d) return "–";
  const rel = d.rel === null || d.rel === undefined ? "" : ` (${num(100 * d.rel, 3)} %)`;
  return `${num(d.abs, digits)}${rel}`;
}

// One table of a row per run: a header row, then the run's name and its cells.
function perRunTable(table, result, headers, cells) {
  table.replaceChildren(el("tr", {}, ...["run"].concat(headers).map((h) => el("th", { scope: "col", text: h }))));
  for (const r of result.runs) {
    const name = r.id === result.reference ? `${r.name} (reference)` : r.name;
    table.append(el("tr", { "data-run": r.id }, el("th", { scope: "row" }, link(`/run?id=${encodeURIComponent(r.id)}`, name)), ...cells(r)));
  }
}

// The agreement metrics and the differences of the analysed values, as two tables that
// each fit the page.
function metricsTables(result) {
  perRunTable(document.getElementById("metrics"), result,
    ["alignment", "lag [s]", "offset [m]", `RMSE [${result.unit}]`, "NRMSE", "R²", `max |error| [${result.unit}]`],
    (r) => {
      const m = r.metrics || {};
      return [
        el("td", { text: r.alignment }),
        el("td", { text: num(r.lag_s) }),
        el("td", { text: num(r.offset_m) }),
        el("td", { class: "rmse", text: num(m.rmse) }),
        el("td", { text: num(m.nrmse, 3) }),
        el("td", { class: "r2", text: num(m.r2, 5) }),
        el("td", { text: num(m.max_abs_error) }),
      ];
    });
  perRunTable(document.getElementById("differences"), result,
    ["kind", "Δf [Hz]", "Δζ", "Δamplitude [m]", "Δphase [°]"],
    (r) => {
      const d = r.differences || {};
      return [
        el("td", { text: r.kind }),
        el("td", { class: "d-frequency", text: difference(d.frequency_hz) }),
        el("td", { text: difference(d.damping_ratio, 3) }),
        el("td", { text: difference(d.amplitude_m) }),
        el("td", { text: difference(d.phase_deg) }),
      ];
    });
}

function charts(result) {
  const label = (r) => (r.id === result.reference ? `${r.name} (reference)` : r.name);
  const overlay = joinSeries(result.runs.map((r) => ({ x: r.series.t, y: r.series.y })));
  lineChart(document.getElementById("overlay-chart"), {
    title: `${result.channel}, aligned to the reference`,
    xLabel: "time t [s]",
    yLabel: `${result.channel} [${result.unit}]`,
    x: overlay.x,
    series: result.runs.map((r, i) => ({ label: label(r), y: overlay.ys[i] })),
  });
  const colour = new Map(result.runs.map((r, i) => [r.id, i]));
  const withResidual = result.runs.filter((r) => r.residual);
  const residuals = joinSeries(withResidual.map((r) => ({ x: r.residual.t, y: r.residual.y })));
  lineChart(document.getElementById("residual-chart"), {
    title: "run − reference",
    xLabel: "time t [s]",
    yLabel: `residual [${result.unit}]`,
    x: residuals.x,
    series: withResidual.map((r, i) => ({ label: r.name, y: residuals.ys[i], colour: colour.get(r.id) })),
    height: 220,
  });
  const f = result.spectra.f_hz;
  const top = Math.min(f.length, Math.max(16, f.findIndex((v) => v > 30) + 1 || f.length));
  lineChart(document.getElementById("spectrum-chart"), {
    title: "amplitude spectra on the common grid",
    xLabel: "frequency f [Hz]",
    yLabel: `amplitude [${result.unit}]`,
    x: f.slice(0, top),
    series: result.runs.map((r) => ({ label: label(r), y: (result.spectra.amplitudes[r.id] || []).slice(0, top) })),
  });
}

async function run() {
  errorBox.hidden = true;
  const q = currentQuery();
  history.replaceState(null, "", `/compare?${q}`);
  const result = await api(`/api/v1/compare?${q}`);
  const ids = result.runs.map((r) => r.id);
  inputs.reference.replaceChildren(...result.runs.map((r) => el("option", { value: r.id, text: r.name })));
  inputs.reference.value = result.reference;
  if (!ids.includes(inputs.reference.value)) inputs.reference.value = ids[0];
  metricsTables(result);
  charts(result);
  document.getElementById("method").textContent =
    `Grid: ${result.grid.n} points from ${num(result.grid.start_s)} s every ${num(result.grid.step_s)} s; ${result.grid.method}.`;
  const share = document.getElementById("share");
  share.replaceChildren("Share: ", link(location.href, "this comparison"), " · plots: ",
    link(`/api/v1/compare/plot.svg?${q}`, "SVG"), " · ", link(`/api/v1/compare/plot.png?${q}`, "PNG"), " · ",
    link(`/api/v1/compare/plot.svg?${q}&domain=frequency`, "spectra (SVG)"), " · ", link(`/api/v1/compare?${q}`, "JSON"));
}

document.getElementById("controls").addEventListener("submit", (event) => {
  event.preventDefault();
  run().catch((e) => showError(errorBox, e));
});
if (state.get("reference")) inputs.reference.append(el("option", { value: state.get("reference"), text: state.get("reference") }));
if (inputs.runs.value.split(",").filter(Boolean).length >= 2) run().catch((e) => showError(errorBox, e));
