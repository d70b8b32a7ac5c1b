// The course page of its staff: the release date of the results, the roster, the teams'
// bench tokens (created, shown once, revoked), the audit log, and the class results. A TA
// sees the roster and the results only; the course is the caller's one staff membership,
// or `?id=` among several.

import { api, clearFieldErrors, copyOnClick, CSV_DELIMITER, csvUrl, el, fixed, isStaff, link, membership, num, postJson, query, session, showError, showFieldErrors, t, tValue } from "./common.js";

const $ = (id) => document.getElementById(id);
const problem = $("problem");
const day = (instant) => (instant ? instant.replace("T", " ").slice(0, 16) : "–");
const failed = (e) => showError(problem, e);

function say(...parts) {
  $("note").replaceChildren(...parts);
  $("note").hidden = false;
}

// An RFC 3339 instant as the value of a datetime-local input (local time), and back.
function toLocalInput(instant) {
  if (!instant) return "";
  const d = new Date(instant);
  return new Date(d.getTime() - d.getTimezoneOffset() * 60000).toISOString().slice(0, 16);
}
function fromLocalInput(value) {
  return value ? new Date(value).toISOString().replace(/\.\d{3}Z$/, "Z") : null;
}

function tokenRow(token, revoke) {
  return el("tr", { "data-token": token.id, class: token.revoked_at ? "revoked" : undefined },
    el("td", { text: token.team || "–" }), el("td", { text: token.name }), el("td", {}, el("code", { text: `${token.prefix}…` })),
    el("td", { text: day(token.created_at) }), el("td", { text: day(token.expires_at) }), el("td", { text: token.last_used_at ? day(token.last_used_at) : t("common.never") }),
    el("td", { text: token.revoked_at ? day(token.revoked_at) : "–" }), el("td", {}, revoke));
}

function chooser(courses, current) {
  if (courses.length < 2) return;
  const list = $("chooser").querySelector("ul");
  for (const c of courses) {
    const item = link(`/course?id=${encodeURIComponent(c.course_id)}`, t("course.choice", { code: c.code, role: tValue("role", c.role) }));
    if (c.course_id === current) item.setAttribute("aria-current", "page");
    list.append(el("li", {}, item));
  }
  $("chooser").hidden = false;
}

function showRelease(course) {
  $("release-at").value = toLocalInput(course.results_release_at);
  $("show-team-names").checked = course.show_team_names;
  const state = course.released ? "released" : "toBeReleased";
  $("release-state").textContent = course.results_release_at
    ? t(`course.state.${state}${course.show_team_names ? "WithNames" : ""}`, { at: course.results_release_at })
    : t("course.state.never");
}

function releaseForm(id, course) {
  showRelease(course);
  const save = async (at) => {
    clearFieldErrors();
    problem.hidden = true;
    try {
      const body = { results_release_at: at, show_team_names: $("show-team-names").checked };
      showRelease(await api(`/api/v1/courses/${id}/release`, { method: "PUT", headers: { "content-type": "application/json" }, body: JSON.stringify(body) }));
    } catch (e) {
      showFieldErrors(e.problem);
      failed(e);
    }
  };
  $("release-form").addEventListener("submit", (event) => {
    event.preventDefault();
    save(fromLocalInput($("release-at").value));
  });
  $("release-never").addEventListener("click", () => save(null));
  $("release").hidden = false;
}

async function roster(id) {
  const people = await api(`/api/v1/courses/${id}/roster`);
  $("roster-table").querySelector("tbody").replaceChildren(...people.map((p) => el("tr", { "data-person": p.person_id },
    el("td", { text: p.username }), el("td", { text: p.name }), el("td", { text: tValue("role", p.role) }),
    el("td", { text: p.team || "–" }), el("td", { text: p.has_password ? t("common.yes") : t("common.notYet") }))));
  $("roster").hidden = false;
  return [...new Set(people.map((p) => p.team).filter(Boolean))].sort();
}

// A cell of the links CSV, quoted, with a leading formula character defused.
const csvCell = (text) => `"${(/^[=+\-@\t\r]/.test(text) ? `'${text}` : text).replaceAll('"', '""')}"`;

// The roster import (instructors): the file is sent as it is; the answer's links become
// full addresses of this server, shown once and offered as a CSV download (with
// semicolons between cells in pt-BR, as the API's `decimal=comma`).
function importForm(id) {
  $("import-form").addEventListener("submit", async (event) => {
    event.preventDefault();
    problem.hidden = true;
    const file = $("import-file").files[0];
    if (!file) return failed(new Error(t("course.chooseFile")));
    try {
      const imported = await api(`/api/v1/courses/${id}/roster`, { method: "POST", headers: { "content-type": "text/csv" }, body: await file.text() });
      const rows = imported.map((p) => ({ ...p, url: p.link ? `${window.location.origin}${p.link}` : "" }));
      $("links-table").querySelector("tbody").replaceChildren(...rows.map((p) => el("tr", {},
        el("td", { text: p.username }), el("td", { text: p.name }), el("td", { text: p.team || "–" }),
        el("td", {}, p.url ? el("code", { text: p.url }) : t("course.hasPassword")))));
      const header = ["username", "name", "team", "link"].join(CSV_DELIMITER);
      const csv = [header, ...rows.map((p) => [p.username, p.name, p.team || "", p.url].map(csvCell).join(CSV_DELIMITER))].join("\r\n");
      $("links-download").href = URL.createObjectURL(new Blob([csv], { type: "text/csv" }));
      $("imported").hidden = false;
      $("import-file").value = "";
      await roster(id);
    } catch (e) {
      failed(e);
    }
  });
  $("import-form").hidden = false;
}

async function benchTokens(id) {
  const tokens = (await api(`/api/v1/courses/${id}/tokens`)).filter((token) => token.team);
  $("bench-table").querySelector("tbody").replaceChildren(...tokens.map((token) => {
    let revoke = "";
    if (!token.revoked_at) {
      revoke = el("button", { type: "button", "aria-label": t("course.revokeLabel", { name: token.name, team: token.team }), text: t("token.revoke") });
      revoke.addEventListener("click", async () => {
        if (!window.confirm(t("course.confirmRevoke", { name: token.name, team: token.team }))) return;
        await api(`/api/v1/courses/${id}/tokens/${encodeURIComponent(token.id)}`, { method: "DELETE" }).then(() => benchTokens(id), failed);
      });
    }
    return tokenRow(token, revoke);
  }));
  $("bench-table").hidden = tokens.length === 0;
  $("no-bench").hidden = tokens.length > 0;
}

function benchForm(id, teams) {
  $("bench-team").replaceChildren(...teams.map((team) => el("option", { value: team, text: team })));
  $("bench-form").addEventListener("submit", async (event) => {
    event.preventDefault();
    clearFieldErrors();
    problem.hidden = true;
    const name = $("bench-name").value.trim();
    if (!name) return showFieldErrors({ pointer: "/name", detail: t("course.needName") });
    try {
      const created = await postJson(`/api/v1/courses/${id}/bench-tokens`, { team: $("bench-team").value, name });
      $("new-token-value").textContent = created.token;
      $("copied").textContent = "";
      $("new-token").hidden = false;
      $("bench-name").value = "";
      $("copy-token").focus();
      await benchTokens(id);
    } catch (e) {
      showFieldErrors(e.problem);
      failed(e);
    }
  });
  copyOnClick($("copy-token"), $("new-token-value"), $("copied"));
  $("bench").hidden = false;
  return benchTokens(id);
}

async function audit(id, before) {
  const q = new URLSearchParams({ limit: "50" });
  if (before) q.set("before", before);
  const page = await api(`/api/v1/courses/${id}/audit?${q}`);
  const body = $("audit-table").querySelector("tbody");
  if (!before) body.replaceChildren();
  body.append(...page.entries.map((a) => el("tr", {}, el("td", { text: a.at.replace("T", " ").slice(0, 19) }),
    el("td", { text: a.actor }), el("td", { text: a.action }), el("td", { text: a.target || "" }), el("td", { text: a.detail || "" }))));
  const more = $("audit-more");
  more.hidden = !page.next_before;
  more.onclick = () => audit(id, page.next_before).catch(failed);
  $("audit").hidden = false;
}

// An estimate as "mean ± half-width of its 95 % interval (n)", or the mean alone.
function estimate(e, digits) {
  if (!e) return "–";
  const mean = num(e.mean, digits);
  if (!e.ci95) return t("course.estimate", { mean, n: e.n });
  return t("course.estimateCi", { mean, half: num((e.ci95[1] - e.ci95[0]) / 2, 2), n: e.n });
}

const pct = (v) => (v === null || v === undefined ? "–" : `${v > 0 ? "+" : ""}${fixed(v, 1)} %`);

function flags(row, thresholds) {
  const said = [];
  if (row.flags.too_few_runs) said.push(t("course.flag.fewRuns", { count: thresholds.min_runs }));
  if (row.flags.far_from_model) said.push(t("course.flag.farFromModel", { pct: num(thresholds.far_from_model_pct) }));
  if (row.flags.far_from_class) said.push(t("course.flag.farFromClass"));
  return said.join("; ") || "–";
}

// The class results of GET /api/v1/courses/{id}/summary: one row per team and test, with
// the figures and the CSV tables beside them.
async function summary(id) {
  const data = await api(`/api/v1/courses/${id}/summary`);
  const table = $("class-table");
  table.querySelector("tbody").replaceChildren(...data.rows.map((row) => el("tr", { class: Object.values(row.flags).some(Boolean) ? "flagged" : undefined },
    el("th", { scope: "row", text: row.team }), el("td", { text: tValue("test", row.test) }), el("td", { text: String(row.runs) }),
    el("td", { text: estimate(row.frequency_hz, 4) }), el("td", { text: row.model_frequency_hz === null ? "–" : num(row.model_frequency_hz, 4) }),
    el("td", { text: pct(row.frequency_difference_pct) }), el("td", { text: estimate(row.damping_ratio, 3) }),
    el("td", { text: flags(row, data.thresholds) }))));
  $("class-empty").hidden = data.rows.length > 0;
  const base = `/api/v1/courses/${encodeURIComponent(id)}`;
  $("class-downloads").replaceChildren(link(csvUrl(`${base}/summary?format=csv`), t("course.download.summary")), " · ", link(csvUrl(`${base}/export.csv`), t("course.download.export")));
  const figures = [["frequency", t("course.figure.frequency")], ["damping", t("course.figure.damping")], ["overlay", t("course.figure.overlay")]];
  // The frequency figure needs a model: a row whose runs state the parameters.
  const drawn = figures.filter(([name]) => data.rows.length && (name !== "frequency" || data.rows.some((r) => r.model_frequency_hz !== null)));
  $("class-plots").replaceChildren(...drawn.map(([name, alt]) => el("img", { src: `${base}/plots/${name}.svg`, alt, loading: "lazy" })));
  $("class-summary").hidden = false;
}

async function main() {
  const who = await session();
  if (who.mode === "personal") return say(t("course.personal"));
  if (!who.signed_in) return; // common.js sends the visitor to sign in
  const staffCourses = who.courses.filter((c) => c.role !== "student");
  const id = query().get("id") || (staffCourses.length === 1 ? staffCourses[0].course_id : null);
  chooser(staffCourses, id);
  if (!id) return say(staffCourses.length ? t("course.choose") : t("course.none"));
  const role = membership(who, id)?.role;
  const instructor = who.site_admin || role === "instructor";
  if (!isStaff(who) || !(instructor || role === "ta")) return say(t("course.staffOnly"));
  const course = await api(`/api/v1/courses/${encodeURIComponent(id)}`);
  const cid = encodeURIComponent(course.id);
  document.title = `${course.code} · quartercar`;
  $("title").textContent = `${course.code}: ${course.title}`;
  $("subtitle").textContent = [course.term, course.term_ends_at && t("course.termEnds", { day: day(course.term_ends_at) }), role ? tValue("role", role) : t("account.siteAdmin")].filter(Boolean).join(" · ");
  const teams = await roster(cid);
  await summary(cid).catch(failed);
  if (!instructor) return;
  importForm(cid);
  releaseForm(cid, course);
  await benchForm(cid, teams);
  await audit(cid);
}

main().catch(failed);
