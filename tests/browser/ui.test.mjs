// End-to-end tests of the pages in headless Chromium (Debian's `chromium`), against the
// real server binary on 127.0.0.1 with a fresh SQLite file. A student's path: upload a
// Tracker file through the form, simulate the Table 1 bench from the simulate page,
// compare the two, and export. Screenshots go to artifacts/screenshots/.
//
// Run: `cargo build && npm ci --prefix tests/browser && npm test --prefix tests/browser`.
// Chromium is taken from $CHROMIUM or /usr/bin/chromium; without it the tests fail with a
// message saying so (they never pass silently).

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { accessibility, checkTools, launchBrowser, opener, sample, shot, startServer } from "./harness.mjs";

let server;
let base;
let browser;
let workdir;
let open;
const problems = [];

async function canvases(page) {
  return page.locator("canvas").count();
}

function numberIn(text) {
  const match = /-?\d+(\.\d+)?(e-?\d+)?/.exec(text);
  return match ? Number(match[0]) : NaN;
}

const state = {};

before(async () => {
  checkTools();
  workdir = mkdtempSync(join(tmpdir(), "quartercar-browser-"));
  ({ server, base } = await startServer(join(workdir, "browser.db")));
  browser = await launchBrowser();
  open = opener({ browser, base }, problems);
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill("SIGTERM");
  if (workdir) rmSync(workdir, { recursive: true, force: true });
});

const PAGES = ["/", "/run", "/compare", "/simulate", "/upload", "/docs", "/docs/problems", "/login", "/account", "/account/password", "/course"];

test("every page has the one shared head, its script under /static/js/ and nothing inline", async () => {
  const heads = new Set();
  const scripts = new Set();
  for (const path of PAGES) {
    const html = await (await fetch(`${base}${path}`)).text();
    const head = /<head>([\s\S]*)<\/head>/.exec(html)[1];
    const srcs = Array.from(html.matchAll(/<script\b([^>]*)>/g), (m) => /\bsrc="([^"]+)"/.exec(m[1])?.[1]);
    assert.ok(srcs.every(Boolean), `${path} has an inline script`);
    const own = srcs.filter((src) => !src.startsWith("/static/vendor/"));
    assert.equal(own.length, 1, `${path} loads one page script: ${own}`);
    assert.match(own[0], /^\/static\/js\/[a-z-]+\.js$/, `${path} loads its script from /static/js/`);
    scripts.add(own[0]);
    assert.doesNotMatch(html, /<style|\sstyle=|\son[a-z]+=/i, `${path} has an inline style or event handler`);
    // Apart from its title, its script and whether it loads the chart library, a head is the layout's.
    heads.add(head.replace(/<title[^>]*>.*<\/title>/, "").replace(own[0], "").replace(/<[^>]*\/static\/vendor\/uplot\/[^>]*>(<\/script>)?\n/g, ""));
  }
  assert.equal(heads.size, 1, `the pages have ${heads.size} different heads`);
  for (const src of scripts) {
    const code = await (await fetch(`${base}${src}`)).text();
    assert.doesNotMatch(code, /function (el|fmt|num)\(/, `${src} defines its own copy of a helper of common.js`);
    assert.match(code, /from "\.\/common\.js"/, `${src} is built on common.js`);
  }
});

// Before anything is stored: the runs list says so, and tells no runs yet from no match.
test("the runs list tells 'no runs yet' from 'no runs match', keeps its filters in the address, in a tidy grid", async () => {
  const page = await open("/", "runs-empty");
  const empty = page.locator("#empty");
  await empty.waitFor({ state: "visible" });
  assert.match(await empty.innerText(), /no runs yet/i);
  assert.equal(await page.locator('#empty a[href="/simulate"]').count(), 1, "it points to the simulate page");
  // The filters: at most two rows of controls, in equal columns.
  const boxes = await page.$$eval("#filters input, #filters select", (nodes) => nodes.map((n) => n.getBoundingClientRect()).map((r) => [Math.round(r.top), Math.round(r.left), Math.round(r.width)]));
  const tops = new Set(boxes.map(([top]) => top));
  const widths = new Set(boxes.map(([, , width]) => width));
  assert.ok(tops.size <= 2, `the filter controls sit in ${tops.size} rows`);
  assert.equal(widths.size, 1, `the filter controls have ${widths.size} widths`);
  await page.fill("#f-name", "no such run");
  await page.selectOption("#f-kind", "experiment");
  await page.click('#filters button[type="submit"]');
  await page.waitForURL(/name=no\+such\+run/);
  await page.waitForFunction(() => /match/.test(document.querySelector("#empty").textContent));
  await shot(page, "runs-empty");
  await page.reload();
  await page.waitForFunction(() => /match/.test(document.querySelector("#empty").textContent));
  assert.equal(await page.inputValue("#f-name"), "no such run", "the name filter survives a reload");
  assert.equal(await page.inputValue("#f-kind"), "experiment", "the kind filter survives a reload");
  await page.close();
});

test("a file chosen before the upload page's script has started is previewed", async () => {
  // The page's script waits for its messages before it listens for a chosen file: hold
  // them back, choose the file meanwhile, then let them through.
  let release;
  const held = new Promise((resolve) => (release = resolve));
  const page = await open("/upload", "upload before ready", {
    prepare: (p) => p.route("**/static/i18n/en.json", async (route) => {
      await held;
      await route.continue();
    }),
  });
  await page.setInputFiles("#file", sample);
  assert.equal(await page.locator("#preview").isVisible(), false, "nothing is previewed before the script runs");
  release();
  await page.locator("#preview").waitFor({ state: "visible" });
  assert.match(await page.locator("#summary").innerText(), /tab/i);
  await page.close();
});

test("submitting the simulate form again after a lost answer lands on the one run it queued", async () => {
  // The first submission reaches the server, which queues it; its answer is replaced by
  // the 503 a cut-off commit gets. The student submits again.
  const name = `lost answer ${Date.now()}`;
  let lost = 0;
  const page = await open("/simulate", "simulate-lost-answer", {
    expected: /503/,
    prepare: (p) => p.route((url) => url.pathname === "/api/v1/simulations", async (route) => {
      if (lost++ > 0) return route.continue();
      await route.fetch();
      return route.fulfill({
        status: 503,
        contentType: "application/problem+json",
        headers: { "retry-after": "1" },
        body: JSON.stringify({ status: 503, code: "unavailable", title: "Database unavailable", detail: "the database went away while the job was being committed, so it may have been queued" }),
      });
    }),
  });
  await page.click("#preset-table1");
  await page.fill('input[name="name"]', name);
  await page.fill('input[name="duration_s"]', "1");
  await page.click("#submit");
  await page.locator("#error").waitFor({ state: "visible" });
  await Promise.all([page.waitForURL(/\/run\?id=/, { timeout: 30000 }), page.click("#submit")]);
  const shown = new URL(page.url()).searchParams.get("id");
  const listed = await (await fetch(`${base}/api/v1/runs?name=${encodeURIComponent(name)}`)).json();
  assert.deepEqual(listed.runs.map((run) => run.id), [shown], "one run was queued, and the page shows it");
  assert.equal(lost, 2);
  await page.close();
});

test("a Tracker file uploaded through the form lands on its run with its analysis", async () => {
  const page = await open("/upload", "upload");
  await page.setInputFiles("#file", sample);
  await page.locator("#preview").waitFor({ state: "visible" });
  const summary = await page.locator("#summary").innerText();
  assert.match(summary, /tab/i, `the preview names the delimiter: ${summary}`);
  await page.fill("#name", "bench A free vibration");
  await shot(page, "upload-preview");
  await Promise.all([page.waitForURL(/\/run\?id=/), page.click("#store-button")]);
  state.trackId = new URL(page.url()).searchParams.get("id");
  const row = page.locator("#analysis tr", { hasText: "natural frequency f_n" });
  await row.waitFor();
  const f = numberIn(await row.locator("td").first().innerText());
  assert.ok(Math.abs(f - 1.6997) / 1.6997 < 0.005, `f_n shown ${f} Hz, truth 1.6997 Hz`);
  await page.waitForFunction(() => document.querySelectorAll("canvas").length >= 2);
  assert.ok((await canvases(page)) >= 2, "time and spectrum plots are drawn");
  await shot(page, "run-experiment");
  await page.close();
});

test("a bad file's problem shows where the user is looking, focused, as an alert", async () => {
  const bad = join(workdir, "bad_track.txt");
  writeFileSync(bad, "t\ty\n0\t0.5\n0.1\tabc\n0.2\t0.4\n");
  const page = await open("/upload", "upload-bad-file", { expected: /status of 422/ });
  const box = page.locator("#problem");
  const seen = async (what) => {
    await box.waitFor({ state: "visible" });
    assert.equal(await box.getAttribute("role"), "alert", `${what}: the box is an alert`);
    assert.equal(await page.evaluate(() => document.activeElement?.id), "problem", `${what}: the box has the focus`);
    const place = await box.boundingBox();
    const height = page.viewportSize().height;
    assert.ok(place.y >= 0 && place.y < height, `${what}: the box starts at ${place.y} px, outside the ${height} px window`);
    const text = await box.innerText();
    assert.match(text, /line 3, column 2/i, `${what}: the box says where: ${text}`);
    assert.equal(await box.locator("code", { hasText: "abc" }).count(), 1, "the cell at fault is shown as code, without backticks");
    assert.equal(await box.locator("pre .bad").innerText(), "    3  0.1\tabc\n", "the line at fault is shown");
  };
  await page.setInputFiles("#file", bad);
  await seen("after choosing the file");
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.click("#preview-button");
  await page.waitForFunction(() => !document.querySelector("#preview-button").disabled);
  await seen("after Preview");
  await shot(page, "upload-bad-file");
  await page.close();
});

test("the simulate page runs the Table 1 bench and shows its modes", async () => {
  const page = await open("/simulate", "simulate");
  await page.click("#preset-table1");
  const body = page.locator('#modal tr[data-mode="body"] .f-undamped');
  await body.waitFor();
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped').textContent.startsWith("1.76"));
  assert.equal(numberIn(await body.innerText()), 1.7617);
  await page.click("#preset-400");
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped').textContent.startsWith("2.46"));
  await page.click("#preset-table1");
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped').textContent.startsWith("1.76"));
  await page.fill('input[name="name"]', "Table 1 release");
  await page.fill('input[name="duration_s"]', "3");
  await shot(page, "simulate");
  await Promise.all([page.waitForURL(/\/run\?id=/, { timeout: 30000 }), page.click("#submit")]);
  state.simId = new URL(page.url()).searchParams.get("id");
  const row = page.locator("#analysis tr", { hasText: "natural frequency f_n" });
  await row.waitFor();
  const f = numberIn(await row.locator("td").first().innerText());
  assert.ok(Math.abs(f - 1.7652) / 1.7652 < 0.001, `simulated f_n ${f} Hz vs the body mode 1.7652 Hz`);
  await shot(page, "run-simulation");
  await page.close();
});

test("the simulate page draws the transmissibility past the wheel hop and tags its run", async () => {
  const page = await open("/simulate", "simulate-tags");
  await page.locator('#modal tr[data-mode="wheel hop"]').waitFor();
  const [answer] = await Promise.all([page.waitForResponse((r) => r.url().endsWith("/api/v1/modal")), page.click("#preset-table1")]);
  const { modal, frequency_response: response } = await answer.json();
  const hop = modal.wheel_hop.f_undamped_hz;
  const top = response.f_hz.at(-1);
  assert.ok(top >= 1.5 * hop && top <= 2.5 * hop, `the axis ends at ${top} Hz, the wheel hops at ${hop} Hz`);
  const peak = response.f_hz[response.z_u.mag.indexOf(Math.max(...response.z_u.mag))];
  assert.ok(Math.abs(peak - hop) / hop < 0.05, `the wheel-hop peak of |z_u/z_r| is drawn (${peak} Hz)`);
  await page.waitForFunction(() => document.querySelector("#transmissibility-chart canvas"));

  await page.fill('input[name="tags"]', "group3");
  await page.click("#submit");
  await page.waitForFunction(() => document.querySelector('.field-error[data-for="/tags"]').textContent !== "");
  assert.match(await page.locator('.field-error[data-for="/tags"]').innerText(), /group3.*key:value/);
  assert.ok(page.url().endsWith("/simulate"), "nothing was submitted");

  await page.fill('input[name="name"]', "Table 1 release, tagged");
  await page.fill('input[name="tags"]', "group:3, bench: b");
  await shot(page, "simulate-tags");
  await Promise.all([page.waitForURL(/\/run\?id=/, { timeout: 30000 }), page.click("#submit")]);
  state.taggedId = new URL(page.url()).searchParams.get("id");
  const run = await (await fetch(`${base}/api/v1/runs/${state.taggedId}`)).json();
  assert.deepEqual(run.tags, { group: "3", bench: "b" });
  await page.locator("#meta code", { hasText: "bench" }).waitFor();
  await page.close();
});

test("a simulated run at rest prints its rest value as 0, not round-off", async () => {
  const spec = {
    name: "Table 1 release, 10 s",
    params: { m_s: 1.6, m_u: 0.6, k_s: 200, c_s: 8, k_t: 10000 },
    excitation: { kind: "release", from_height_m: 0.55, rest_height_m: 0.37 },
    duration_s: 10,
    sample_rate_hz: 60,
  };
  const response = await fetch(`${base}/api/v1/simulations?wait=30`, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(spec) });
  const run = await response.json();
  assert.equal(response.status, 201, JSON.stringify(run));
  state.restId = run.id;
  assert.ok(Math.abs(run.analysis.z_s.rest_value_m) < 1e-9, `the stored rest value is round-off: ${run.analysis.z_s.rest_value_m}`);
  const page = await open(`/run?id=${run.id}`, "run-at-rest");
  const rest = page.locator("#analysis tr", { hasText: "rest value" }).locator("td").first();
  await rest.waitFor();
  assert.equal(await rest.innerText(), "0");
  await page.close();
});

test("the runs list selects both runs and the compare page shows metrics and plots", async () => {
  assert.ok(state.trackId && state.simId, "the earlier tests stored both runs");
  const page = await open("/", "runs");
  await page.locator(`tr[data-id="${state.trackId}"]`).waitFor();
  // A filter goes into the address; reload keeps it, back undoes it.
  await page.selectOption("#f-kind", "simulation");
  await page.click('#filters button[type="submit"]');
  await page.waitForURL(/\?kind=simulation$/);
  await page.reload();
  await page.locator(`tr[data-id="${state.simId}"]`).waitFor();
  assert.equal(await page.locator(`tr[data-id="${state.trackId}"]`).count(), 0, "the experiment is filtered out after a reload");
  assert.equal(await page.inputValue("#f-kind"), "simulation");
  await page.goBack();
  await page.locator(`tr[data-id="${state.trackId}"]`).waitFor();
  assert.equal(await page.inputValue("#f-kind"), "", "back shows every kind again");
  await page.locator(`tr[data-id="${state.trackId}"] input[type=checkbox]`).check();
  await page.locator(`tr[data-id="${state.simId}"] input[type=checkbox]`).check();
  await shot(page, "runs");
  await Promise.all([page.waitForURL(/\/compare\?/), page.click("#compare")]);
  const simRow = page.locator(`#metrics tr[data-run="${state.simId}"]`);
  await simRow.waitFor();
  const rmse = numberIn(await simRow.locator(".rmse").innerText());
  assert.ok(Number.isFinite(rmse) && rmse > 0 && rmse < 0.1, `RMSE shown: ${rmse}`);
  await page.waitForFunction(() => document.querySelectorAll("canvas").length >= 3);
  assert.ok((await canvases(page)) >= 3, "overlay, residual and spectrum plots are drawn");
  // Every column of the metrics, the differences too, is in sight on a 1280 px screen.
  await page.setViewportSize({ width: 1280, height: 900 });
  const widths = await page.$$eval("table.metrics", (tables) => tables.map((t) => [t.id, t.scrollWidth, t.parentElement.clientWidth]));
  for (const [id, table, column] of widths) assert.ok(table <= column, `#${id} is ${table} px wide in a ${column} px column`);
  assert.ok(widths.some(([id]) => id === "differences"), "the differences (Δf, Δζ, …) are shown");
  assert.match(await page.locator(`tr[data-run="${state.simId}"] .d-frequency`).innerText(), /\d/);
  await shot(page, "compare");
  // The address alone reproduces the comparison.
  const shared = await open(new URL(page.url()).pathname + new URL(page.url()).search, "compare-shared");
  await shared.locator(`#metrics tr[data-run="${state.simId}"] .rmse`).waitFor();
  assert.equal(numberIn(await shared.locator(`#metrics tr[data-run="${state.simId}"] .rmse`).innerText()), rmse);
  const svg = await shared.evaluate(async (href) => (await fetch(href)).text(), new URL(await shared.locator('#share a:text("SVG")').first().getAttribute("href"), base).href);
  assert.ok(svg.startsWith("<svg") && svg.includes("(reference)"), "the SVG export of the comparison works");
  await shared.close();
  await page.close();
});

test("every page passes the accessibility check once its data has loaded", async (t) => {
  assert.ok(state.trackId && state.simId, "the earlier tests stored both runs");
  const ready = {
    "/": (page) => page.locator("#runs tbody tr").first().waitFor(),
    [`/run?id=${state.simId}`]: (page) => page.waitForFunction(() => document.querySelectorAll("canvas").length >= 2),
    [`/run?id=${state.trackId}`]: (page) => page.waitForFunction(() => document.querySelectorAll("canvas").length >= 2),
    [`/compare?runs=${state.trackId},${state.simId}`]: (page) => page.waitForFunction(() => document.querySelectorAll("canvas").length >= 3),
    "/simulate": (page) => page.waitForFunction(() => document.querySelector("#modal tr[data-mode]") && document.querySelector("canvas")),
    "/upload": async (page) => {
      await page.setInputFiles("#file", sample);
      await page.locator("#preview").waitFor({ state: "visible" });
    },
    "/docs": (page) => page.locator(".route").first().waitFor(),
    "/docs/problems": (page) => page.locator(".route").first().waitFor(),
  };
  const failures = [];
  for (const [path, loaded] of Object.entries(ready)) {
    const page = await open(path, `accessibility ${path}`);
    await loaded(page);
    failures.push(...(await accessibility(t, page, path)));
    await page.close();
  }
  assert.equal(failures.length, 0, `accessibility violations:\n${failures.join("\n")}`);
});

test("the API reference: said once, code as code, in the order of a lab, with curl examples and the upload's parts", async () => {
  const page = await open("/docs", "docs");
  await page.locator(".route").first().waitFor();
  const text = await page.locator("main").innerText();
  assert.equal(text.split("deviations from static equilibrium").length, 2, "the introduction is said once");
  assert.ok(!text.includes("`"), "no backtick is left raw");
  assert.equal(await page.locator('[data-operation="list_runs"] td code', { hasText: /^experiment$/ }).count(), 1, "inline code of a description is rendered as code");
  const order = await page.$$eval("article.route", (articles) => articles.map((a) => a.dataset.operation));
  const lab = ["compute_modal", "create_simulation", "preview_experiment", "create_experiment", "list_runs", "get_run", "get_samples", "get_spectrum", "get_compare", "compare_plot_svg", "run_plot_png", "create_fit", "get_fit", "create_sweep", "get_sweep", "create_design", "scale", "get_job", "cancel_job", "health"];
  const at = lab.map((id) => order.indexOf(id));
  assert.ok(at.every((i) => i >= 0), `every main operation is listed: ${order}`);
  assert.deepEqual(at, [...at].sort((a, b) => a - b), `the routes follow a lab session: ${order}`);
  for (const id of lab) {
    const example = await page.locator(`[data-operation="${id}"] pre.example`).innerText();
    assert.ok(example.startsWith("curl ") && example.includes(base), `${id} has a curl example against this server: ${example}`);
  }
  const parts = await page.$$eval('[data-operation="create_experiment"] table', (tables) => {
    const list = tables.find((t) => t.rows[0].cells[0].textContent === "part");
    return list ? Array.from(list.rows).slice(1).map((r) => r.cells[0].textContent) : [];
  });
  assert.deepEqual(parts, ["file", "metadata"], "POST /experiments describes its multipart parts");
  assert.ok(await page.locator('[data-operation="create_experiment"] td code', { hasText: /^tags$/ }).count(), "the fields of the metadata part are listed");
  await shot(page, "docs");
  await page.close();
  const problems = await open("/docs/problems", "docs-problems");
  await problems.locator(".route").first().waitFor();
  await problems.waitForFunction(() => Math.abs(document.getElementById("problems").getBoundingClientRect().top) < 2);
  await problems.close();
});

test("pages work on a narrow screen and load less than 300 KB", async () => {
  const page = await browser.newPage({ viewport: { width: 390, height: 800 }, locale: "en-US" });
  let bytes = 0;
  page.on("response", async (response) => {
    const length = Number(response.headers()["content-length"] || 0);
    bytes += length || (await response.body().catch(() => Buffer.alloc(0))).length;
  });
  await page.goto(`${base}/run?id=${encodeURIComponent(state.simId)}`);
  await page.waitForFunction(() => document.querySelectorAll("canvas").length >= 2);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 1, `the page scrolls sideways by ${overflow} px on a phone`);
  await shot(page, "run-narrow");
  await page.close();
  // Wide tables scroll in their own box; the other pages fit a phone too.
  for (const [path, ready] of [["/", "#runs tbody tr"], ["/simulate", "#modal tr[data-mode]"], ["/upload", "#file"], [`/compare?runs=${state.trackId},${state.simId}`, "#differences tr[data-run]"], ["/docs", ".route"]]) {
    const narrow = await open(path, `narrow ${path}`, { viewport: { width: 390, height: 800 } });
    await narrow.locator(ready).first().waitFor();
    const sideways = await narrow.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert.ok(sideways <= 1, `${path} scrolls sideways by ${sideways} px on a phone`);
    await narrow.close();
  }
  const first = await browser.newPage({ locale: "en-US" });
  let firstBytes = 0;
  first.on("response", async (response) => {
    firstBytes += (await response.body().catch(() => Buffer.alloc(0))).length;
  });
  await first.goto(`${base}/compare?runs=${state.trackId},${state.simId}`);
  await first.waitForFunction(() => document.querySelectorAll("canvas").length >= 3);
  assert.ok(firstBytes < 300 * 1024, `the compare page's first load transferred ${firstBytes} bytes`);
  assert.ok(bytes > 0);
  await first.close();
});

// Without accounts the bar has no account or course link, runs show no owner, and every
// run may be deleted (from the run page or the list, after a confirmation).
test("personal mode: no account links in the bar, no owners, and Delete on every run", async () => {
  assert.ok(state.restId, "the earlier test stored the run at rest");
  const run = await open(`/run?id=${state.restId}`, "run-personal");
  await run.locator("#actions").waitFor({ state: "visible" });
  assert.equal(await run.locator("#owner").isVisible(), false, "a personal run has no owner line");
  await run.close();
  const page = await open("/", "runs-personal");
  const row = page.locator(`tr[data-id="${state.restId}"]`);
  await row.waitFor();
  await page.evaluate(async () => (await import("/static/js/common.js")).session());
  assert.equal(await page.locator("nav a[data-nav]:visible").count(), 0, "no Account, Sign in or Course link");
  assert.equal(await page.locator("#runs th.owner").isVisible(), false, "no owner column");
  page.once("dialog", (dialog) => dialog.accept());
  await row.locator("button.delete").click();
  await row.waitFor({ state: "detached" });
  assert.equal((await fetch(`${base}/api/v1/runs/${state.restId}`)).status, 404, "the run is gone");
  await page.close();
});

test("no page logged an error", () => {
  assert.deepEqual(problems, []);
});
