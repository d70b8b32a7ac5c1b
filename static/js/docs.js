// The API reference: the OpenAPI document rendered in the order of a lab session, with a
// curl example per operation and the parts of the multipart uploads. Every text from the
// document goes in as text; `inline code` in it becomes <code>. The page's own words (the
// sections, the headings, the labels) are translated; the reference text of the document
// stays English and is marked so (lang="en").

import { api, el, richText, t } from "./common.js";

const METHODS = ["get", "post", "put", "patch", "delete"];

// The sections, in the order a lab uses them, and the operations (by operationId) of each.
// An operation of the document in none of them is listed at the end, under "Other routes".
// Each section: its anchor, whether it has an introduction, and its operations; its title
// and introduction are the messages docs.section.ANCHOR(.intro).
const SECTIONS = [
  ["simulate", true, ["compute_modal", "create_simulation"]],
  ["upload-experiments", true, ["preview_experiment", "create_experiment"]],
  ["runs-and-samples", true, ["list_runs", "get_run", "get_samples", "get_original", "delete_run"]],
  ["analysis-and-spectra", true, ["get_spectrum"]],
  ["compare-and-plot", true, ["get_compare", "post_compare", "compare_plot_svg", "compare_plot_png", "run_plot_svg", "run_plot_png"]],
  ["fits", true, ["create_fit", "list_fits", "get_fit"]],
  ["sweeps", true, ["create_sweep", "list_sweeps", "get_sweep"]],
  ["design-and-scaling", true, ["create_design", "scale"]],
  ["jobs", true, ["get_job", "cancel_job"]],
  ["health", false, ["health"]],
];

const BENCH = '"params": {"m_s": 1.6, "m_u": 0.6, "k_s": 200, "c_s": 8, "k_t": 10000}';
const RELEASE = '"excitation": {"kind": "release", "from_height_m": 0.55, "rest_height_m": 0.37}';

// curl examples by operationId; ORIGIN stands for this server's address.
const EXAMPLES = {
  compute_modal: `curl -s -X POST ORIGIN/api/v1/modal -H 'content-type: application/json' \\
  -d '{${BENCH}, "f_max_hz": 40}'`,
  create_simulation: `curl -s -X POST 'ORIGIN/api/v1/simulations?wait=10' -H 'content-type: application/json' \\
  -d '{"name": "release k_s=200", ${BENCH},
       ${RELEASE},
       "duration_s": 10, "sample_rate_hz": 60, "tags": {"group": "3"}}'`,
  preview_experiment: "curl -s -F file=@track.txt -F units=cm ORIGIN/api/v1/experiments/preview",
  create_experiment: `curl -s -F file=@track.txt \\
  -F 'metadata={"name": "run 1", "test": "free", "tags": {"group": "3"}}' ORIGIN/api/v1/experiments
curl -s -H 'content-type: text/plain' --data-binary @track.txt \\
  'ORIGIN/api/v1/experiments?name=run+1&tag=group:3&units=cm'`,
  list_runs: `curl -s 'ORIGIN/api/v1/runs?kind=simulation&tag=group:3&param=k_s:100:300&limit=20'
curl -sOJ 'ORIGIN/api/v1/runs?tag=group:3&format=csv'`,
  get_run: "curl -s ORIGIN/api/v1/runs/RUN_ID",
  get_samples: `curl -s 'ORIGIN/api/v1/runs/RUN_ID/samples?channels=t,z_s'
curl -sOJ 'ORIGIN/api/v1/runs/RUN_ID/samples?channels=t,z_s&format=csv'`,
  get_original: "curl -sOJ ORIGIN/api/v1/runs/RUN_ID/original",
  delete_run: "curl -s -X DELETE ORIGIN/api/v1/runs/RUN_ID",
  get_spectrum: "curl -s 'ORIGIN/api/v1/runs/RUN_ID/spectrum?channel=z_s&points=1024'",
  get_compare: "curl -s 'ORIGIN/api/v1/compare?runs=RUN_ID_1,RUN_ID_2&channel=z_s&align=auto'",
  post_compare: `curl -s -X POST ORIGIN/api/v1/compare -H 'content-type: application/json' \\
  -d '{"runs": ["RUN_ID_1", "RUN_ID_2"], "channel": "z_s", "reference": "RUN_ID_1"}'`,
  compare_plot_svg: "curl -so compare.svg 'ORIGIN/api/v1/compare/plot.svg?runs=RUN_ID_1,RUN_ID_2&residuals=true'",
  compare_plot_png: "curl -so spectra.png 'ORIGIN/api/v1/compare/plot.png?runs=RUN_ID_1,RUN_ID_2&domain=frequency'",
  run_plot_svg: "curl -so run.svg 'ORIGIN/api/v1/runs/RUN_ID/plot.svg?channel=z_u'",
  run_plot_png: "curl -so run.png 'ORIGIN/api/v1/runs/RUN_ID/plot.png?domain=frequency&width=1200'",
  create_fit: `curl -s -X POST 'ORIGIN/api/v1/fits?wait=30' -H 'content-type: application/json' \\
  -d '{"experiment": "RUN_ID", "model": {"m_s": 2.5, "m_u": 0.6, "k_s": 250, "c_s": 10, "k_t": 1660},
       "lift": "body", "free": ["k_s", "c_s", "offset", "t0"]}'`,
  list_fits: "curl -s 'ORIGIN/api/v1/fits?status=succeeded&limit=20'",
  get_fit: "curl -s ORIGIN/api/v1/fits/FIT_ID",
  create_sweep: `curl -s -X POST 'ORIGIN/api/v1/sweeps?wait=30' -H 'content-type: application/json' \\
  -d '{"base": {${BENCH}, ${RELEASE}, "duration_s": 10, "sample_rate_hz": 60},
       "vary": {"k_s": {"from": 100, "to": 400, "steps": 7}, "c_s": [4, 8, 16]}}'`,
  list_sweeps: "curl -s 'ORIGIN/api/v1/sweeps?limit=20'",
  get_sweep: "curl -s 'ORIGIN/api/v1/sweeps/SWEEP_ID?format=csv'",
  create_design: `curl -s -X POST ORIGIN/api/v1/design -H 'content-type: application/json' \\
  -d '{"m_s": 1.6, "m_u": 0.6, "k_t": 10000, "target_f_hz": 1.5, "target_zeta": 0.3}'`,
  scale: `curl -s -X POST ORIGIN/api/v1/scale -H 'content-type: application/json' \\
  -d '{${BENCH}, "scale": {"length_scale": 10, "time_scaling": "froude"}, "direction": "to_full"}'`,
  get_job: "curl -s ORIGIN/api/v1/jobs/JOB_ID",
  cancel_job: "curl -s -X DELETE ORIGIN/api/v1/jobs/JOB_ID",
  health: "curl -s ORIGIN/healthz",
};

// The parts of a multipart upload that its schema (the metadata alone) does not name.
const UPLOAD_PARTS = [
  ["file", true, "The Tracker export, as exported: a text file (Export > Data or a copy of the data table; any delimiter, decimal comma, UTF-8, UTF-16 or Windows-1252)."],
  ["metadata", false, "A JSON object with the fields below. The same fields may instead come as parts of their own, flat: `name`, `notes`, `test`, `rpm`, … , `tag=KEY:VALUE` (repeatable), `sprung`, `unsprung`, `m_s` … `k_t`; a part of its own wins over the JSON."],
];
const MULTIPART_PARTS = { create_experiment: UPLOAD_PARTS, preview_experiment: UPLOAD_PARTS };

// OpenAPI texts are wrapped source comments: a single line break is a space, a blank line
// a new paragraph. `lang` is the language of the text (the document's is English).
function paragraphs(text, lang = "en") {
  return String(text ?? "").split(/\n\s*\n/).filter((p) => p.trim()).map((p) => el("p", { lang }, richText(p.replace(/\s*\n\s*/g, " "))));
}

// Reference text of the document, in English, inside the page's own language.
const english = (text) => el("span", { lang: "en" }, richText(text));

function refName(ref) {
  return ref.split("/").pop();
}

function schemaText(schema, components, depth = 0) {
  if (!schema) return "";
  if (schema.$ref) {
    const name = refName(schema.$ref);
    return depth > 1 ? name : `${name} ${schemaText(components[name], components, depth + 1)}`;
  }
  if (schema.type === "array") return `[${schemaText(schema.items, components, depth)}]`;
  if (schema.oneOf) return schema.oneOf.map((s) => schemaText(s, components, depth)).join(" | ");
  if (schema.allOf) return schema.allOf.map((s) => schemaText(s, components, depth + 1)).join(" & ");
  if (schema.properties) {
    const required = new Set(schema.required || []);
    const fields = Object.entries(schema.properties).map(
      ([k, v]) => `${k}${required.has(k) ? "" : "?"}: ${schemaText(v, components, depth + 1)}`,
    );
    return `{ ${fields.join(", ")} }`;
  }
  const t = Array.isArray(schema.type) ? schema.type.join("|") : schema.type || "any";
  return schema.enum ? schema.enum.map((e) => JSON.stringify(e)).join(" | ") : t;
}

// A field's schema in short (`number`, `"free" | "forced"`, `LengthUnit`) and its description.
function fieldSummary(schema, components) {
  const own = (schema.oneOf || []).find((s) => s.type !== "null") || schema;
  const target = own.$ref ? components[refName(own.$ref)] : own;
  const type = Array.isArray(own.type) ? own.type.filter((t) => t !== "null").join("|") : own.type;
  const shape = target?.enum ? target.enum.map((e) => JSON.stringify(e)).join(" | ") : own.$ref ? refName(own.$ref) : type || "any";
  return [shape, own.description || schema.description || target?.description || ""];
}

function table(headers, rows) {
  return el("table", {}, el("tr", {}, ...headers.map((h) => el("th", { scope: "col", text: h }))), ...rows.map((cells) => el("tr", {}, ...cells.map((c) => el("td", {}, c)))));
}

function requestBody(op, components) {
  const content = op.requestBody?.content || {};
  const nodes = [];
  if (content["application/json"]) {
    nodes.push(el("p", {}, `${t("docs.bodyJson")} `, el("code", { text: schemaText(content["application/json"].schema, components) })));
  }
  const multipart = content["multipart/form-data"];
  if (multipart) {
    nodes.push(el("h4", { text: t("docs.bodyMultipart") }), ...paragraphs(op.requestBody.description));
    const parts = MULTIPART_PARTS[op.operationId];
    if (parts) nodes.push(table([t("docs.col.part"), t("docs.col.required"), t("docs.col.content")], parts.map(([name, need, text]) => [el("code", { text: name }), need ? t("common.yes") : t("common.no"), english(text)])));
    const schema = multipart.schema?.$ref ? components[refName(multipart.schema.$ref)] : multipart.schema;
    if (schema?.properties) {
      nodes.push(el("p", {}, `${t("docs.fieldsOf")} `, el("code", { text: parts ? "metadata" : refName(multipart.schema.$ref || "body") })));
      const rows = Object.entries(schema.properties).map(([name, field]) => {
        const [shape, text] = fieldSummary(field, components);
        return [el("code", { text: name }), el("code", { text: shape }), english(text.replace(/\s*\n\s*/g, " "))];
      });
      nodes.push(table([t("docs.col.field"), t("docs.col.type"), t("docs.col.description")], rows));
    }
  }
  return nodes;
}

function operation(path, method, op, components) {
  const id = `${method}-${path}`.replace(/[^a-z0-9]+/gi, "-");
  const article = el("article", { id, class: "route", "data-operation": op.operationId });
  article.append(el("h3", {}, el("span", { class: `method ${method}`, text: method.toUpperCase() }), " ", path));
  article.append(...paragraphs(op.summary), ...paragraphs(op.description));
  const params = op.parameters || [];
  if (params.length) {
    article.append(table([t("docs.col.parameter"), t("docs.col.in"), t("docs.col.description")], params.map((p) => [el("code", { text: p.name }), p.required ? t("docs.inRequired", { in: p.in }) : p.in, english(p.description || "")])));
  }
  article.append(...requestBody(op, components));
  const responses = el("ul", { class: "responses" });
  for (const [status, r] of Object.entries(op.responses || {})) {
    const json = r.content?.["application/json"];
    responses.append(el("li", {}, el("strong", { text: status }), " ", english(r.description || ""), " ", json ? el("code", { text: schemaText(json.schema, components) }) : ""));
  }
  article.append(responses);
  const example = EXAMPLES[op.operationId];
  if (example) article.append(el("h4", { text: t("docs.example") }), el("pre", { class: "example" }, el("code", { text: example.replaceAll("ORIGIN", location.origin) })));
  return { id, article };
}

async function main() {
  const doc = await api("/api/v1/openapi.json");
  const components = doc.components?.schemas || {};
  const summary = document.getElementById("summary");
  summary.replaceChildren(richText(doc.info.description || ""));
  summary.lang = "en";
  const operations = new Map();
  for (const [path, item] of Object.entries(doc.paths)) {
    for (const method of METHODS) if (item[method]) operations.set(item[method].operationId, [path, method, item[method]]);
  }
  const listed = new Set(SECTIONS.flatMap(([, , ids]) => ids));
  const sections = SECTIONS.concat([["other-routes", false, Array.from(operations.keys()).filter((id) => !listed.has(id))]]);
  const toc = document.getElementById("toc");
  const routes = document.getElementById("routes");
  for (const [sectionId, intro, ids] of sections) {
    const ops = ids.filter((id) => operations.has(id)).map((id) => operation(...operations.get(id), components));
    if (!ops.length) continue;
    const title = t(`docs.section.${sectionId}`);
    const introduction = intro ? paragraphs(t(`docs.section.${sectionId}.intro`), document.documentElement.lang) : [];
    routes.append(el("section", { id: sectionId, class: "api-section" }, el("h2", { text: title }), ...introduction, ...ops.map((o) => o.article)));
    toc.append(el("div", { class: "toc-section" }, el("a", { href: `#${sectionId}`, class: "toc-title", text: title }), " ",
      ...ops.map((o) => el("a", { href: `#${o.id}`, class: "toc-item", text: o.article.querySelector("h3").textContent }))));
  }
  const target = location.pathname === "/docs/problems" && !location.hash ? "problems" : location.hash.slice(1);
  if (target) document.getElementById(decodeURIComponent(target))?.scrollIntoView();
}

main().catch((e) => {
  document.getElementById("summary").textContent = t("docs.failed", { message: e.message });
});
