// The compare page: state lives in the address (?runs=…&channel=…&reference=…&align=…),
// so a comparison can be shared by its URL.

import { joinSeries, lineChart } from "./charts.js";
import { api, el, link, num, query, showError, t, tNodes, tValue } from "./common.js";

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
  if (d.rel === null || d.rel === undefined) return num(d.abs, digits);
  return t("compare.difference", { abs: num(d.abs, digits), rel: num(100 * d.rel, 3) });
}

// One table of a row per run: a header row, then the run's name and its cells.
function perRunTable(table, result, headers, cells) {
  table.replaceChildren(el("tr", {}, ...[t("compare.col.run")].concat(headers).map((h) => el("th", { scope: "col", text: h }))));
  for (const r of result.runs) {
    const name = r.id === result.reference ? t("compare.asReference", { name: r.name }) : r.name;
    table.append(el("tr", { "data-run": r.id }, el("th", { scope: "row" }, link(`/run?id=${encodeURIComponent(r.id)}`, name)), ...cells(r)));
  }
}

// The agreement metrics and the differences of the analysed values, as two tables that
// each fit the page.
function metricsTables(result) {
  perRunTable(document.getElementById("metrics"), result,
    [t("compare.col.alignment"), t("compare.col.lag"), t("compare.col.offset"), `RMSE [${result.unit}]`, "NRMSE", "R²", t("compare.col.maxError", { unit: result.unit })],
    (r) => {
      const m = r.metrics || {};
      return [
        el("td", { text: tValue("alignment", r.alignment) }),
        el("td", { text: num(r.lag_s) }),
        el("td", { text: num(r.offset_m) }),
        el("td", { class: "rmse", text: num(m.rmse) }),
        el("td", { text: num(m.nrmse, 3) }),
        el("td", { class: "r2", text: num(m.r2, 5) }),
        el("td", { text: num(m.max_abs_error) }),
      ];
    });
  perRunTable(document.getElementById("differences"), result,
    [t("compare.col.kind"), "Δf [Hz]", "Δζ", t("compare.col.dAmplitude"), t("compare.col.dPhase")],
    (r) => {
      const d = r.differences || {};
      return [
        el("td", { text: tValue("kind", r.kind) }),
        el("td", { class: "d-frequency", text: difference(d.frequency_hz) }),
        el("td", { text: difference(d.damping_ratio, 3) }),
        el("td", { text: difference(d.amplitude_m) }),
        el("td", { text: difference(d.phase_deg) }),
      ];
    });
}

function charts(result) {
  const label = (r) => (r.id === result.reference ? t("compare.asReference", { name: r.name }) : r.name);
  const overlay = joinSeries(result.runs.map((r) => ({ x: r.series.t, y: r.series.y })));
  lineChart(document.getElementById("overlay-chart"), {
    title: t("compare.chart.overlay", { channel: result.channel }),
    xLabel: t("chart.time"),
    yLabel: `${result.channel} [${result.unit}]`,
    x: overlay.x,
    series: result.runs.map((r, i) => ({ label: label(r), y: overlay.ys[i] })),
  });
  const colour = new Map(result.runs.map((r, i) => [r.id, i]));
  const withResidual = result.runs.filter((r) => r.residual);
  const residuals = joinSeries(withResidual.map((r) => ({ x: r.residual.t, y: r.residual.y })));
  lineChart(document.getElementById("residual-chart"), {
    title: t("compare.chart.residual"),
    xLabel: t("chart.time"),
    yLabel: t("compare.chart.residualAxis", { unit: result.unit }),
    x: residuals.x,
    series: withResidual.map((r, i) => ({ label: r.name, y: residuals.ys[i], colour: colour.get(r.id) })),
    height: 220,
  });
  const f = result.spectra.f_hz;
  const top = Math.min(f.length, Math.max(16, f.findIndex((v) => v > 30) + 1 || f.length));
  lineChart(document.getElementById("spectrum-chart"), {
    title: t("compare.chart.spectra"),
    xLabel: t("chart.frequency"),
    yLabel: t("chart.amplitude", { unit: result.unit }),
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
  // The method is the server's words, in English.
  const method = el("span", { lang: "en", text: result.grid.method });
  document.getElementById("method").replaceChildren(
    tNodes("compare.grid", { count: result.grid.n, start: num(result.grid.start_s), step: num(result.grid.step_s), method }));
  const plots = document.createDocumentFragment();
  plots.append(link(`/api/v1/compare/plot.svg?${q}`, "SVG"), " · ", link(`/api/v1/compare/plot.png?${q}`, "PNG"), " · ",
    link(`/api/v1/compare/plot.svg?${q}&domain=frequency`, t("compare.share.spectra")), " · ", link(`/api/v1/compare?${q}`, "JSON"));
  document.getElementById("share").replaceChildren(tNodes("compare.share", { comparison: link(location.href, t("compare.share.this")), plots }));
}

document.getElementById("controls").addEventListener("submit", (event) => {
  event.preventDefault();
  run().catch((e) => showError(errorBox, e));
});
if (state.get("reference")) inputs.reference.append(el("option", { value: state.get("reference"), text: state.get("reference") }));
if (inputs.runs.value.split(",").filter(Boolean).length >= 2) run().catch((e) => showError(errorBox, e));
