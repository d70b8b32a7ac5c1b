// The run page: parameters, excitation, metadata, diagnostics, the analysis table,
// interactive time and spectrum plots, and downloads; in a class its course, team and
// author, and Delete where the caller may.

import { analysisRows } from "./analysis.js";
import { lineChart } from "./charts.js";
import { api, el, fillTable, kvTable, link, mayDelete, ownerText, query, session, showError } from "./common.js";

const id = query().get("id");
const errorBox = document.getElementById("error");
const channelSelect = document.getElementById("channel");

function downloads(run) {
  const base = `/api/v1/runs/${encodeURIComponent(run.id)}`;
  const box = document.getElementById("downloads");
  box.replaceChildren("Download: ",
    link(`${base}/samples?format=csv`, "samples (CSV)"), " · ",
    link(`${base}/samples`, "samples (JSON)"), " · ",
    link(`${base}/plot.svg`, "plot (SVG)"), " · ",
    link(`${base}/plot.png`, "plot (PNG)"));
  if (run.experiment && run.experiment.original) box.append(" · ", link(`${base}/original`, `original upload (${run.experiment.original.filename || "file"})`));
  box.append(" · ", link(`/compare?runs=${encodeURIComponent(run.id)}`, "compare…"));
}

async function plots(run, channel) {
  const base = `/api/v1/runs/${encodeURIComponent(run.id)}`;
  const samples = await api(`${base}/samples?channels=t,${channel}`);
  const info = run.channels.find((c) => c.name === channel) || {};
  const offset = info.offset_m || 0;
  const unit = info.unit || "m";
  lineChart(document.getElementById("time-chart"), {
    title: `${channel} of ${run.name}`,
    xLabel: "time t [s]",
    yLabel: `${channel} [${unit}]${offset ? ` (+ ${offset} m rest height)` : ""}`,
    x: samples.t,
    series: [{ label: channel, y: samples[channel].map((v) => v + offset) }],
  });
  const spectrum = await api(`${base}/spectrum?channel=${channel}&points=4096`);
  lineChart(document.getElementById("spectrum-chart"), {
    title: `amplitude spectrum of ${channel} (Hann, zero-padded)`,
    xLabel: "frequency f [Hz]",
    yLabel: `amplitude [${unit}]`,
    x: spectrum.frequencies_hz,
    series: [{ label: `|${channel}|`, y: spectrum.amplitudes_m }],
  });
}

async function offerDelete(run) {
  const who = await session().catch(() => null);
  if (!who || !mayDelete(who, run)) return;
  document.getElementById("actions").hidden = false;
  document.getElementById("delete").addEventListener("click", async () => {
    if (!window.confirm(`Delete the run “${run.name}” with its samples? This cannot be undone.`)) return;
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
  if (!id) throw new Error("no run id in the address (…/run?id=RUN_ID)");
  const run = await api(`/api/v1/runs/${encodeURIComponent(id)}`);
  document.title = `${run.name} · quartercar`;
  document.getElementById("title").textContent = run.name;
  document.getElementById("subtitle").textContent = `${run.kind} · ${run.status} · ${run.created_at} · ${run.n_samples ?? "–"} samples${run.error ? ` · ${run.error}` : ""}`;
  downloads(run);
  if (run.owner) {
    const owner = document.getElementById("owner");
    owner.textContent = `Course · team · author: ${ownerText(run)}`;
    owner.hidden = false;
  }
  offerDelete(run);
  const params = document.getElementById("params");
  if (run.params) params.append(kvTable(run.params, { m_s: "kg", m_u: "kg", k_s: "N/m", c_s: "N·s/m", k_t: "N/m", c_t: "N·s/m" }));
  else params.append(el("p", { class: "muted", text: "none given with the upload" }));
  const meta = document.getElementById("meta");
  if (run.excitation) meta.append(kvTable(run.excitation));
  meta.append(kvTable({ duration_s: run.duration_s, sample_rate_hz: run.sample_rate_hz, notes: run.notes }));
  if (Object.keys(run.tags || {}).length) meta.append(kvTable(run.tags));
  if (run.experiment && run.experiment.metadata) meta.append(kvTable(run.experiment.metadata));
  if (run.diagnostics) {
    document.getElementById("diagnostics-section").hidden = false;
    document.getElementById("diagnostics").append(
      kvTable(run.diagnostics),
      el("details", {}, el("summary", { text: "all diagnostics (JSON)" }), el("pre", { text: JSON.stringify(run.diagnostics, null, 2) })),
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
