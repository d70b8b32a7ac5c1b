// The upload form: choose or drop a Tracker file, preview what the server reads, set the
// metadata, store. Every text from the file or the server goes in as text, never as HTML.

import { analysisRows } from "./analysis.js";
import { api, el, fillTable, link, num, showError } from "./common.js";

const $ = (id) => document.getElementById(id);
const form = $("form");
const previewButton = $("preview-button");
const storeButton = $("store-button");
let file = null;

const TEXT_FIELDS = ["name", "notes", "test", "rpm", "lobes", "load_kg", "units", "fps", "sprung", "unsprung"];
const PARAM_FIELDS = ["m_s", "m_u", "k_s", "c_s", "k_t"];

function clearErrors() {
  for (const node of document.querySelectorAll(".field-error")) node.textContent = "";
  $("problem").hidden = true;
  $("file-lines").hidden = true;
  $("stored").hidden = true;
}

function body() {
  const data = new FormData();
  data.append("file", file, file.name);
  for (const name of TEXT_FIELDS) {
    const value = $(name).value.trim();
    if (value !== "") data.append(name, value);
  }
  if (PARAM_FIELDS.some((name) => $(name).value.trim() !== "")) {
    for (const name of PARAM_FIELDS) data.append(name, $(name).value.trim());
  }
  for (const tag of $("tags").value.split(",").map((t) => t.trim()).filter(Boolean)) {
    data.append("tag", tag);
  }
  return data;
}

function fieldError(pointer, message) {
  const target = document.querySelector(`.field-error[data-for="${CSS.escape(pointer)}"]`);
  if (!target) return false;
  target.textContent = target.textContent ? `${target.textContent}; ${message}` : message;
  return true;
}

async function showLines(line, column) {
  const text = await file.text();
  const lines = text.split(/\r\n|\n|\r/);
  const pre = $("lines");
  pre.replaceChildren();
  const first = Math.max(1, line - 3);
  const last = Math.min(lines.length, line + 3);
  for (let n = first; n <= last; n++) {
    pre.append(el("span", { class: n === line ? "bad" : undefined, text: `${String(n).padStart(5)}  ${lines[n - 1] ?? ""}\n` }));
  }
  if (column) pre.append(el("span", { text: `line ${line}, column ${column}\n` }));
  $("file-lines").hidden = false;
}

async function showProblem(error) {
  const problem = error.problem || {};
  const placed = [];
  for (const e of problem.errors ?? []) placed.push(fieldError(e.pointer, e.detail));
  if (problem.pointer && !(problem.errors ?? []).length) placed.push(fieldError(problem.pointer, problem.detail));
  if (problem.parameter) {
    const pointer = problem.parameter === "file" ? "file" : `/${problem.parameter}`;
    placed.push(fieldError(pointer, problem.detail));
  }
  if (problem.line) await showLines(problem.line, problem.column);
  if (!placed.some(Boolean)) showError($("problem"), error);
}

async function send(url) {
  clearErrors();
  try {
    return await api(url, { method: "POST", body: body() });
  } catch (error) {
    $("preview").hidden = true;
    await showProblem(error);
    return null;
  }
}

function fillTracks(tracks) {
  for (const id of ["sprung", "unsprung"]) {
    const select = $(id);
    const chosen = select.value;
    select.replaceChildren(new Option("automatic", ""), ...tracks.map((t) => new Option(t.name, t.name)));
    select.value = tracks.some((t) => t.name === chosen) ? chosen : "";
  }
}

function showPreview(p) {
  const d = p.diagnostics;
  $("summary").textContent = `${p.n_samples} samples of ${p.channels.join(", ")} from ${p.filename} (${p.size_bytes} bytes)` +
    (p.duplicate_of ? ` — this exact file is already stored as run ${p.duplicate_of}` : "");
  fillTable($("diagnostics"), [
    ["Tracker variant", d.variant],
    ["delimiter / decimal", `${JSON.stringify(d.delimiter)} / ${d.decimal_separator}`],
    ["precision, encoding, line ends", `${d.precision}, ${d.encoding}, ${d.line_ending}`],
    ["tracks", d.tracks.map((t) => `${t.name} (${t.columns.join(" ")})`).join("; ")],
    ["sprung / unsprung track", `${d.sprung_track} / ${d.unsprung_track ?? "—"}`],
    ["rows read / kept", `${d.rows_read} / ${d.rows_kept}`],
    ["frame interval", `${num(d.frame_interval_s, 5)}${d.frame_interval_uniform ? " (uniform)" : " (not uniform)"}`, "s"],
  ]);
  $("warnings").replaceChildren(...d.warnings.map((w) => el("li", { text: w })));
  fillTracks(d.tracks);

  const head = el("tr", {}, el("th", { text: "t [s]" }), ...p.columns.map((c) => el("th", { text: `${c.track}: ${c.name}${c.unit ? ` [${c.unit}]` : ""}` })));
  const rows = p.head.t.map((t, i) => el("tr", {}, el("td", { text: num(t, 6) }), ...p.columns.map((c) => el("td", { text: num(c.head[i], 5) }))));
  $("rows").replaceChildren(head, ...rows);
  const analysis = $("analysis");
  analysis.replaceChildren();
  for (const channel of ["z_s", "z_u"]) {
    if (!p.analysis[channel]) continue;
    const table = el("table", { class: "analysis" });
    fillTable(table, analysisRows(p.analysis[channel]));
    analysis.append(el("h4", { text: channel }), table);
  }
  if (!$("name").value) $("name").placeholder = p.name;
  $("preview").hidden = false;
}

async function preview() {
  if (!file) return;
  previewButton.disabled = true;
  try {
    const p = await send("/api/v1/experiments/preview");
    if (p) showPreview(p);
  } finally {
    previewButton.disabled = false;
  }
}

function choose(chosen) {
  file = chosen ?? null;
  previewButton.disabled = storeButton.disabled = !file;
  if (file) preview();
}

$("file").addEventListener("change", (e) => choose(e.target.files[0]));
const drop = $("drop");
drop.addEventListener("dragover", (e) => {
  e.preventDefault();
  drop.classList.add("over");
});
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault();
  drop.classList.remove("over");
  choose(e.dataTransfer.files[0]);
});
previewButton.addEventListener("click", preview);
for (const id of ["units", "fps", "sprung", "unsprung", "test", "rpm", "lobes"]) {
  $(id).addEventListener("change", preview);
}

form.addEventListener("submit", async (e) => {
  e.preventDefault();
  if (!file) return;
  storeButton.disabled = true;
  try {
    const run = await send("/api/v1/experiments");
    if (!run) return;
    const href = `/run?id=${encodeURIComponent(run.id)}`;
    $("stored").replaceChildren(run.duplicate ? "This file was already stored: " : "Stored as run ", link(href, run.name));
    $("stored").hidden = false;
    // Land on the new run's page.
    location.href = href;
  } finally {
    storeButton.disabled = false;
  }
});
