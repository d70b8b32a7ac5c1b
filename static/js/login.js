// The sign-in page: username and password, then back to `?next=` (a path of this site
// only) or the runs list. Wrong credentials and too many attempts show in an alert box,
// focused; after too many attempts the button waits out the Retry-After.

import { api, link, query, safeNext, session, showError } from "./common.js";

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
      button.textContent = "Sign in";
      return;
    }
    button.textContent = `Sign in (wait ${left} s)`;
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
    showError(problem, { message: "enter your username and your password", problem: { title: "Missing" } });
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
      showError(problem, { message: "the username or the password is wrong", problem: { title: "Not signed in" } });
      form.password.value = "";
    } else if (code === "too_many_attempts") {
      const seconds = e.retryAfter || 60;
      showError(problem, { message: `too many sign-in attempts: try again in ${seconds} s`, problem: { title: "Wait" } });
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
    note.replaceChildren("This server has no accounts: there is nothing to sign in to. ", link("/", "Go to the runs"), ".");
    note.hidden = false;
    form.hidden = true;
  } else if (who.signed_in) {
    note.replaceChildren(`You are signed in as ${who.username}. `, link(next, "Continue"), " or ", link("/account", "see your account"), ".");
    note.hidden = false;
  }
}, () => {});
form.username.focus();
