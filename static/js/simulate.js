// The simulate page: parameters with presets, an excitation form per kind, the modal table
// and |z_s/z_r| updated as the parameters change, and submission of the simulation.

import { lineChart } from "./charts.js";
import { api, clearFieldErrors, el, inputNumber, num, parseNumber, parseTags, postJson, showError, showFieldErrors, submissionKeys, t, tValue } from "./common.js";

const form = document.getElementById("form");
const errorBox = document.getElementById("error");
const statusText = document.getElementById("status");
const fields = document.getElementById("excitation-fields");
const TABLE1 = { m_s: 1.6, m_u: 0.6, k_s: 200, c_s: 8, k_t: 10000, c_t: 0 };

// Fields of each excitation kind: [name, label key, default].
const KINDS = {
  release: [["from_height_m", "field.fromHeight", 0.55], ["rest_height_m", "field.restHeight", 0.37]],
  harmonic: [["amplitude_m", "field.amplitude", 0.01], ["frequency_hz", "field.frequency", 2.9], ["phase_deg", "field.phase", 0]],
  cam: [["rpm", "field.camSpeed", 90], ["lift_m", "field.lift", 0.02], ["lobes", "field.lobes", 2]],
  step: [["amplitude_m", "field.height", 0.02], ["t0_s", "field.at", 0]],
  chirp: [["amplitude_m", "field.amplitude", 0.01], ["f_start_hz", "field.from", 0.5], ["f_end_hz", "field.to", 10]],
  bump: [["height_m", "field.height", 0.02], ["length_m", "field.length", 0.3], ["speed_m_s", "field.speed", 1], ["t0_s", "field.at", 0.5]],
  road: [["speed_m_s", "field.speed", 2], ["seed", "field.seed", 1], ["length_scale", "field.lengthScale", 0.1]],
  none: [],
};

// A number field's value (a decimal comma is fine in pt-BR); an empty field is 0, and
// what is not a number goes to the server as null, which names the field at fault.
function fieldNumber(text) {
  return String(text ?? "").trim() === "" ? 0 : parseNumber(text);
}

function renderKind() {
  const kind = document.getElementById("kind").value;
  fields.replaceChildren();
  for (const [name, label, value] of KINDS[kind]) {
    const input = el("input", { name: `x_${name}`, inputmode: "decimal", autocomplete: "off", value: inputNumber(value) });
    fields.append(el("label", {}, `${t(`simulate.${label}`)} `, input, el("span", { class: "field-error", "data-for": `/excitation/${name}` })));
  }
  if (kind === "road") {
    const select = el("select", { name: "x_class" }, ..."ABCDEFGH".split("").map((c) => el("option", { text: c })));
    select.value = "C";
    fields.append(el("label", {}, `${t("simulate.field.roadClass")} `, select));
  }
  if (kind === "release") {
    // The body lift is the linear model's default; a bench lift makes its tire pull and is
    // refused unless the model lets the tire leave the road.
    const lift = el("select", { name: "x_lift" }, el("option", { value: "body", text: t("simulate.lift.body") }), el("option", { value: "bench", text: t("simulate.lift.bench") }));
    fields.append(el("label", {}, `${t("simulate.field.liftKind")} `, lift));
  }
}

function params() {
  const data = new FormData(form);
  return Object.fromEntries(["m_s", "m_u", "k_s", "c_s", "k_t", "c_t"].map((k) => [k, fieldNumber(data.get(k))]));
}

function request() {
  const data = new FormData(form);
  const kind = document.getElementById("kind").value;
  const excitation = { kind };
  for (const [key, value] of data.entries()) {
    if (!key.startsWith("x_")) continue;
    const name = key.slice(2);
    excitation[name] = name === "class" || name === "lift" ? value : fieldNumber(value);
  }
  return {
    name: data.get("name") || undefined,
    params: params(),
    excitation,
    duration_s: fieldNumber(data.get("duration_s")),
    sample_rate_hz: fieldNumber(data.get("sample_rate_hz")),
    tags: parseTags(data.get("tags")),
  };
}

// Where the transmissibility axis ends: past the wheel-hop mode, whatever the parameters.
// The squares of the two undamped natural frequencies add up to the trace of M⁻¹K,
// k_s/m_s + (k_s + k_t)/m_u, so its square root over 2π lies between the wheel-hop
// frequency and √2 times it; 1.5 times that ends the axis at 1.5 to 2.1 times the
// wheel-hop frequency (31 Hz for the Table 1 bench, whose wheel hops at 20.75 Hz).
function responseTop(p) {
  return (1.5 * Math.sqrt(p.k_s / p.m_s + (p.k_s + p.k_t) / p.m_u)) / (2 * Math.PI);
}

let modalTimer = null;
async function updateModal() {
  clearFieldErrors();
  try {
    const p = params();
    const m = await postJson("/api/v1/modal", { params: p, f_min_hz: 0.1, f_max_hz: responseTop(p), points: 400 });
    const table = document.getElementById("modal");
    table.replaceChildren(el("tr", {}, ...[t("simulate.col.mode"), t("simulate.col.undamped"), t("simulate.col.natural"), t("simulate.col.damped"), "ζ"].map((h) => el("th", { text: h }))));
    for (const [name, mode] of [["body", m.modal.body], ["wheel hop", m.modal.wheel_hop]]) {
      table.append(el("tr", { "data-mode": name }, el("td", { text: tValue("mode", name.replace(" ", "_")) }), el("td", { class: "f-undamped", text: num(mode.f_undamped_hz, 5) }),
        el("td", { text: num(mode.f_natural_hz, 5) }), el("td", { text: num(mode.f_damped_hz, 5) }), el("td", { text: num(mode.damping_ratio, 4) })));
    }
    const r = m.frequency_response;
    table.append(el("tr", {}, el("td", { text: t("simulate.peak") }), el("td", { text: t("simulate.peakValue", { mag: num(r.z_s_peak.mag, 4), f: num(r.z_s_peak.f_hz, 4) }), colspan: "4" })));
    lineChart(document.getElementById("transmissibility-chart"), {
      title: t("simulate.chart.transmissibility"),
      xLabel: t("chart.frequency"),
      yLabel: "|z/z_r| [–]",
      x: r.f_hz,
      series: [{ label: "|z_s/z_r|", y: r.z_s.mag }, { label: "|z_u/z_r|", y: r.z_u.mag }],
      height: 260,
      logX: true,
    });
  } catch (e) {
    showFieldErrors(e.problem);
  }
}

function scheduleModal() {
  clearTimeout(modalTimer);
  modalTimer = setTimeout(updateModal, 200);
}

function preset(values) {
  for (const [k, v] of Object.entries(values)) form.elements[k].value = inputNumber(v);
  scheduleModal();
}

form.addEventListener("input", (event) => {
  if (["m_s", "m_u", "k_s", "c_s", "k_t", "c_t"].includes(event.target.name)) scheduleModal();
});
document.getElementById("kind").addEventListener("change", renderKind);
document.getElementById("preset-table1").addEventListener("click", () => preset(TABLE1));
document.getElementById("preset-400").addEventListener("click", () => preset({ ...TABLE1, k_s: 400 }));
// Submitting the same form again after a failure sends the same key (see submissionKeys).
const keys = submissionKeys();
form.addEventListener("submit", async (event) => {
  event.preventDefault();
  errorBox.hidden = true;
  clearFieldErrors();
  statusText.textContent = t("simulate.running");
  try {
    const body = request();
    let run = await postJson("/api/v1/simulations?wait=30", body, keys.headers(body));
    keys.forget();
    while (run.status === "queued" || run.status === "running") {
      await new Promise((resolve) => setTimeout(resolve, 500));
      run = await api(`/api/v1/runs/${encodeURIComponent(run.id)}`);
    }
    statusText.textContent = tValue("status", run.status);
    location.href = `/run?id=${encodeURIComponent(run.id)}`;
  } catch (e) {
    statusText.textContent = "";
    showFieldErrors(e.problem);
    showError(errorBox, e);
  }
});

preset(TABLE1);
renderKind();
