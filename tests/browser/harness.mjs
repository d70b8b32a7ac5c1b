// What the browser tests share: the server binary started on a fresh SQLite file, its
// admin command line, headless Chromium, pages opened under the pages' own
// Content-Security-Policy and watched for errors, screenshots and the axe-core check.

import assert from "node:assert/strict";
import { execFileSync, spawn } from "node:child_process";
import { createInterface } from "node:readline";
import { existsSync, mkdirSync, readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

export const root = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
export const binary = process.env.QUARTERCAR_BIN || join(root, "target", "debug", "quartercar");
const browserPath = process.env.CHROMIUM || "/usr/bin/chromium";
export const sample = join(root, "tests", "fixtures", "tracker", "sample_tracker_tab.txt");
const shots = join(root, "artifacts", "screenshots");

export function checkTools() {
  assert.ok(existsSync(binary), `the server binary ${binary} is missing: run \`cargo build\` first`);
  assert.ok(existsSync(browserPath), `Chromium was not found at ${browserPath}: install Debian's chromium package (or set CHROMIUM)`);
  mkdirSync(shots, { recursive: true });
}

/// Starts `quartercar serve` on a free loopback port; resolves to the process and its base URL.
export function startServer(db) {
  return new Promise((resolve, reject) => {
    const server = spawn(binary, ["serve", "--bind", "127.0.0.1:0", "--database", db, "--workers", "2"], {
      stdio: ["ignore", "pipe", "inherit"],
      env: { ...process.env, RUST_LOG: "warn" },
    });
    server.on("error", reject);
    const lines = createInterface({ input: server.stdout });
    lines.once("line", (line) => {
      const match = /^listening on (http:\/\/\S+)$/.exec(line.trim());
      if (match) resolve({ server, base: match[1] });
      else reject(new Error(`unexpected first line from the server: ${line}`));
    });
  });
}

/// Runs `quartercar admin …` on `db`; returns its standard output's `key: value` lines.
export function admin(db, ...args) {
  const out = execFileSync(binary, ["admin", "--database", db, ...args], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
  return Object.fromEntries(out.split("\n").map((line) => /^(\w+): (.*)$/.exec(line)).filter(Boolean).map((m) => [m[1], m[2]]));
}

export function launchBrowser() {
  return chromium.launch({
    executablePath: browserPath,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
}

// The policy the pages are written for: nothing inline, nothing from elsewhere. Every page
// the tests open is served with it, so a violation is a console error like any other.
const POLICY = "default-src 'self'";

async function withPolicy(page, base) {
  await page.route(
    (url) => url.origin === base,
    async (route) => {
      if (route.request().resourceType() !== "document") return route.continue();
      const response = await route.fetch();
      return route.fulfill({ response, headers: { ...response.headers(), "content-security-policy": POLICY } });
    },
  );
}

/// `open(path, name, options)` for a server: a page (of `within`, a browser context that
/// keeps its cookies, or else of a context of its own in `locale`, English unless told)
/// watched for errors into `problems`; `expected` matches the console errors the test
/// provokes (a request answered with a problem is logged by the browser); `prepare` runs
/// on the page before it is opened (to hold back a request, say).
export function opener(target, problems) {
  return async (path, name, { viewport = { width: 1200, height: 900 }, expected = null, within = null, locale = "en-US", prepare = null } = {}) => {
    const page = within ? await within.newPage() : await target.browser.newPage({ viewport, locale });
    await withPolicy(page, target.base);
    if (prepare) await prepare(page);
    page.on("console", (message) => {
      if (message.type() === "error" && !expected?.test(message.text())) problems.push(`${name}: console error: ${message.text()}`);
    });
    page.on("pageerror", (error) => problems.push(`${name}: page error: ${error.message}`));
    page.on("requestfailed", (request) => problems.push(`${name}: request failed: ${request.url()}`));
    await page.goto(`${target.base}${path}`);
    return page;
  };
}

/// The message catalogues, by language.
export const catalogues = Object.fromEntries(["en", "pt-BR"].map((lang) => [lang, JSON.parse(readFileSync(join(root, "static", "i18n", `${lang}.json`), "utf8"))]));

/// Resolves once the page's messages are in: `<html lang>` is set last, to `lang`.
export async function translated(page, lang) {
  await page.waitForFunction((want) => document.documentElement.lang === want && document.querySelector(".languages button[aria-pressed]"), lang);
}

// What a page shows that is not in its language's words: a raw key, an unfilled
// placeholder, a key it names that a catalogue lacks. Code, the API's routes and text
// marked English (the reference text of the API) are left out of the placeholder check.
export async function untranslated(page) {
  return page.evaluate((keys) => {
    const said = [];
    const named = new Set();
    for (const node of document.querySelectorAll("[data-i18n]")) {
      named.add(node.dataset.i18n);
      if (node.tagName !== "TITLE" && node.textContent.trim() === node.dataset.i18n) said.push(`raw key ${node.dataset.i18n}`);
    }
    for (const node of document.querySelectorAll("[data-i18n-attr]")) {
      for (const pair of node.dataset.i18nAttr.split(";")) named.add(pair.split(":")[1].trim());
    }
    for (const key of named) if (!keys.includes(key)) said.push(`the page names ${key}, which a catalogue lacks`);
    const copy = document.body.cloneNode(true);
    for (const node of copy.querySelectorAll("code, pre, #routes, #toc, [lang='en'], [hidden], script")) node.remove();
    const text = `${document.title}\n${copy.textContent}`;
    for (const m of text.matchAll(/\{\w+\}/g)) said.push(`unfilled placeholder ${m[0]}`);
    for (const key of keys) if (text.includes(key)) said.push(`raw key ${key} in the text`);
    for (const node of document.querySelectorAll("[aria-label], [placeholder], [title], img[alt]")) {
      for (const attr of ["aria-label", "placeholder", "title", "alt"]) {
        const value = node.getAttribute(attr) || "";
        if (/\{\w+\}/.test(value) || keys.includes(value)) said.push(`${attr}="${value}"`);
      }
    }
    return said;
  }, Object.keys(catalogues.en).filter((key) => key in catalogues["pt-BR"]));
}

export async function shot(page, name) {
  await page.screenshot({ path: join(shots, `${name}.png`), fullPage: true });
}

// axe-core, injected into a page once its data has loaded. A page fails on text that is
// hard to read and on controls or images without a name; other findings are reported.
const axeSource = readFileSync(createRequire(import.meta.url).resolve("axe-core/axe.min.js"), "utf8");
const FAILING_RULES = new Set([
  "color-contrast",
  "label",
  "label-title-only",
  "form-field-multiple-labels",
  "select-name",
  "aria-input-field-name",
  "button-name",
  "input-button-name",
  "image-alt",
  "input-image-alt",
  "role-img-alt",
  "svg-img-alt",
]);

/// The failing axe-core findings of `page` (the others go to the test's diagnostics).
export async function accessibility(t, page, name) {
  await page.evaluate(axeSource);
  const violations = await page.evaluate(async () => (await window.axe.run(document, { resultTypes: ["violations"] })).violations
    .map((v) => ({ id: v.id, help: v.help, targets: v.nodes.map((n) => `${n.target.join(" ")}: ${(n.failureSummary || "").split("\n").slice(1, 2).join("").trim()}`) })));
  for (const v of violations.filter((v) => !FAILING_RULES.has(v.id))) {
    t.diagnostic(`${name}: ${v.id} (${v.help}) on ${v.targets.length} element(s): ${v.targets.slice(0, 3).join("; ")}`);
  }
  return violations.filter((v) => FAILING_RULES.has(v.id)).map((v) => `${name}: ${v.id} (${v.help}):\n    ${v.targets.join("\n    ")}`);
}
