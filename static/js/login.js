// The sign-in page: username and password, then back to `?next=` (a path of this site
// only) or the runs list. Wrong credentials and too many attempts show in an alert box,
// focused; after too many attempts the button waits out the Retry-After.

import { api, link, query, safeNext, session, showError, t, tNodes } from "./common.js";

const form = document.getElementById("login");
const problem = document.getElementById("problem");
const button = document.getElementById("submit");
const note = document.getElementById("note");
const next = safeNext(query().get("next") || "/");

function wait(seconds) {
  button.disabled = true;
  let left = seconds;
  const tick = () => {
    if (left <= 0) {
      button.disabled = false;
      button.textContent = t("login.submit");
      return;
    }
    button.textContent = t("login.wait", { seconds: left });
    left -= 1;
    setTimeout(tick, 1000);
  };
  tick();
}

form.addEventListener("submit", async (event) => {
  event.preventDefault();
  problem.hidden = true;
  const username = form.username.value.trim();
  const password = form.password.value;
  if (!username || !password) {
    showError(problem, { message: t("login.missing"), problem: { title: t("login.missingTitle") } });
    (username ? form.password : form.username).focus();
    return;
  }
  button.disabled = true;
  try {
    await api("/api/v1/session", {
      method: "POST",
      headers: { "content-type": "application/json" },
      body: JSON.stringify({ username, password }),
    });
    location.assign(next);
    return;
  } catch (e) {
    const code = e.problem?.code;
    if (code === "invalid_credentials") {
      showError(problem, { message: t("login.wrong"), problem: { title: t("login.wrongTitle") } });
      form.password.value = "";
    } else if (code === "too_many_attempts") {
      const seconds = e.retryAfter || 60;
      showError(problem, { message: t("login.tooMany", { seconds }), problem: { title: t("login.tooManyTitle") } });
      wait(seconds);
      return;
    } else {
      showError(problem, e);
    }
  }
  button.disabled = false;
});

session().then((who) => {
  if (who.mode === "personal") {
    note.replaceChildren(tNodes("login.personal", { runs: link("/", t("login.toRuns")) }));
    note.hidden = false;
    form.hidden = true;
  } else if (who.signed_in) {
    note.replaceChildren(tNodes("login.signedIn", { username: who.username, next: link(next, t("login.continue")), account: link("/account", t("login.seeAccount")) }));
    note.hidden = false;
  }
}, () => {});
form.username.focus();
