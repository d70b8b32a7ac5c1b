// The upload form: choose or drop a Tracker file, preview what the server reads, set the
// metadata, store. Every text from the file or the server goes in with textContent.

const $ = (id) => document.getElementById(id);
const form = $("form");
const previewButton = $("preview-button");
const storeButton = $("store-button");
let file = null;

const TEXT_FIELDS = ["name", "notes", "test", "rpm", "lobes", "load_kg", "units", "fps", "sprung", "unsprung"];
const PARAM_FIELDS = ["m_s", "m_u", "k_s", "c_s", "k_t"];

function el(tag, text, className) {
  const node = document.createElement(tag);
  if (text !== undefined && text !== null) node.textContent = String(text);
  if (className) node.className = className;
  return node;
}

function clearErrors() {
  for (const node of document.querySelectorAll(".field-error")) node.textContent = "";
  $("problem").hidden = true;
  $("problem").textContent = "";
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
  pre.textContent = "";
  const first = Math.max(1, line - 3);
  const last = Math.min(lines.length, line + 3);
  for (let n = first; n <= last; n++) {
    const row = el("span", `${String(n).padStart(5)}  ${lines[n - 1] ?? ""}\n`, n === line ? "bad" : "");
    pre.append(row);
  }
  if (column) pre.append(el("span", `line ${line}, column ${column}\n`));
  $("file-lines").hidden = false;
}

async function showProblem(problem) {
  const placed = [];
  for (const e of problem.errors ?? []) placed.push(fieldError(e.pointer, e.detail));
  if (problem.pointer && !(problem.errors ?? []).length) placed.push(fieldError(problem.pointer, problem.detail));
  if (problem.parameter) {
    const pointer = problem.parameter === "file" ? "file" : `/${problem.parameter}`;
    placed.push(fieldError(pointer, problem.detail));
  }
  if (problem.line) await showLines(problem.line, problem.column);
  if (!placed.some(Boolean)) {
    const box = $("problem");
    box.textContent = "";
    box.append(el("strong", problem.title ?? "Error"), el("span", ` (${problem.code ?? problem.status}): `), el("span", problem.detail ?? ""));
    box.hidden = false;
  }
}

async function send(url) {
  clearErrors();
  const response = await fetch(url, { method: "POST", body: body() });
  const json = await response.json().catch(() => ({ title: "Unreadable answer", detail: `HTTP ${response.status}` }));
  if (!response.ok) {
    $("preview").hidden = true;
    await showProblem(json);
    return null;
  }
  return json;
}

function row(tbody, key, value) {
  const tr = el("tr");
  tr.append(el("th", key), el("td", value));
  tbody.append(tr);
}

function fmt(x, digits = 4) {
  return typeof x === "number" ? x.toPrecision(digits) : x === null || x === undefined ? "—" : String(x);
}

function fillTracks(tracks) {
  for (const id of ["sprung", "unsprung"]) {
    const select = $(id);
    const chosen = select.value;
    select.textContent = "";
    select.append(new Option("automatic", ""));
    for (const t of tracks) select.append(new Option(t.name, t.name));
    select.value = tracks.some((t) => t.name === chosen) ? chosen : "";
  }
}

function showAnalysis(tbody, name, a) {
  if (!a) return;
  if (a.error) {
    row(tbody, name, `not analysed: ${a.error.message}`);
    return;
  }
  row(tbody, `${name} rest value [m]`, fmt(a.rest_value_m));
  if (a.free) {
    row(tbody, `${name} natural frequency [Hz]`, fmt(a.free.natural_frequency_hz));
    row(tbody, `${name} damping ratio`, fmt(a.free.damping_ratio, 3));
    if (a.free.decay) row(tbody, `${name} decay`, a.free.decay.better_fit);
  }
  if (a.forced) {
    row(tbody, `${name} excitation frequency [Hz]`, fmt(a.forced.frequency_hz));
    row(tbody, `${name} amplitude [m]`, fmt(a.forced.amplitude_m));
  }
  if (a.spectrum?.peak) row(tbody, `${name} spectral peak [Hz]`, fmt(a.spectrum.peak.frequency_hz));
}

function showPreview(p) {
  const d = p.diagnostics;
  $("summary").textContent = `${p.n_samples} samples of ${p.channels.join(", ")} from ${p.filename} (${p.size_bytes} bytes)` +
    (p.duplicate_of ? ` — this exact file is already stored as run ${p.duplicate_of}` : "");
  const diag = $("diagnostics");
  diag.textContent = "";
  row(diag, "Tracker variant", d.variant);
  row(diag, "delimiter / decimal", `${JSON.stringify(d.delimiter)} / ${d.decimal_separator}`);
  row(diag, "precision, encoding, line ends", `${d.precision}, ${d.encoding}, ${d.line_ending}`);
  row(diag, "tracks", d.tracks.map((t) => `${t.name} (${t.columns.join(" ")})`).join("; "));
  row(diag, "sprung / unsprung track", `${d.sprung_track} / ${d.unsprung_track ?? "—"}`);
  row(diag, "rows read / kept", `${d.rows_read} / ${d.rows_kept}`);
  row(diag, "frame interval [s]", `${fmt(d.frame_interval_s)}${d.frame_interval_uniform ? " (uniform)" : " (not uniform)"}`);
  const warnings = $("warnings");
  warnings.textContent = "";
  for (const w of d.warnings) warnings.append(el("li", w));
  fillTracks(d.tracks);

  const table = $("rows");
  table.textContent = "";
  const head = el("tr");
  head.append(el("th", "t [s]"));
  for (const c of p.columns) head.append(el("th", `${c.track}: ${c.name}${c.unit ? ` [${c.unit}]` : ""}`));
  table.append(head);
  p.head.t.forEach((t, i) => {
    const tr = el("tr");
    tr.append(el("td", fmt(t, 6)));
    for (const c of p.columns) tr.append(el("td", fmt(c.head[i], 5)));
    table.append(tr);
  });
  const analysis = $("analysis");
  analysis.textContent = "";
  showAnalysis(analysis, "z_s", p.analysis.z_s);
  showAnalysis(analysis, "z_u", p.analysis.z_u);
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
drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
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
    const box = $("stored");
    box.textContent = "";
    box.append(el("span", run.duplicate ? "This file was already stored: " : "Stored as run "));
    const link = el("a", run.name);
    link.href = `/run?id=${encodeURIComponent(run.id)}`;
    box.append(link);
    box.hidden = false;
    // Land on the new run's page.
    location.href = link.href;
  } finally {
    storeButton.disabled = false;
  }
});
