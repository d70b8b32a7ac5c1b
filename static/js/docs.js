// Renders the OpenAPI document as a plain reference page (no network beyond this server).

import { api, el } from "./common.js";

const METHODS = ["get", "post", "put", "patch", "delete"];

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

async function main() {
  const doc = await api("/api/v1/openapi.json");
  const components = (doc.components && doc.components.schemas) || {};
  document.getElementById("summary").textContent = doc.info.description || "";
  const toc = document.getElementById("toc");
  const routes = document.getElementById("routes");
  for (const [path, item] of Object.entries(doc.paths)) {
    for (const method of METHODS) {
      const op = item[method];
      if (!op) continue;
      const id = `${method}-${path}`.replace(/[^a-z0-9]+/gi, "-");
      toc.append(el("a", { href: `#${id}`, class: "toc-item" }, `${method.toUpperCase()} ${path}`));
      const section = el("article", { id, class: "route" });
      section.append(el("h2", {}, el("span", { class: `method ${method}` }, method.toUpperCase()), " ", path));
      if (op.description || op.summary) section.append(el("p", {}, op.description || op.summary));
      const params = op.parameters || [];
      if (params.length) {
        const table = el("table", {}, el("tr", {}, el("th", {}, "parameter"), el("th", {}, "in"), el("th", {}, "description")));
        for (const p of params) {
          table.append(el("tr", {}, el("td", {}, el("code", {}, p.name)), el("td", {}, p.in), el("td", {}, p.description || "")));
        }
        section.append(table);
      }
      const body = op.requestBody && op.requestBody.content && op.requestBody.content["application/json"];
      if (body) section.append(el("p", {}, "Body: ", el("code", {}, schemaText(body.schema, components))));
      const list = el("ul");
      for (const [status, r] of Object.entries(op.responses || {})) {
        const json = r.content && r.content["application/json"];
        list.append(el("li", {}, el("strong", {}, status), ` ${r.description || ""} `, json ? el("code", {}, schemaText(json.schema, components)) : ""));
      }
      section.append(list);
      routes.append(section);
    }
  }
  if (location.hash) document.getElementById(location.hash.slice(1))?.scrollIntoView();
}

main().catch((e) => {
  document.getElementById("summary").textContent = `Could not load the API description: ${e}`;
});
