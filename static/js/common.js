// Shared helpers of the pages: the language and its messages, requests, the caller and the
// navigation bar, problem display, field errors, tags, formatting, tables. User text is
// only ever set through textContent, never parsed as HTML; so are the messages.

// ---- Language -------------------------------------------------------------------------
// The pages speak English and Brazilian Portuguese. The choice stored by the switch in the
// bar wins; otherwise the first of the browser's preferred languages (what it sends as
// Accept-Language) that is English or Portuguese decides, any Portuguese meaning pt-BR;
// otherwise English. The messages are one JSON catalogue per language; this module waits
// for them (top-level await), so every page script, built on it, runs with them in place.

export const LANGUAGES = ["en", "pt-BR"];
const STORAGE_KEY = "quartercar.lang";

function storedLanguage() {
  try {
    return localStorage.getItem(STORAGE_KEY);
  } catch {
    return null;
  }
}

function chooseLanguage() {
  const stored = storedLanguage();
  if (LANGUAGES.includes(stored)) return stored;
  const preferred = navigator.languages?.length ? navigator.languages : [navigator.language || "en"];
  for (const tag of preferred) {
    if (/^pt(-|$)/i.test(tag)) return "pt-BR";
    if (/^en(-|$)/i.test(tag)) return "en";
  }
  return "en";
}

/// The language of the page: "en" or "pt-BR".
export const lang = chooseLanguage();

async function loadMessages(code) {
  const response = await fetch(`/static/i18n/${code}.json`);
  if (!response.ok) throw new Error(`HTTP ${response.status}`);
  return response.json();
}

// The switch works from the first moment: a click before the messages arrive still
// chooses the language.
languageSwitch();

let messages = {};
try {
  messages = await loadMessages(lang);
} catch (error) {
  console.error(`the ${lang} messages could not be loaded: ${error.message}`);
}

const plurals = new Intl.PluralRules(lang);
const counts = new Intl.NumberFormat(lang);

// A message's text: the plural form for `count` when the message has forms.
function messageText(key, params) {
  const message = messages[key];
  if (message === undefined) {
    console.error(`no message "${key}" in the ${lang} catalogue`);
    return key;
  }
  if (typeof message === "string") return message;
  return message[plurals.select(Number(params.count))] ?? message.other;
}

// A placeholder's value as text: numbers (counts) in the language's digits.
const shown = (value) => (typeof value === "number" ? counts.format(value) : String(value ?? ""));

/// The message `key` with its `{name}` placeholders filled from `params`, as text.
export function t(key, params = {}) {
  return messageText(key, params).replace(/\{(\w+)\}/g, (whole, name) => (name in params ? shown(params[name]) : whole));
}

/// The message `key` as nodes: `inline code` between backticks becomes <code>, and a
/// placeholder whose value is a node (a link, say) is that node.
export function tNodes(key, params = {}) {
  const fragment = document.createDocumentFragment();
  const parts = messageText(key, params).split("`");
  if (parts.length % 2 === 0) parts.splice(-2, 2, `${parts.at(-2)}\`${parts.at(-1)}`);
  parts.forEach((part, i) => {
    if (i % 2) {
      fragment.append(el("code", { text: part }));
      return;
    }
    part.split(/\{(\w+)\}/).forEach((piece, j) => {
      if (j % 2 === 0) fragment.append(piece);
      else if (!(piece in params)) fragment.append(`{${piece}}`);
      else fragment.append(params[piece] instanceof Node ? params[piece] : shown(params[piece]));
    });
  });
  return fragment;
}

/// The translation of a value the API names (a kind, a status, a role), or the value
/// itself when the catalogue has none: `tValue("status", "succeeded")`.
export function tValue(group, value) {
  const key = `${group}.${value}`;
  return typeof messages[key] === "string" ? messages[key] : String(value ?? "");
}

// Static text of the pages: an element with `data-i18n="key"` gets the message as its
// content (a <label> around a control keeps the control: its first text is replaced); an
// element marked `data-i18n-slot="name"` inside it is the message's `{name}`; the title
// gets " · quartercar". `data-i18n-attr="aria-label:key; placeholder:key2"` sets attributes.
function translateElement(node) {
  const key = node.dataset.i18n;
  if (node.tagName === "TITLE") {
    document.title = `${t(key)} · quartercar`;
    return;
  }
  const slots = Object.fromEntries(Array.from(node.querySelectorAll("[data-i18n-slot]"), (slot) => [slot.dataset.i18nSlot, slot]));
  if (node.matches("label") && node.querySelector("input, select, textarea")) {
    const text = Array.from(node.childNodes).find((c) => c.nodeType === Node.TEXT_NODE && c.textContent.trim());
    if (text) {
      const [, lead, , tail] = /^(\s*)([\s\S]*?)(\s*)$/.exec(text.textContent);
      text.textContent = `${lead}${t(key)}${tail}`;
    }
    return;
  }
  node.replaceChildren(tNodes(key, slots));
}

/// Translates the marked elements under `root` (the whole page once the messages are in).
export function translate(root = document) {
  for (const node of root.querySelectorAll("[data-i18n]")) translateElement(node);
  for (const node of root.querySelectorAll("[data-i18n-attr]")) {
    for (const pair of node.dataset.i18nAttr.split(";")) {
      const [attr, key] = pair.split(":").map((s) => s.trim());
      if (attr && key) node.setAttribute(attr, t(key));
    }
  }
}

// The switch in the bar: a button per language, the current one pressed. Choosing another
// stores it and reloads the page, which then renders everything in it.
function languageSwitch() {
  for (const button of document.querySelectorAll(".languages button[data-lang]")) {
    button.setAttribute("aria-pressed", String(button.dataset.lang === lang));
    button.addEventListener("click", () => {
      if (button.dataset.lang === lang) return;
      try {
        localStorage.setItem(STORAGE_KEY, button.dataset.lang);
      } catch {
        return;
      }
      location.reload();
    });
  }
}

// ---- Numbers --------------------------------------------------------------------------

const DECIMAL = new Intl.NumberFormat(lang).formatToParts(1.5).find((p) => p.type === "decimal")?.value || ".";
const significant = new Map();

/// A number with `digits` significant digits in the page's language (a decimal comma in
/// pt-BR, no digit grouping), an exponent for the tiny and the huge, or an en dash when
/// absent.
export function num(value, digits = 4) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "–";
  if (value === 0) return "0";
  const magnitude = Math.abs(value);
  if (magnitude >= 1e5 || magnitude < 1e-3) return value.toExponential(digits - 1).replace(".", DECIMAL);
  if (!significant.has(digits)) significant.set(digits, new Intl.NumberFormat(lang, { maximumSignificantDigits: digits, useGrouping: false }));
  return significant.get(digits).format(value);
}

/// A number with a fixed count of decimals, in the page's language (no grouping).
export function fixed(value, decimals) {
  return new Intl.NumberFormat(lang, { minimumFractionDigits: decimals, maximumFractionDigits: decimals, useGrouping: false }).format(value);
}

/// What the user typed into a number field, as a number (NaN when it is not one): a point
/// is the decimal separator, and in pt-BR a comma too (`1,6` and `1.6` are both 1.6).
export function parseNumber(text) {
  let s = String(text ?? "").trim();
  if (DECIMAL === ",") s = s.replace(",", ".");
  return /^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i.test(s) ? Number(s) : NaN;
}

/// A typed number as the API's text (`1,6` → `1.6`), or the text as it is when it is not
/// a number, for the server to say what is wrong with it.
export function numberText(text) {
  const trimmed = String(text ?? "").trim();
  const value = parseNumber(trimmed);
  return Number.isFinite(value) ? String(value) : trimmed;
}

/// A number as the value of a number field in the page's language (all its digits).
export function inputNumber(value) {
  return value === null || value === undefined || value === "" ? "" : String(value).replace(".", DECIMAL);
}

translate();
// Said last, once the text is in that language.
document.documentElement.lang = lang;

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

/// A request to the API in the page's language (so a problem's detail comes in it): the
/// parsed answer, or an error carrying the problem document, the status and any
/// Retry-After. A caller without a usable credential in class mode
/// (`401 unauthenticated`) is sent to the sign-in page, which brings them back here; the
/// promise then never settles, so the page shows no error while it goes.
export async function api(path, options = {}) {
  const headers = new Headers(options.headers);
  if (!headers.has("accept-language")) headers.set("accept-language", lang);
  const response = await fetch(path, { ...options, headers });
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
  caller ??= fetch("/api/v1/session", { headers: { accept: "application/json", "accept-language": lang } })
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
      account.textContent = t("nav.signIn");
      account.href = location.pathname === "/login" ? location.href : `/login?next=${encodeURIComponent(here())}`;
    }
    account.hidden = false;
  }
  const course = document.querySelector('nav a[data-nav="course"]');
  if (course && who.signed_in && isStaff(who)) course.hidden = false;
}

session().then(showNav, () => {});

export function postJson(path, value, headers = {}) {
  return api(path, {
    method: "POST",
    headers: { "content-type": "application/json", ...headers },
    body: JSON.stringify(value),
  });
}

/// The `Idempotency-Key` of a job's submission: the same for the same request until it
/// is forgotten, so that sending a request again after a failure (which may have queued
/// the job: an answer lost, or the database gone while it committed) is answered with
/// the job it queued instead of a second one. A different request gets a new key.
export function submissionKeys() {
  let last = { request: null, key: null };
  return {
    headers(value) {
      const request = JSON.stringify(value);
      if (request !== last.request) {
        const bytes = crypto.getRandomValues(new Uint8Array(16));
        last = { request, key: Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("") };
      }
      return { "idempotency-key": last.key };
    },
    forget() {
      last = { request: null, key: null };
    },
  };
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
  box.replaceChildren(el("strong", { text: t("error.title", { title: problem.title || t("error.untitled") }) }), " ", richText(error.message));
  for (const name of [problem.pointer, problem.parameter]) if (name) box.append(" ", el("code", { text: name }));
  if (problem.code && problem.type) box.append(" (", link(problem.type, t("error.about", { code: problem.code })), ")");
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
      const detail = t("tags.invalid", { pair });
      throw Object.assign(new Error(detail), { problem: { title: t("tags.invalidTitle"), detail, pointer: "/tags" } });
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

/// The CSV dialect of the page's language: in pt-BR semicolons between cells and decimal
/// commas, as spreadsheets set to Portuguese read them; otherwise commas and points.
export const CSV_DELIMITER = lang === "pt-BR" ? ";" : ",";

/// The address of a CSV download of the API in the page's dialect (`decimal=comma` in pt-BR).
export function csvUrl(url) {
  if (lang !== "pt-BR") return url;
  return `${url}${url.includes("?") ? "&" : "?"}decimal=comma`;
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
      status.textContent = t("copy.done");
    } catch {
      getSelection().selectAllChildren(source);
      status.textContent = t("copy.selected");
    }
  });
}

export function query() {
  return new URLSearchParams(location.search);
}
