// The upload form: choose or drop a Tracker file, preview what the server reads, set the
// metadata, store. Every text from the file or the server goes in as text, never as HTML.

import { analysisRows } from "./analysis.js";
import { api, clearFieldErrors, el, fillTable, link, num, numberText, parseTags, showError, showFieldErrors, t, tNodes } from "./common.js";

const $ = (id) => document.getElementById(id);
const form = $("form");
const previewButton = $("preview-button");
const storeButton = $("store-button");
let file = null;

const TEXT_FIELDS = ["name", "notes", "test", "rpm", "lobes", "load_kg", "units", "fps", "sprung", "unsprung"];
const PARAM_FIELDS = ["m_s", "m_u", "k_s", "c_s", "k_t"];
// The fields typed as numbers: sent with a decimal point whichever separator was typed.
const NUMBER_FIELDS = new Set(["rpm", "lobes", "load_kg", "fps", ...PARAM_FIELDS]);
const fieldText = (name) => (NUMBER_FIELDS.has(name) ? numberText($(name).value) : $(name).value.trim());

function clearErrors() {
  clearFieldErrors();
  $("problem").hidden = true;
  $("stored").hidden = true;
}

// A position column that does not fit the bench in the unit assumed: say so, offer the
// unit that fits, and store only when the user ticks that the numbers are right as read.
function showUnitsCheck(found) {
  const box = $("units-check");
  const force = $("force");
  if (!found.length) {
    box.hidden = true;
    force.checked = false;
    return;
  }
  const first = found[0];
  $("units-warning").textContent = t("upload.implausible", { track: first.track, column: first.column, min: num(first.min_m, 4), max: num(first.max_m, 4) });
  const use = $("use-likely-unit");
  use.hidden = !first.likely_unit;
  if (first.likely_unit) {
    use.textContent = t("upload.readAs", { unit: first.likely_unit });
    use.onclick = () => {
      $("units").value = first.likely_unit;
      preview();
    };
  }
  box.hidden = false;
}

// The same file read the same way is stored already: link to it, and store a new run
// only when the user asks for one.
function showDuplicateCheck(runId) {
  const box = $("duplicate-check");
  if (!runId) {
    box.hidden = true;
    $("copy").checked = false;
    return;
  }
  $("duplicate-note").replaceChildren(tNodes("upload.duplicate", { run: link(`/run?id=${encodeURIComponent(runId)}`, t("upload.runLink", { run: runId })) }));
  box.hidden = false;
}

function body() {
  const data = new FormData();
  data.append("file", file, file.name);
  for (const name of TEXT_FIELDS) {
    const value = fieldText(name);
    if (value !== "") data.append(name, value);
  }
  if (PARAM_FIELDS.some((name) => $(name).value.trim() !== "")) {
    for (const name of PARAM_FIELDS) data.append(name, fieldText(name));
  }
  for (const [key, value] of Object.entries(parseTags($("tags").value))) data.append("tag", `${key}:${value}`);
  for (const flag of ["force", "copy"]) if ($(flag).checked) data.append(flag, "true");
  return data;
}

// The lines of the file around the one at fault, that one marked.
async function excerpt(line, column) {
  const lines = (await file.text()).split(/\r\n|\n|\r/);
  if (lines.at(-1) === "") lines.pop();
  const pre = el("pre", { class: "lines" });
  for (let n = Math.max(1, line - 3); n <= Math.min(lines.length, line + 3); n++) {
    pre.append(el("span", { class: n === line ? "bad" : undefined, text: `${String(n).padStart(5)}  ${lines[n - 1] ?? ""}\n` }));
  }
  if (column) pre.append(el("span", { text: `${t("upload.where", { line, column })}\n` }));
  return pre;
}

// A problem goes next to each field it names and, in any case, into the box under the
// buttons, with the file's lines around the fault.
async function showProblem(error) {
  const problem = error.problem || {};
  showFieldErrors(problem);
  const box = $("problem");
  showError(box, error);
  if (problem.line) box.append(el("p", { text: t("upload.around") }), await excerpt(problem.line, problem.column));
}

async function send(url, doing) {
  clearErrors();
  $("status").textContent = doing;
  try {
    return await api(url, { method: "POST", body: body() });
  } catch (error) {
    $("preview").hidden = true;
    await showProblem(error);
    return null;
  } finally {
    $("status").textContent = "";
  }
}

function fillTracks(tracks) {
  for (const id of ["sprung", "unsprung"]) {
    const select = $(id);
    const chosen = select.value;
    select.replaceChildren(new Option(t("upload.automatic"), ""), ...tracks.map((track) => new Option(track.name, track.name)));
    select.value = tracks.some((track) => track.name === chosen) ? chosen : "";
  }
}

function showPreview(p) {
  const d = p.diagnostics;
  $("summary").textContent = t("upload.summary", { count: p.n_samples, channels: p.channels.join(", "), file: p.filename, bytes: p.size_bytes });
  showDuplicateCheck(p.duplicate_of);
  showUnitsCheck(d.implausible_units);
  fillTable($("diagnostics"), [
    [t("upload.d.variant"), d.variant],
    [t("upload.d.delimiter"), `${JSON.stringify(d.delimiter)} / ${d.decimal_separator}`],
    [t("upload.d.format"), `${d.precision}, ${d.encoding}, ${d.line_ending}`],
    [t("upload.d.tracks"), d.tracks.map((track) => `${track.name} (${track.columns.join(" ")})`).join("; ")],
    [t("upload.d.sprung"), `${d.sprung_track} / ${d.unsprung_track ?? "—"}`],
    [t("upload.d.rows"), `${d.rows_read} / ${d.rows_kept}`],
    ...(d.unsprung_track ? [[t("upload.d.gaps"), t("upload.d.gapsValue", { count: d.unsprung_gaps.rows, gaps: t("upload.d.gapCount", { count: d.unsprung_gaps.gaps }) })]] : []),
    [t("upload.d.interval"), t(d.frame_interval_uniform ? "upload.d.uniform" : "upload.d.notUniform", { interval: num(d.frame_interval_s, 5) }), "s"],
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
    const p = await send("/api/v1/experiments/preview", t("upload.reading.status"));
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
// A file chosen before this script ran (it waits for the messages first), or kept by the
// browser on a return to the page, fired its change event unheard: take it now.
if ($("file").files[0]) choose($("file").files[0]);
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
for (const id of ["units", "fps", "sprung", "unsprung", "test", "rpm", "lobes", "load_kg"]) {
  $(id).addEventListener("change", preview);
}

form.addEventListener("submit", async (e) => {
  e.preventDefault();
  if (!file) return;
  storeButton.disabled = true;
  try {
    const run = await send("/api/v1/experiments", t("upload.storing"));
    if (!run) return;
    const href = `/run?id=${encodeURIComponent(run.id)}`;
    if (run.duplicate) {
      // Nothing new was stored: say where it is, and offer a copy.
      $("stored").replaceChildren(tNodes("upload.alreadyStored", { run: link(href, run.name) }));
      $("stored").hidden = false;
      showDuplicateCheck(run.id);
      return;
    }
    $("stored").replaceChildren(tNodes("upload.stored", { run: link(href, run.name) }));
    $("stored").hidden = false;
    // Land on the new run's page.
    location.href = href;
  } finally {
    storeButton.disabled = false;
  }
});
