// The pages of a class (a database with accounts), in headless Chromium against the real
// binary: a class made with `quartercar admin` (instructor ines, students ana of Team A
// and bo of Team B), then set-password links, sign-in, the account page and its tokens,
// an upload that lands in the student's team, runs of other teams kept out of sight, the
// instructor's course page, and a cross-site form post that creates nothing.
//
// Run: `cargo build && npm ci --prefix tests/browser && npm test --prefix tests/browser`.

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { createServer } from "node:http";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { accessibility, admin, catalogues, checkTools, launchBrowser, opener, sample, shot, startServer, translated, untranslated } from "./harness.mjs";

let server;
let base;
let browser;
let workdir;
let open;
const problems = [];
const people = {};
const state = {};

const SIMULATION = {
  name: "Team B release",
  params: { m_s: 1.6, m_u: 0.6, k_s: 200, c_s: 8, k_t: 10000 },
  excitation: { kind: "release", from_height_m: 0.55, rest_height_m: 0.37 },
  duration_s: 3,
  sample_rate_hz: 60,
};

before(async () => {
  checkTools();
  workdir = mkdtempSync(join(tmpdir(), "quartercar-class-"));
  const db = join(workdir, "class.db");
  const init = admin(db, "init", "--course", "VD-101", "--title", "Vehicle dynamics", "--term-ends", "2099-12-31", "--instructor", "ines", "--name", "Inês Prado");
  people.ines = { link: init.link, token: init.token, password: "ines-instructor-pw" };
  people.ana = { link: admin(db, "add-person", "--course", "VD-101", "--username", "ana", "--name", "Ana", "--role", "student", "--team", "Team A").link, password: "ana-student-pw" };
  people.bo = { link: admin(db, "add-person", "--course", "VD-101", "--username", "bo", "--name", "Bo", "--role", "student", "--team", "Team B").link, password: "bo-student-pw1" };
  for (const [name, p] of Object.entries(people)) assert.match(p.link ?? "", /^\/account\/password\?link=/, `admin printed ${name}'s set-password link`);
  assert.match(people.ines.token, /^qc_/);
  ({ server, base } = await startServer(db));
  browser = await launchBrowser();
  open = opener({ browser, base }, problems);
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill("SIGTERM");
  if (workdir) rmSync(workdir, { recursive: true, force: true });
});

const asInstructor = (path, options = {}) => fetch(`${base}${path}`, { ...options, headers: { authorization: `Bearer ${people.ines.token}`, ...options.headers } });

async function runCount() {
  const answer = await asInstructor("/api/v1/runs?limit=200");
  assert.equal(answer.status, 200);
  return (await answer.json()).runs.length;
}

// A person's own browser context (their cookie jar): sets the password through the link
// page, then signs in on the sign-in page, sent there from `path` and brought back to it.
async function signIn(t, name, path, { check = false, expected = /status of 401/ } = {}) {
  const person = people[name];
  person.context = await browser.newContext({ viewport: { width: 1200, height: 900 }, locale: "en-US" });
  const within = person.context;
  const setPage = await open(person.link, `${name} set-password`, { within });
  await setPage.fill("#new-password", person.password);
  await setPage.fill("#repeat-password", `${person.password}x`);
  await setPage.click("#set-button");
  await setPage.locator('.field-error[data-for="/repeat"]', { hasText: "differ" }).waitFor();
  await setPage.fill("#repeat-password", person.password);
  await setPage.click("#set-button");
  await setPage.locator("#sign-in-link").waitFor();
  if (check) state.failures.push(...(await accessibility(t, setPage, "/account/password")));
  await setPage.close();

  const page = await open(path, `${name} sign-in`, { within, expected });
  await page.waitForURL((url) => url.pathname === "/login");
  assert.equal(new URL(page.url()).searchParams.get("next"), path, "the sign-in page knows where to go back");
  await page.locator('nav a[data-nav="account"]', { hasText: "Sign in" }).waitFor();
  if (check) {
    await page.fill("#username", name);
    await page.fill("#password", "not the password");
    await page.click("#submit");
    const box = page.locator("#problem");
    await box.waitFor({ state: "visible" });
    assert.equal(await box.getAttribute("role"), "alert");
    assert.match(await box.innerText(), /username or the password is wrong/);
    assert.equal(await page.evaluate(() => document.activeElement?.id), "problem", "the alert has the focus");
    await shot(page, "login-refused");
    state.failures.push(...(await accessibility(t, page, "/login")));
  }
  await page.fill("#username", name);
  await page.fill("#password", person.password);
  await Promise.all([page.waitForURL((url) => `${url.pathname}${url.search}` === path), page.click("#submit")]);
  return page;
}

test("a student sets a password through the link, signs in, and makes an API token on the account page", async (t) => {
  state.failures = [];
  const page = await signIn(t, "bo", "/account", { check: true });
  await page.locator('#courses tr[data-course] td', { hasText: "VD-101" }).waitFor();
  assert.match(await page.locator("#who").innerText(), /bo/);
  assert.match(await page.locator("#courses tbody").innerText(), /student/);
  assert.equal(await page.locator('nav a[data-nav="account"]').innerText(), "Account");
  assert.equal(await page.locator('nav a[data-nav="course"]').isVisible(), false, "a student has no course link");
  await page.fill("#token-name", "notebook");
  await page.click('#token-form button[type="submit"]');
  await page.locator("#new-token").waitFor({ state: "visible" });
  assert.match(await page.locator("#new-token").innerText(), /will not be shown again/);
  const token = await page.locator("#new-token-value").innerText();
  assert.match(token, /^qc_\w+$/);
  await page.locator("#tokens tbody tr", { hasText: "notebook" }).waitFor();
  assert.match(await page.locator("#tokens tbody tr", { hasText: "notebook" }).innerText(), /runs:read runs:write/);
  await shot(page, "account");
  state.failures.push(...(await accessibility(t, page, "/account")));
  await page.reload();
  await page.locator("#tokens tbody tr", { hasText: "notebook" }).waitFor();
  assert.equal(await page.locator("#new-token").isVisible(), false, "the token is shown once");
  assert.ok(!(await page.locator("main").innerText()).includes(token), "the token is not shown again");
  await page.close();

  // Bo's team's run, stored through the API with the token.
  const answer = await fetch(`${base}/api/v1/simulations?wait=30`, { method: "POST", headers: { authorization: `Bearer ${token}`, "content-type": "application/json" }, body: JSON.stringify(SIMULATION) });
  const run = await answer.json();
  assert.equal(answer.status, 201, JSON.stringify(run));
  assert.equal(run.owner?.team, "Team B");
  state.teamBRun = run.id;
  assert.equal(state.failures.length, 0, `accessibility violations:\n${state.failures.join("\n")}`);
});

test("a student uploads through the form into their team and does not see another team's run", async (t) => {
  assert.ok(state.teamBRun, "the earlier test stored Team B's run");
  state.failures = [];
  const page = await signIn(t, "ana", "/upload");
  await page.setInputFiles("#file", sample);
  await page.locator("#preview").waitFor({ state: "visible" });
  await page.fill("#name", "Team A free vibration");
  await Promise.all([page.waitForURL(/\/run\?id=/), page.click("#store-button")]);
  state.teamARun = new URL(page.url()).searchParams.get("id");
  await page.locator("#owner", { hasText: "Team A" }).waitFor();
  assert.match(await page.locator("#owner").innerText(), /VD-101 · Team A/);
  await page.locator("#actions").waitFor({ state: "visible" });
  await page.goto(`${base}/`);
  const row = page.locator(`tr[data-id="${state.teamARun}"]`);
  await row.waitFor();
  assert.match(await row.locator("td.owner").innerText(), /Team A/);
  assert.equal(await row.locator("button.delete").count(), 1, "a student may delete their team's run before release");
  assert.equal(await page.locator(`tr[data-id="${state.teamBRun}"]`).count(), 0, "Team B's run is out of sight");
  assert.equal(await page.locator('nav a[data-nav="course"]').isVisible(), false);
  await shot(page, "runs-student");
  await page.close();
});

test("the instructor signs in and sees the course page: release, roster, bench tokens, audit", async (t) => {
  state.failures = [];
  // Until the server has the class results, the course page's probe for them is a 404.
  const page = await signIn(t, "ines", "/course", { expected: /status of (401|404)/ });
  await page.locator("#roster-table tbody tr").first().waitFor();
  const roster = await page.locator("#roster-table tbody").innerText();
  for (const who of ["ines", "ana", "bo", "Team A", "Team B"]) assert.ok(roster.includes(who), `the roster shows ${who}: ${roster}`);
  assert.match(await page.locator("#title").innerText(), /VD-101: Vehicle dynamics/);
  await page.locator('nav a[data-nav="course"]').waitFor({ state: "visible" });
  await page.locator("#audit-table tbody tr").first().waitFor();
  assert.match(await page.locator("#audit-table tbody").innerText(), /person_added\s+ana/);

  await page.fill("#release-at", "2099-06-01T10:00");
  await page.check("#show-team-names");
  await page.click('#release-form button[type="submit"]');
  await page.locator("#release-state", { hasText: "2099-06-01" }).waitFor();
  const course = await (await asInstructor(`/api/v1/courses/${encodeURIComponent((await (await asInstructor("/api/v1/session")).json()).courses[0].course_id)}`)).json();
  assert.equal(new Date(course.results_release_at).getTime(), new Date(2099, 5, 1, 10, 0).getTime(), "the local time is stored as its UTC instant");
  assert.equal(course.show_team_names, true);

  await page.selectOption("#bench-team", "Team A");
  await page.fill("#bench-name", "bench PC A");
  await page.click('#bench-form button[type="submit"]');
  await page.locator("#new-token").waitFor({ state: "visible" });
  assert.match(await page.locator("#new-token-value").innerText(), /^qc_/);
  const bench = page.locator("#bench-table tbody tr", { hasText: "bench PC A" });
  await bench.waitFor();
  page.once("dialog", (dialog) => dialog.accept());
  await bench.locator("button", { hasText: "Revoke" }).click();
  await page.locator("#bench-table tbody tr", { hasText: "bench PC A" }).locator("button").waitFor({ state: "detached" });

  const rosterRows = await page.locator("#roster-table tbody tr").count();
  await page.setInputFiles("#import-file", { name: "roster.csv", mimeType: "text/csv", buffer: Buffer.from("username,name,team,role\ncaio,Caio Lima,Team B,student\ndora,Dora,,ta\n") });
  await page.click('#import-form button[type="submit"]');
  await page.locator("#imported").waitFor({ state: "visible" });
  const links = await page.locator("#links-table tbody code").allInnerTexts();
  assert.equal(links.length, 2, "a link for each imported person");
  for (const url of links) assert.ok(url.startsWith(`${base}/account/password?link=`), url);
  assert.match(await page.locator("#links-download").getAttribute("href"), /^blob:/);
  await page.locator("#roster-table tbody tr", { hasText: "caio" }).waitFor();
  assert.equal(await page.locator("#roster-table tbody tr").count(), rosterRows + 2);

  const summary = await (await asInstructor(`/api/v1/courses/${course.id}/summary`)).json();
  assert.ok(summary.rows.length > 0, "the class has analysed runs");
  await page.locator("#class-table tbody tr").first().waitFor();
  assert.equal(await page.locator("#class-table tbody tr").count(), summary.rows.length, "one row per team and test");
  const first = summary.rows[0];
  const row = page.locator("#class-table tbody tr", { hasText: first.team }).first();
  assert.match(await row.innerText(), new RegExp(String(Number(first.frequency_hz.mean.toPrecision(4))).replace(".", "\\.")), "the team's mean frequency is shown");
  const figures = page.locator("#class-plots img");
  const modelled = summary.rows.some((r) => r.model_frequency_hz !== null);
  assert.equal(await figures.count(), modelled ? 3 : 2, "the frequency figure only where a run states its parameters");
  for (const img of await figures.all()) {
    await img.scrollIntoViewIfNeeded();
    await page.waitForFunction((e) => e.complete && e.naturalWidth > 0, await img.elementHandle());
  }
  await shot(page, "course");
  state.failures.push(...(await accessibility(t, page, "/course")));

  await page.goto(`${base}/`);
  await page.locator(`tr[data-id="${state.teamBRun}"]`).waitFor();
  await page.locator(`tr[data-id="${state.teamARun}"]`).waitFor();
  assert.equal(await page.locator("#runs tbody button.delete").count(), await page.locator("#runs tbody tr").count(), "staff may delete every run");
  await page.close();
  assert.equal(state.failures.length, 0, `accessibility violations:\n${state.failures.join("\n")}`);
});

// The same class pages in Portuguese: the instructor switches (the choice is stored in
// their browser), a visitor whose browser prefers Portuguese signs in in Portuguese.
test("the class pages in pt-BR: course, account and sign-in, nothing left untranslated", async (t) => {
  assert.ok(people.ines.context, "ines signed in earlier");
  const pt = catalogues["pt-BR"];
  const within = people.ines.context;
  const failures = [];
  const runs = await open("/", "ines runs pt-BR", { within });
  await Promise.all([runs.waitForEvent("load"), runs.click('.languages button[data-lang="pt-BR"]')]);
  await translated(runs, "pt-BR");
  await runs.locator("#runs tbody tr").first().waitFor();
  assert.equal(await runs.locator("#runs th.owner").innerText(), pt["runs.col.owner"]);
  failures.push(...(await untranslated(runs)).map((what) => `/ (class): ${what}`));
  await runs.close();

  const page = await open("/course", "ines course pt-BR", { within, expected: /status of 404/ });
  await translated(page, "pt-BR");
  await page.locator("#audit-table tbody tr").first().waitFor();
  await page.locator("#class-table tbody tr").first().waitFor();
  assert.equal(await page.locator("#roster h2").innerText(), pt["course.roster"]);
  assert.equal(await page.locator('nav a[data-nav="course"]').innerText(), pt["nav.course"]);
  assert.match(await page.locator("#release-state").innerText(), /^Serão liberados em 2099-06-01/);
  const courseId = (await (await asInstructor("/api/v1/session")).json()).courses[0].course_id;
  const summary = await (await asInstructor(`/api/v1/courses/${encodeURIComponent(courseId)}/summary`)).json();
  const first = summary.rows[0];
  const mean = String(Number(first.frequency_hz.mean.toPrecision(4))).replace(".", ",");
  assert.ok((await page.locator("#class-table tbody tr", { hasText: first.team }).first().innerText()).includes(mean), `the mean frequency ${mean} with a decimal comma`);
  const downloads = await page.locator("#class-downloads a").evaluateAll((links) => links.map((a) => a.getAttribute("href")));
  assert.equal(downloads.length, 2, downloads.join(" "));
  for (const href of downloads) {
    assert.match(href, /[?&]decimal=comma$/, "the class tables download with a decimal comma");
    const csv = await (await asInstructor(href)).text();
    assert.match(csv.split("\n")[0], /^[a-z_]+;[a-z_]+;/, `${href}: semicolons between cells`);
  }
  failures.push(...(await untranslated(page)).map((what) => `/course: ${what}`));
  failures.push(...(await accessibility(t, page, "/course (pt-BR)")));
  await shot(page, "pt-BR-course-class");
  await page.close();

  const account = await open("/account", "ines account pt-BR", { within });
  await translated(account, "pt-BR");
  await account.locator('#courses tr[data-course] td', { hasText: "VD-101" }).waitFor();
  assert.match(await account.locator("#courses tbody").innerText(), new RegExp(pt["role.instructor"]));
  failures.push(...(await untranslated(account)).map((what) => `/account: ${what}`));
  failures.push(...(await accessibility(t, account, "/account (pt-BR)")));
  await account.close();

  const visitor = await browser.newContext({ locale: "pt-BR" });
  const login = await open("/upload", "visitor sign-in pt-BR", { within: visitor, expected: /status of 401/ });
  await login.waitForURL((url) => url.pathname === "/login");
  await translated(login, "pt-BR");
  await login.locator('nav a[data-nav="account"]', { hasText: pt["nav.signIn"] }).waitFor();
  assert.equal(await login.locator("#submit").innerText(), pt["login.submit"]);
  failures.push(...(await untranslated(login)).map((what) => `/login: ${what}`));
  failures.push(...(await accessibility(t, login, "/login (pt-BR)")));
  await visitor.close();
  assert.deepEqual(failures, []);
});

test("a form posted from another origin creates no run", async () => {
  assert.ok(people.ana.context, "ana signed in earlier");
  const before = await runCount();
  const body = JSON.stringify(SIMULATION).slice(0, -1);
  const attacker = createServer((request, response) => {
    response.writeHead(200, { "content-type": "text/html; charset=utf-8" });
    response.end(`<!doctype html><title>prize</title><form method="post" enctype="text/plain" action="${base}/api/v1/simulations">
<input type="hidden" name='${body}, "x": "' value='"}'></form><script>document.forms[0].submit()</script>`);
  });
  await new Promise((resolve) => attacker.listen(0, "127.0.0.1", resolve));
  try {
    const page = await people.ana.context.newPage();
    const [answer] = await Promise.all([
      page.waitForResponse((r) => r.url() === `${base}/api/v1/simulations`),
      page.goto(`http://127.0.0.1:${attacker.address().port}/`),
    ]);
    assert.equal(answer.status(), 403, "the server refuses the cookie-borne post");
    assert.equal((await answer.json()).code, "cross_site");
    await page.close();
  } finally {
    attacker.close();
  }
  assert.equal(await runCount(), before, "no run was created");
});

test("too many sign-in attempts are shown with the wait, and the button waits it out", async (t) => {
  const page = await open("/login", "login-limited", { expected: /status of (401|429)/ });
  await page.fill("#username", "mallory");
  await page.fill("#password", "guess-guess-guess");
  let status = 0;
  for (let i = 0; i < 30 && status !== 429; i += 1) {
    const [answer] = await Promise.all([page.waitForResponse((r) => r.url().endsWith("/api/v1/session")), page.click("#submit")]);
    status = answer.status();
    if (status !== 429) {
      await page.waitForFunction(() => !document.querySelector("#submit").disabled);
      await page.fill("#password", "guess-guess-guess");
    }
  }
  assert.equal(status, 429, "the server limits sign-in attempts");
  const box = page.locator("#problem");
  await box.locator("text=/try again in \\d+ s/").waitFor();
  assert.equal(await page.evaluate(() => document.activeElement?.id), "problem", "the alert has the focus");
  assert.ok(await page.locator("#submit").isDisabled(), "the button waits");
  assert.match(await page.locator("#submit").innerText(), /wait \d+ s/);
  await shot(page, "login-limited");
  const failures = await accessibility(t, page, "/login (limited)");
  assert.equal(failures.length, 0, `accessibility violations:\n${failures.join("\n")}`);
  await page.close();
});

test("no page logged an error", () => {
  assert.deepEqual(problems, []);
});
