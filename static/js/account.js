// The account page. With `?link=` (the set-password link an instructor hands out): a
// form to choose a password. Otherwise, signed in: who the caller is and in which
// courses, their API tokens (create, shown once; revoke), and signing out.

import { api, clearFieldErrors, copyOnClick, el, postJson, query, session, showError, showFieldErrors, t, tNodes, tValue } from "./common.js";

const $ = (id) => document.getElementById(id);
const problem = $("problem");
const note = $("note");
const MIN_PASSWORD = 10;

function say(...parts) {
  note.replaceChildren(...parts);
  note.hidden = false;
}

const day = (instant) => (instant ? instant.replace("T", " ").slice(0, 16) : "–");

// Setting a password through a link.
function setPassword(linkSecret) {
  document.title = `${t("title.setPassword")} · quartercar`;
  $("title").textContent = t("title.setPassword");
  $("set-password").hidden = false;
  const form = $("password-form");
  form.addEventListener("submit", async (event) => {
    event.preventDefault();
    clearFieldErrors();
    problem.hidden = true;
    const password = $("new-password").value;
    const repeat = $("repeat-password").value;
    if (password.length < MIN_PASSWORD) {
      showFieldErrors({ pointer: "/password", detail: t("account.tooShort", { count: MIN_PASSWORD }) });
      $("new-password").focus();
      return;
    }
    if (password !== repeat) {
      showFieldErrors({ pointer: "/repeat", detail: t("account.differ") });
      $("repeat-password").focus();
      return;
    }
    $("set-button").disabled = true;
    try {
      await postJson("/api/v1/account/password", { link: linkSecret, password });
      $("set-password").hidden = true;
      say(tNodes("account.passwordSet", { signIn: el("a", { href: "/login", id: "sign-in-link", text: t("account.signIn") }) }));
      note.className = "ok";
      $("sign-in-link").focus();
    } catch (e) {
      if (e.status === 404) e.message = t("account.badLink");
      showError(problem, e);
      $("set-button").disabled = false;
    }
  });
  $("new-password").focus();
}

function showWho(who) {
  const rows = [[t("account.username"), who.username], [t("account.name"), who.display_name], [t("account.credential"), tValue("credential", who.credential)]];
  if (who.site_admin) rows.push([t("account.siteAdmin"), t("common.yes")]);
  $("who").replaceChildren(...rows.filter(([, v]) => v).map(([k, v]) => el("tr", {}, el("th", { text: k }), el("td", { text: v }))));
  const body = document.querySelector("#courses tbody");
  body.replaceChildren();
  for (const c of who.courses) {
    const title = el("td", { text: "…" });
    body.append(el("tr", { "data-course": c.course_id },
      el("td", { text: c.code }), title, el("td", { text: tValue("role", c.role) }),
      el("td", {}, c.team_id ? el("code", { text: c.team_id }) : "–"),
      el("td", { text: c.released ? t("common.yes") : t("common.notYet") })));
    api(`/api/v1/courses/${encodeURIComponent(c.course_id)}`).then((course) => {
      title.textContent = course.title;
    }, () => {
      title.textContent = "–";
    });
  }
  $("courses").hidden = who.courses.length === 0;
  $("admin-scope").hidden = !(who.site_admin || who.courses.some((c) => c.role === "instructor"));
}

async function loadTokens() {
  const tokens = await api("/api/v1/account/tokens");
  const body = document.querySelector("#tokens tbody");
  body.replaceChildren();
  for (const token of tokens) {
    const revoke = token.revoked_at ? "" : el("button", { type: "button", "aria-label": t("token.revokeLabel", { name: token.name }), text: t("token.revoke") });
    if (revoke) {
      revoke.addEventListener("click", async () => {
        if (!window.confirm(t("account.confirmRevoke", { name: token.name, prefix: token.prefix }))) return;
        try {
          await api(`/api/v1/account/tokens/${encodeURIComponent(token.id)}`, { method: "DELETE" });
          await loadTokens();
        } catch (e) {
          showError(problem, e);
        }
      });
    }
    body.append(el("tr", { "data-token": token.id, class: token.revoked_at ? "revoked" : undefined },
      el("td", { text: token.name }), el("td", {}, el("code", { text: `${token.prefix}…` })), el("td", { text: token.scopes }),
      el("td", { text: day(token.created_at) }), el("td", { text: day(token.expires_at) }), el("td", { text: token.last_used_at ? day(token.last_used_at) : t("common.never") }),
      el("td", { text: token.revoked_at ? day(token.revoked_at) : "–" }), el("td", {}, revoke)));
  }
  $("tokens").hidden = tokens.length === 0;
  $("no-tokens").hidden = tokens.length > 0;
}

function tokenForm() {
  $("token-form").addEventListener("submit", async (event) => {
    event.preventDefault();
    clearFieldErrors();
    problem.hidden = true;
    const name = $("token-name").value.trim();
    const scopes = Array.from(document.querySelectorAll('input[name="scope"]:checked'), (box) => box.value);
    if (!name) return showFieldErrors({ pointer: "/name", detail: t("account.needName") });
    if (!scopes.length) return showFieldErrors({ pointer: "/scopes", detail: t("account.needScope") });
    try {
      const created = await postJson("/api/v1/account/tokens", { name, scopes: scopes.join(" ") });
      $("new-token-value").textContent = created.token;
      $("copied").textContent = "";
      $("new-token").hidden = false;
      $("token-name").value = "";
      $("copy-token").focus();
      await loadTokens();
    } catch (e) {
      showFieldErrors(e.problem);
      showError(problem, e);
    }
  });
  copyOnClick($("copy-token"), $("new-token-value"), $("copied"));
}

async function main() {
  const linkSecret = query().get("link");
  if (linkSecret) return setPassword(linkSecret);
  const who = await session();
  if (who.mode === "personal") {
    say(t("account.personal"));
    return;
  }
  if (!who.signed_in) return; // common.js sends the visitor to sign in
  $("me").hidden = false;
  showWho(who);
  tokenForm();
  $("sign-out").addEventListener("click", async () => {
    try {
      await api("/api/v1/session", { method: "DELETE" });
      location.assign("/login");
    } catch (e) {
      showError(problem, e);
    }
  });
  if (who.credential === "session" || who.credential === "token") await loadTokens();
}

main().catch((e) => showError(problem, e));
