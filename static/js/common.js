// Shared helpers of the pages: requests, the caller and the navigation bar, problem display,
// field errors, tags, formatting, tables. User text is only ever set through textContent,
// never parsed as HTML.

/// The address to come back to after signing in: the current path and query.
export function here() {
  return `${location.pathname}${location.search}`;
}

/// `next` if it is a path of this site (`/…`, not `//…` or `/\…`), else `/`.
export function safeNext(next) {
  if (typeof next !== "string" || !next.startsWith("/") || next.startsWith("//") || next.startsWith("/\\")) return "/";
  if (/[\u0000-\u001f\\]/.test(next)) return "/";
  try {
    return new URL(next, location.origin).origin === location.origin ? next : "/";
  } catch {
    return "/";
  }
}

/// A request to the API: the parsed answer, or an error carrying the problem document,
/// the status and any Retry-After. A caller without a usable credential in class mode
/// (`401 unauthenticated`) is sent to the sign-in page, which brings them back here; the
/// promise then never settles, so the page shows no error while it goes.
export async function api(path, options = {}) {
  const response = await fetch(path, options);
  const type = response.headers.get("content-type") || "";
  const body = type.includes("json") ? await response.json() : await response.text();
  if (!response.ok) {
    if (response.status === 401 && body?.code === "unauthenticated" && location.pathname !== "/login") {
      location.assign(`/login?next=${encodeURIComponent(here())}`);
      return new Promise(() => {});
    }
    const error = new Error((body && body.detail) || `HTTP ${response.status}`);
    error.problem = typeof body === "object" ? body : null;
    error.status = response.status;
    error.retryAfter = Number(response.headers.get("retry-after")) || null;
    throw error;
  }
  return body;
}

let caller = null;

/// The caller, as `GET /api/v1/session` answers (asked once per page load): in personal
/// mode `{mode: "personal", signed_in: true, site_admin: true, courses: []}`.
export function session() {
  caller ??= fetch("/api/v1/session", { headers: { accept: "application/json" } })
    .then((r) => (r.ok ? r.json() : Promise.reject(new Error(`HTTP ${r.status}`))));
  return caller;
}

/// The caller's membership of a course, if any.
export function membership(who, courseId) {
  return (who.courses || []).find((c) => c.course_id === courseId) || null;
}

/// Whether the caller is staff (TA or instructor) of some course, or a site admin.
export function isStaff(who) {
  return who.mode === "class" && (who.site_admin || (who.courses || []).some((c) => c.role !== "student"));
}

/// Whether the caller may delete `run`: always in personal mode, for site admins and the
/// course's staff; a student only their own team's runs before the course's release.
export function mayDelete(who, run) {
  if (who.mode === "personal" || who.site_admin) return true;
  const owner = run.owner;
  const member = owner && membership(who, owner.course_id);
  if (!member) return false;
  if (member.role !== "student") return true;
  return !member.released && Boolean(owner.team_id) && owner.team_id === member.team_id;
}

/// The run's course, team and author as one line (empty when it has no owner).
export function ownerText(run) {
  const o = run.owner;
  if (!o) return "";
  return [o.course || o.course_id, o.team, o.author].filter(Boolean).join(" · ");
}

/// The pages that work signed out in class mode: signing in, setting a password through
/// a link, the API reference.
export function isOpenPage() {
  const path = location.pathname;
  return ["/login", "/account/password", "/docs", "/docs/problems"].includes(path) || (path === "/account" && query().has("link"));
}

// The class-mode links of the navigation bar: "Account" (or "Sign in") for everyone,
// "Course" for staff; none in personal mode. A signed-out visitor of any other page is
// sent to sign in first.
function showNav(who) {
  if (who.mode !== "class") return;
  if (!who.signed_in && !isOpenPage()) {
    location.assign(`/login?next=${encodeURIComponent(here())}`);
    return;
  }
  const account = document.querySelector('nav a[data-nav="account"]');
  if (account) {
    if (!who.signed_in) {
      account.textContent = "Sign in";
      account.href = location.pathname === "/login" ? location.href : `/login?next=${encodeURIComponent(here())}`;
    }
    account.hidden = false;
  }
  const course = document.querySelector('nav a[data-nav="course"]');
  if (course && who.signed_in && isStaff(who)) course.hidden = false;
}

session().then(showNav, () => {});

export function postJson(path, value) {
  return api(path, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(value),
  });
}

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "text") node.textContent = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else node.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c !== null && c !== undefined) node.append(c instanceof Node ? c : String(c));
  return node;
}

/// A number with `digits` significant digits, or an en dash when absent.
export function num(value, digits = 4) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  if (value === 0) return "0";
  const magnitude = Math.abs(value);
  if (magnitude >= 1e5 || magnitude < 1e-3) return value.toExponential(digits - 1);
  return Number(value.toPrecision(digits)).toString();
}

/// Text with `inline code` between backticks, as text nodes and <code> elements: the text
/// is never parsed as HTML. An unpaired backtick stays as it is.
export function richText(text) {
  const parts = String(text ?? "").split("`");
  if (parts.length % 2 === 0) parts.splice(-2, 2, `${parts.at(-2)}\`${parts.at(-1)}`);
  const fragment = document.createDocumentFragment();
  parts.forEach((part, i) => {
    if (part) fragment.append(i % 2 ? el("code", { text: part }) : part);
  });
  return fragment;
}

/// Shows an error in its box (role="alert", tabindex="-1"), scrolled into view and focused
/// so that it is seen where the user acted: a problem document's title and detail, the
/// field or parameter at fault, and a link to the description of its code.
export function showError(box, error) {
  const problem = error.problem || {};
  box.replaceChildren(el("strong", { text: `${problem.title || "Error"}: ` }), richText(error.message));
  for (const name of [problem.pointer, problem.parameter]) if (name) box.append(" ", el("code", { text: name }));
  if (problem.code && problem.type) box.append(" (", link(problem.type, `about ${problem.code}`), ")");
  box.hidden = false;
  box.scrollIntoView({ block: "nearest" });
  box.focus({ preventScroll: true });
}

/// `key:value` pairs separated by commas as the API's `tags` object. A pair without a key
/// throws an error carrying a problem document for the field `/tags`, like the server's.
export function parseTags(text) {
  const tags = {};
  for (const pair of String(text ?? "").split(",").map((p) => p.trim()).filter(Boolean)) {
    const colon = pair.indexOf(":");
    if (colon < 1) {
      const detail = `\`${pair}\` is not key:value (e.g. group:3)`;
      throw Object.assign(new Error(detail), { problem: { title: "Invalid tags", detail, pointer: "/tags" } });
    }
    tags[pair.slice(0, colon).trim()] = pair.slice(colon + 1).trim();
  }
  return tags;
}

/// The `.field-error` of a JSON pointer: the one for the pointer itself or for its nearest
/// parent (`/tags` for `/tags/group`).
function fieldErrorFor(pointer) {
  let candidates = Array.from(document.querySelectorAll(".field-error[data-for]"));
  candidates = candidates.filter((node) => pointer === node.dataset.for || pointer.startsWith(`${node.dataset.for}/`));
  return candidates.sort((a, b) => b.dataset.for.length - a.dataset.for.length)[0];
}

/// Writes a problem's messages next to the fields it names: every entry of `errors`, else
/// its `pointer`; a query `parameter` NAME is the field `/NAME`.
export function showFieldErrors(problem) {
  const named = (problem?.errors ?? []).map((e) => [e.pointer, e.detail]);
  if (!named.length && problem?.pointer) named.push([problem.pointer, problem.detail]);
  if (problem?.parameter) named.push([`/${problem.parameter}`, problem.detail]);
  for (const [pointer, detail] of named) {
    const node = fieldErrorFor(pointer);
    if (node) node.append(node.textContent ? "; " : "", richText(detail));
  }
}

export function clearFieldErrors() {
  for (const node of document.querySelectorAll(".field-error")) node.textContent = "";
}

export function link(href, text) {
  return el("a", { href, text });
}

/// Key/value rows of an object into a two-column table body.
export function kvTable(object, units = {}) {
  const table = el("table", { class: "kv" });
  for (const [k, v] of Object.entries(object || {})) {
    if (v === null || v === undefined || typeof v === "object") continue;
    const value = typeof v === "number" ? num(v, 6) : String(v);
    table.append(el("tr", {}, el("th", {}, el("code", { text: k })), el("td", { text: units[k] ? `${value} ${units[k]}` : value })));
  }
  return table;
}

/// [label, value, unit] rows into a table.
export function fillTable(table, rows) {
  table.replaceChildren();
  for (const [label, value, unit] of rows) {
    table.append(el("tr", {}, el("th", { text: label }), el("td", { text: value }), el("td", { class: "unit", text: unit ?? "" })));
  }
}

/// A secret shown once: `button` copies the text of `source` to the clipboard, or selects
/// it when the clipboard cannot be written, and says which in `status`.
export function copyOnClick(button, source, status) {
  button.addEventListener("click", async () => {
    try {
      await navigator.clipboard.writeText(source.textContent);
      status.textContent = "Copied.";
    } catch {
      getSelection().selectAllChildren(source);
      status.textContent = "Selected: press Ctrl+C (⌘C) to copy.";
    }
  });
}

export function query() {
  return new URLSearchParams(location.search);
}
