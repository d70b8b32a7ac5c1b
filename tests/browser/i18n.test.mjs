// The pages in both languages, in headless Chromium against the real binary: a browser
// that prefers Portuguese gets pt-BR, one that prefers English gets English; the switch in
// the bar changes the language and is remembered; no page shows a raw message key or an
// unfilled {placeholder}, and every key a page names is in both catalogues; numbers are
// shown with a decimal comma in pt-BR, and typed with either separator; axe-core passes in
// Portuguese too.
//
// Run: `cargo build && npm ci --prefix tests/browser && npm test --prefix tests/browser`.

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { accessibility, catalogues, checkTools, launchBrowser, opener, sample, shot, startServer, translated, untranslated } from "./harness.mjs";

let server;
let base;
let browser;
let workdir;
let open;
const problems = [];
const state = {};
const LOCALES = { en: "en-US", "pt-BR": "pt-BR" };

before(async () => {
  checkTools();
  workdir = mkdtempSync(join(tmpdir(), "quartercar-i18n-"));
  ({ server, base } = await startServer(join(workdir, "i18n.db")));
  browser = await launchBrowser();
  open = opener({ browser, base }, problems);
  // Two runs to show: a simulation and an uploaded track.
  const spec = {
    name: "Table 1 release",
    params: { m_s: 1.6, m_u: 0.6, k_s: 200, c_s: 8, k_t: 10000 },
    excitation: { kind: "release", from_height_m: 0.55, rest_height_m: 0.37 },
    duration_s: 3,
    sample_rate_hz: 60,
  };
  const simulated = await fetch(`${base}/api/v1/simulations?wait=30`, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(spec) });
  assert.equal(simulated.status, 201);
  state.simId = (await simulated.json()).id;
  const { readFileSync } = await import("node:fs");
  const uploaded = await fetch(`${base}/api/v1/experiments?name=track`, { method: "POST", headers: { "content-type": "text/plain" }, body: readFileSync(sample) });
  assert.equal(uploaded.status, 201, await uploaded.clone().text());
  state.trackId = (await uploaded.json()).id;
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill("SIGTERM");
  if (workdir) rmSync(workdir, { recursive: true, force: true });
});

// Every page, and what shows that its data is in.
function pages() {
  return {
    "/": (page) => page.locator("#runs tbody tr").first().waitFor(),
    [`/run?id=${state.simId}`]: (page) => page.waitForFunction(() => document.querySelectorAll("canvas").length >= 2),
    [`/compare?runs=${state.trackId},${state.simId}`]: (page) => page.waitForFunction(() => document.querySelectorAll("canvas").length >= 3),
    "/simulate": (page) => page.waitForFunction(() => document.querySelector("#modal tr[data-mode]") && document.querySelector("canvas")),
    "/upload": async (page) => {
      await page.setInputFiles("#file", sample);
      await page.locator("#preview").waitFor({ state: "visible" });
    },
    "/docs": (page) => page.locator(".route").first().waitFor(),
    "/docs/problems": (page) => page.locator(".route").first().waitFor(),
    "/login": (page) => page.locator("#note").waitFor(),
    "/account": (page) => page.locator("#note").waitFor(),
    "/course": (page) => page.locator("#note").waitFor(),
  };
}

test("a browser preferring Portuguese gets every page in pt-BR, one preferring English gets English", async (t) => {
  const found = [];
  for (const [lang, locale] of Object.entries(LOCALES)) {
    const words = catalogues[lang];
    for (const [path, loaded] of Object.entries(pages())) {
      const name = `${lang} ${path}`;
      const page = await open(path, name, { locale });
      await translated(page, lang);
      await loaded(page);
      assert.equal(await page.getAttribute("html", "lang"), lang, `${name}: <html lang>`);
      assert.equal(await page.locator('nav a[href="/simulate"]').innerText(), words["nav.simulate"], `${name}: the bar is in ${lang}`);
      assert.equal(await page.locator(`.languages button[data-lang="${lang}"]`).getAttribute("aria-pressed"), "true", `${name}: the switch shows the language`);
      found.push(...(await untranslated(page)).map((what) => `${name}: ${what}`));
      if (lang === "pt-BR") {
        found.push(...(await accessibility(t, page, name)));
        await shot(page, `pt-BR${path.split("?")[0].replace(/[^a-z0-9]+/gi, "-")}`);
      }
      await page.close();
    }
  }
  assert.deepEqual(found, []);
});

test("the Portuguese pages say it in Portuguese: headings, titles, built messages", async () => {
  const pt = catalogues["pt-BR"];
  const runs = await open("/", "pt-BR runs", { locale: "pt-BR" });
  await translated(runs, "pt-BR");
  await runs.locator("#runs tbody tr").first().waitFor();
  assert.equal(await runs.locator("h1").innerText(), pt["runs.heading"]);
  assert.equal(await runs.title(), `${pt["title.runs"]} · quartercar`);
  assert.equal(await runs.locator("#f-kind option[value=simulation]").innerText(), pt["kind.simulation"]);
  await runs.locator(`tr[data-id="${state.simId}"] input[type=checkbox]`).check();
  assert.equal(await runs.locator("#selected").innerText(), "1 selecionado (é possível comparar de 2 a 8)", "a count in a plural message");
  await runs.locator(`tr[data-id="${state.trackId}"] input[type=checkbox]`).check();
  assert.match(await runs.locator("#selected").innerText(), /^2 selecionados/);
  await runs.fill("#f-name", "nenhum ensaio assim");
  await runs.click('#filters button[type="submit"]');
  await runs.waitForFunction((text) => document.querySelector("#empty").textContent.startsWith(text), "Nenhum ensaio corresponde");
  await runs.close();

  const run = await open(`/run?id=${state.simId}`, "pt-BR run", { locale: "pt-BR" });
  await translated(run, "pt-BR");
  const row = run.locator("#analysis tr", { hasText: "frequência natural f_n" });
  await row.waitFor();
  assert.match(await row.locator("td").first().innerText(), /^1,7\d+$/, "f_n with a decimal comma");
  assert.match(await run.locator("#subtitle").innerText(), /^simulação · concluído · .* · \d+ amostras$/);
  assert.match(await run.locator("#params").innerText(), /1,6\s+kg/, "the parameters with a decimal comma");
  await run.close();
});

test("pt-BR numbers: shown with a decimal comma, typed with a comma or a point, sent to the API as numbers", async () => {
  const page = await open("/simulate", "pt-BR simulate", { locale: "pt-BR" });
  await translated(page, "pt-BR");
  const body = page.locator('#modal tr[data-mode="body"] .f-undamped');
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped')?.textContent.startsWith("1,76"));
  assert.equal(await body.innerText(), "1,7617");
  assert.equal(await page.inputValue('input[name="m_s"]'), "1,6", "the preset is written with a comma");
  assert.equal(await page.inputValue('input[name="x_from_height_m"]'), "0,55");
  // A point works as well: k_s = 400.0 gives the 400 N/m variant's 2.46 Hz.
  await page.fill('input[name="k_s"]', "400.0");
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped').textContent.startsWith("2,46"));
  await page.fill('input[name="k_s"]', "200");
  await page.waitForFunction(() => document.querySelector('#modal tr[data-mode="body"] .f-undamped').textContent.startsWith("1,76"));
  await page.fill('input[name="name"]', "soltura com vírgula");
  await page.fill('input[name="duration_s"]', "2,5");
  await page.fill('input[name="x_rest_height_m"]', "0.37");
  await Promise.all([page.waitForURL(/\/run\?id=/, { timeout: 30000 }), page.click("#submit")]);
  const id = new URL(page.url()).searchParams.get("id");
  const run = await (await fetch(`${base}/api/v1/runs/${id}`)).json();
  assert.equal(run.duration_s, 2.5, "2,5 s reached the API as 2.5");
  assert.equal(run.excitation.rest_height_m, 0.37);
  assert.equal(run.params.m_s, 1.6);
  await page.close();

  // The runs list's bounds: 1,5 and 1.7 both bound m_s.
  const list = await open("/", "pt-BR runs bounds", { locale: "pt-BR" });
  await translated(list, "pt-BR");
  await list.locator("#runs tbody tr").first().waitFor();
  await list.selectOption("#f-param", "m_s");
  await list.fill("#f-min", "1,5");
  await list.fill("#f-max", "1.7");
  await list.click('#filters button[type="submit"]');
  await list.waitForURL(/param=m_s%3A1\.5%3A1\.7/);
  // The track states no parameters, so the bounds leave it out.
  await list.locator(`tr[data-id="${state.trackId}"]`).waitFor({ state: "detached" });
  await list.locator(`tr[data-id="${id}"]`).waitFor();
  await list.reload();
  await list.locator(`tr[data-id="${id}"]`).waitFor();
  assert.equal(await list.inputValue("#f-min"), "1,5", "the bound is shown back with a comma");
  await list.close();
});

test("the switch in the bar changes the language and is remembered across reloads and pages", async () => {
  const context = await browser.newContext({ viewport: { width: 1200, height: 900 }, locale: "en-US" });
  const page = await open("/", "switch", { within: context });
  await translated(page, "en");
  assert.equal(await page.locator("h1").innerText(), "Runs");
  const group = page.locator(".languages");
  assert.equal(await group.getAttribute("role"), "group");
  assert.equal(await group.getAttribute("aria-label"), "Language");
  // By keyboard: the switch's buttons are in the tab order.
  await page.locator('.languages button[data-lang="pt-BR"]').focus();
  await Promise.all([page.waitForEvent("load"), page.keyboard.press("Enter")]);
  await translated(page, "pt-BR");
  assert.equal(await page.locator("h1").innerText(), "Ensaios");
  assert.equal(await page.locator(".languages").getAttribute("aria-label"), "Idioma");
  await page.reload();
  await translated(page, "pt-BR");
  assert.equal(await page.locator("h1").innerText(), "Ensaios", "the choice survives a reload");
  const other = await open("/upload", "switch upload", { within: context });
  await translated(other, "pt-BR");
  assert.equal(await other.locator("h1").innerText(), catalogues["pt-BR"]["upload.heading"], "and holds on another page");
  await other.close();
  await Promise.all([page.waitForEvent("load"), page.click('.languages button[data-lang="en"]')]);
  await translated(page, "en");
  assert.equal(await page.locator("h1").innerText(), "Runs");
  await page.close();
  await context.close();

  // A stored choice wins over the browser's languages.
  const portuguese = await browser.newContext({ locale: "pt-BR" });
  const chosen = await open("/", "switch stored", { within: portuguese });
  await translated(chosen, "pt-BR");
  await chosen.evaluate(() => localStorage.setItem("quartercar.lang", "en"));
  await chosen.reload();
  await translated(chosen, "en");
  assert.equal(await chosen.locator("h1").innerText(), "Runs");
  await portuguese.close();
});

test("a page in Portuguese asks the API in Portuguese and offers its CSV with a decimal comma", async () => {
  const pt = catalogues["pt-BR"];
  // The browser prefers English; the switch chose Portuguese.
  const context = await browser.newContext({ viewport: { width: 1200, height: 900 }, locale: "en-US" });
  await context.addInitScript(() => localStorage.setItem("quartercar.lang", "pt-BR"));
  const asked = [];
  context.on("request", (request) => {
    if (new URL(request.url()).pathname.startsWith("/api/v1/")) asked.push([request.url(), request.headers()["accept-language"]]);
  });
  const missing = await open("/run?id=nope", "pt-BR missing run", { within: context, expected: /status of 404/ });
  await translated(missing, "pt-BR");
  const box = missing.locator("#error");
  await box.waitFor({ state: "visible" });
  const problem = async (language) => (await fetch(`${base}/api/v1/runs/nope`, { headers: { "accept-language": language } })).json();
  const [portuguese, english] = [await problem("pt-BR"), await problem("en")];
  assert.notEqual(portuguese.detail, english.detail, "the server translates this detail");
  const shown = await box.innerText();
  assert.ok(shown.includes(portuguese.detail), `the Portuguese detail is shown: ${shown}`);
  assert.ok(!shown.includes(english.detail), `not the English one: ${shown}`);
  await missing.close();

  const run = await open(`/run?id=${state.simId}`, "pt-BR run downloads", { within: context });
  await translated(run, "pt-BR");
  const csvLink = run.locator("#downloads a", { hasText: pt["run.download.samplesCsv"] });
  await csvLink.waitFor();
  const href = await csvLink.getAttribute("href");
  assert.match(href, /[?&]format=csv&decimal=comma$/, href);
  const csv = await (await fetch(`${base}${href}`)).text();
  assert.match(csv.split("\n")[0], /^t;z_r;/, "semicolons between cells");
  assert.match(csv.split("\n")[2], /^0,0\d+;/, "a decimal comma");
  await run.close();
  assert.ok(asked.length >= 3, `the pages asked the API: ${JSON.stringify(asked)}`);
  assert.deepEqual(asked.filter(([, language]) => language !== "pt-BR"), [], "every API request is in the page's language");
  await context.close();

  const englishRun = await open(`/run?id=${state.simId}`, "en run downloads", { locale: "en-US" });
  await translated(englishRun, "en");
  const englishLink = englishRun.locator("#downloads a", { hasText: catalogues.en["run.download.samplesCsv"] });
  await englishLink.waitFor();
  assert.match(await englishLink.getAttribute("href"), /[?&]format=csv$/);
  await englishRun.close();
});

test("no page logged an error", () => {
  assert.deepEqual(problems, []);
});
