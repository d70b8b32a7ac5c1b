// The run page: parameters, excitation, metadata, diagnostics, the analysis table,
// interactive time and spectrum plots, and downloads; in a class its course, team and
// author, and Delete where the caller may.

import { analysisRows } from "./analysis.js";
import { lineChart } from "./charts.js";
import { api, csvUrl, el, fillTable, kvTable, link, mayDelete, num, ownerText, query, session, showError, t, tNodes, tValue } from "./common.js";

const id = query().get("id");
const errorBox = document.getElementById("error");
const channelSelect = document.getElementById("channel");

function downloads(run) {
  const base = `/api/v1/runs/${encodeURIComponent(run.id)}`;
  const box = document.getElementById("downloads");
  const links = [
    link(csvUrl(`${base}/samples?format=csv`), t("run.download.samplesCsv")),
    link(`${base}/samples`, t("run.download.samplesJson")),
    link(`${base}/plot.svg`, t("run.download.plotSvg")),
    link(`${base}/plot.png`, t("run.download.plotPng")),
  ];
  if (run.experiment && run.experiment.original) {
    links.push(link(`${base}/original`, t("run.download.original", { file: run.experiment.original.filename || t("run.download.file") })));
  }
  links.push(link(`/compare?runs=${encodeURIComponent(run.id)}`, t("run.download.compare")));
  const list = document.createDocumentFragment();
  links.forEach((a, i) => list.append(i ? " · " : "", a));
  box.replaceChildren(tNodes("run.download", { links: list }));
}

async function plots(run, channel) {
  const base = `/api/v1/runs/${encodeURIComponent(run.id)}`;
  const samples = await api(`${base}/samples?channels=t,${channel}`);
  const info = run.channels.find((c) => c.name === channel) || {};
  const offset = info.offset_m || 0;
  const unit = info.unit || "m";
  lineChart(document.getElementById("time-chart"), {
    title: t("run.chart.time", { channel, name: run.name }),
    xLabel: t("chart.time"),
    yLabel: offset ? t("run.chart.offsetAxis", { channel, unit, offset: num(offset, 6) }) : `${channel} [${unit}]`,
    x: samples.t,
    series: [{ label: channel, y: samples[channel].map((v) => v + offset) }],
  });
  const spectrum = await api(`${base}/spectrum?channel=${channel}&points=4096`);
  lineChart(document.getElementById("spectrum-chart"), {
    title: t("run.chart.spectrum", { channel }),
    xLabel: t("chart.frequency"),
    yLabel: t("chart.amplitude", { unit }),
    x: spectrum.frequencies_hz,
    series: [{ label: `|${channel}|`, y: spectrum.amplitudes_m }],
  });
}

async function offerDelete(run) {
  const who = await session().catch(() => null);
  if (!who || !mayDelete(who, run)) return;
  document.getElementById("actions").hidden = false;
  document.getElementById("delete").addEventListener("click", async () => {
    if (!window.confirm(t("run.confirmDelete", { name: run.name }))) return;
    errorBox.hidden = true;
    try {
      await api(`/api/v1/runs/${encodeURIComponent(run.id)}`, { method: "DELETE" });
      location.assign("/");
    } catch (e) {
      showError(errorBox, e);
    }
  });
}

async function main() {
  if (!id) throw new Error(t("run.noId"));
  const run = await api(`/api/v1/runs/${encodeURIComponent(id)}`);
  document.title = `${run.name} · quartercar`;
  document.getElementById("title").textContent = run.name;
  const samples = run.n_samples === null || run.n_samples === undefined ? t("run.noSamples") : t("run.samples", { count: run.n_samples });
  const subtitle = [tValue("kind", run.kind), tValue("status", run.status), run.created_at, samples];
  if (run.error) subtitle.push(run.error);
  document.getElementById("subtitle").textContent = subtitle.join(" · ");
  downloads(run);
  if (run.owner) {
    const owner = document.getElementById("owner");
    owner.textContent = t("run.owner", { owner: ownerText(run) });
    owner.hidden = false;
  }
  offerDelete(run);
  const params = document.getElementById("params");
  if (run.params) params.append(kvTable(run.params, { m_s: "kg", m_u: "kg", k_s: "N/m", c_s: "N·s/m", k_t: "N/m", c_t: "N·s/m" }));
  else params.append(el("p", { class: "muted", text: t("run.noParams") }));
  const meta = document.getElementById("meta");
  if (run.excitation) meta.append(kvTable(run.excitation));
  meta.append(kvTable({ duration_s: run.duration_s, sample_rate_hz: run.sample_rate_hz, notes: run.notes }));
  if (Object.keys(run.tags || {}).length) meta.append(kvTable(run.tags));
  if (run.experiment && run.experiment.metadata) meta.append(kvTable(run.experiment.metadata));
  if (run.diagnostics) {
    document.getElementById("diagnostics-section").hidden = false;
    document.getElementById("diagnostics").append(
      kvTable(run.diagnostics),
      el("details", {}, el("summary", { text: t("run.allDiagnostics") }), el("pre", { text: JSON.stringify(run.diagnostics, null, 2) })),
    );
  }
  // The sprung mass first: it is what the bench is tracked by.
  for (const name of ["z_s", "z_u"]) {
    if (run.channels.some((c) => c.name === name)) channelSelect.append(el("option", { value: name, text: name }));
  }
  const show = async () => {
    const channel = channelSelect.value || "z_s";
    fillTable(document.getElementById("analysis"), analysisRows(run.analysis && run.analysis[channel]));
    if (run.status === "succeeded") await plots(run, channel);
  };
  channelSelect.addEventListener("change", () => show().catch((e) => showError(errorBox, e)));
  await show();
}

main().catch((e) => showError(errorBox, e));
