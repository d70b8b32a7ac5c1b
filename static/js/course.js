// The course page of its staff: the release date of the results, the roster, the teams'
// bench tokens (created, shown once, revoked), the audit log, and the class results. A TA
// sees the roster and the results only; the course is the caller's one staff membership,
// or `?id=` among several.

import { api, clearFieldErrors, copyOnClick, el, isStaff, link, membership, num, postJson, query, session, showError, showFieldErrors } from "./common.js";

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

function tokenRow(t, revoke) {
  return el("tr", { "data-token": t.id, class: t.revoked_at ? "revoked" : undefined },
    el("td", { text: t.team || "–" }), el("td", { text: t.name }), el("td", {}, el("code", { text: `${t.prefix}…` })),
    el("td", { text: day(t.created_at) }), el("td", { text: day(t.expires_at) }), el("td", { text: t.last_used_at ? day(t.last_used_at) : "never" }),
    el("td", { text: t.revoked_at ? day(t.revoked_at) : "–" }), el("td", {}, revoke));
}

function chooser(courses, current) {
  if (courses.length < 2) return;
  const list = $("chooser").querySelector("ul");
  for (const c of courses) {
    const item = link(`/course?id=${encodeURIComponent(c.course_id)}`, `${c.code} (${c.role})`);
    if (c.course_id === current) item.setAttribute("aria-current", "page");
    list.append(el("li", {}, item));
  }
  $("chooser").hidden = false;
}

function showRelease(course) {
  $("release-at").value = toLocalInput(course.results_release_at);
  $("show-team-names").checked = course.show_team_names;
  $("release-state").textContent = course.results_release_at
    ? `${course.released ? "Released" : "To be released"} at ${course.results_release_at} (UTC)${course.show_team_names ? ", with team names" : ""}.`
    : "Not set: the results are never released.";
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
    el("td", { text: p.username }), el("td", { text: p.name }), el("td", { text: p.role }),
    el("td", { text: p.team || "–" }), el("td", { text: p.has_password ? "yes" : "not yet" }))));
  $("roster").hidden = false;
  return [...new Set(people.map((p) => p.team).filter(Boolean))].sort();
}

// A cell of the links CSV, quoted, with a leading formula character defused.
const csvCell = (text) => `"${(/^[=+\-@\t\r]/.test(text) ? `'${text}` : text).replaceAll('"', '""')}"`;

// The roster import (instructors): the file is sent as it is; the answer's links become
// full addresses of this server, shown once and offered as a CSV download.
function importForm(id) {
  $("import-form").addEventListener("submit", async (event) => {
    event.preventDefault();
    problem.hidden = true;
    const file = $("import-file").files[0];
    if (!file) return failed(new Error("choose the roster's CSV file first"));
    try {
      const imported = await api(`/api/v1/courses/${id}/roster`, { method: "POST", headers: { "content-type": "text/csv" }, body: await file.text() });
      const rows = imported.map((p) => ({ ...p, url: p.link ? `${window.location.origin}${p.link}` : "" }));
      $("links-table").querySelector("tbody").replaceChildren(...rows.map((p) => el("tr", {},
        el("td", { text: p.username }), el("td", { text: p.name }), el("td", { text: p.team || "–" }),
        el("td", {}, p.url ? el("code", { text: p.url }) : "already has a password"))));
      const csv = ["username,name,team,link", ...rows.map((p) => [p.username, p.name, p.team || "", p.url].map(csvCell).join(","))].join("\r\n");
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
  const tokens = (await api(`/api/v1/courses/${id}/tokens`)).filter((t) => t.team);
  $("bench-table").querySelector("tbody").replaceChildren(...tokens.map((t) => {
    let revoke = "";
    if (!t.revoked_at) {
      revoke = el("button", { type: "button", "aria-label": `revoke ${t.name} of ${t.team}`, text: "Revoke" });
      revoke.addEventListener("click", async () => {
        if (!window.confirm(`Revoke the bench token “${t.name}” of ${t.team}? The bench PC using it stops working.`)) return;
        await api(`/api/v1/courses/${id}/tokens/${encodeURIComponent(t.id)}`, { method: "DELETE" }).then(() => benchTokens(id), failed);
      });
    }
    return tokenRow(t, revoke);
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
    if (!name) return showFieldErrors({ pointer: "/name", detail: "say what the token is for" });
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
  if (!e.ci95) return `${mean} (n = ${e.n})`;
  return `${mean} ± ${num((e.ci95[1] - e.ci95[0]) / 2, 2)} (n = ${e.n})`;
}

const pct = (v) => (v === null || v === undefined ? "–" : `${v > 0 ? "+" : ""}${v.toFixed(1)} %`);

function flags(row, thresholds) {
  const said = [];
  if (row.flags.too_few_runs) said.push(`fewer than ${thresholds.min_runs} runs`);
  if (row.flags.far_from_model) said.push(`over ${thresholds.far_from_model_pct} % from the model`);
  if (row.flags.far_from_class) said.push("far from the class");
  return said.join("; ") || "–";
}

// The class results of GET /api/v1/courses/{id}/summary: one row per team and test, with
// the figures and the CSV tables beside them.
async function summary(id) {
  const data = await api(`/api/v1/courses/${id}/summary`);
  const table = $("class-table");
  table.querySelector("tbody").replaceChildren(...data.rows.map((row) => el("tr", { class: Object.values(row.flags).some(Boolean) ? "flagged" : undefined },
    el("th", { scope: "row", text: row.team }), el("td", { text: row.test }), el("td", { text: String(row.runs) }),
    el("td", { text: estimate(row.frequency_hz, 4) }), el("td", { text: row.model_frequency_hz === null ? "–" : num(row.model_frequency_hz, 4) }),
    el("td", { text: pct(row.frequency_difference_pct) }), el("td", { text: estimate(row.damping_ratio, 3) }),
    el("td", { text: flags(row, data.thresholds) }))));
  $("class-empty").hidden = data.rows.length > 0;
  const base = `/api/v1/courses/${encodeURIComponent(id)}`;
  $("class-downloads").replaceChildren(link(`${base}/summary?format=csv`, "summary (CSV)"), " · ", link(`${base}/export.csv`, "every run (CSV)"));
  const figures = [["frequency", "Measured against model natural frequency per team, with 95 % intervals"], ["damping", "Damping ratio per team"], ["overlay", "Each team's mean release-aligned track"]];
  // The frequency figure needs a model: a row whose runs state the parameters.
  const drawn = figures.filter(([name]) => data.rows.length && (name !== "frequency" || data.rows.some((r) => r.model_frequency_hz !== null)));
  $("class-plots").replaceChildren(...drawn.map(([name, alt]) => el("img", { src: `${base}/plots/${name}.svg`, alt, loading: "lazy" })));
  $("class-summary").hidden = false;
}

async function main() {
  const who = await session();
  if (who.mode === "personal") return say("This server has no accounts, so no courses.");
  if (!who.signed_in) return; // common.js sends the visitor to sign in
  const staffCourses = who.courses.filter((c) => c.role !== "student");
  const id = query().get("id") || (staffCourses.length === 1 ? staffCourses[0].course_id : null);
  chooser(staffCourses, id);
  if (!id) return say(staffCourses.length ? "Choose a course." : "You teach no course on this server.");
  const role = membership(who, id)?.role;
  const instructor = who.site_admin || role === "instructor";
  if (!isStaff(who) || !(instructor || role === "ta")) return say("This page is for the course's instructors and TAs.");
  const course = await api(`/api/v1/courses/${encodeURIComponent(id)}`);
  const cid = encodeURIComponent(course.id);
  document.title = `${course.code} · quartercar`;
  $("title").textContent = `${course.code}: ${course.title}`;
  $("subtitle").textContent = [course.term, course.term_ends_at && `term ends ${day(course.term_ends_at)}`, role || "site administrator"].filter(Boolean).join(" · ");
  const teams = await roster(cid);
  await summary(cid).catch(failed);
  if (!instructor) return;
  importForm(cid);
  releaseForm(cid, course);
  await benchForm(cid, teams);
  await audit(cid);
}

main().catch(failed);
