// The message catalogues, without a browser: both languages have exactly the same keys,
// each message the same placeholders in both, plural messages an `other` form, and every
// key the pages name (data-i18n and data-i18n-attr in the HTML, t("…") and tNodes("…") in
// the scripts, the titles and navigation links in pages.rs) is in the catalogues.

import { test } from "node:test";
import assert from "node:assert/strict";
import { readdirSync, readFileSync } from "node:fs";
import { join } from "node:path";
import { catalogues, root } from "./harness.mjs";

const [en, pt] = [catalogues.en, catalogues["pt-BR"]];

// The forms of a message: the message itself, or its plural forms.
const forms = (message) => (typeof message === "string" ? [message] : Object.values(message));
const placeholders = (message) => new Set(forms(message).flatMap((text) => Array.from(text.matchAll(/\{(\w+)\}/g), (m) => m[1])));

test("both catalogues have exactly the same keys", () => {
  const missing = (a, b) => Object.keys(a).filter((key) => !(key in b));
  assert.deepEqual(missing(en, pt), [], "keys of en.json missing from pt-BR.json");
  assert.deepEqual(missing(pt, en), [], "keys of pt-BR.json missing from en.json");
});

test("each message has the same placeholders in both languages, and plural messages an `other` form", () => {
  for (const [key, message] of Object.entries(en)) {
    const other = pt[key];
    if (other === undefined) continue;
    assert.equal(typeof message, typeof other, `${key}: a plural message in one language only`);
    for (const m of [message, other]) {
      if (typeof m === "object") assert.equal(typeof m.other, "string", `${key} has no "other" form`);
      for (const text of forms(m)) assert.ok(text.trim(), `${key} has an empty form`);
    }
    assert.deepEqual([...placeholders(other)].sort(), [...placeholders(message)].sort(), `${key}: the placeholders differ`);
    // A plural form of each language shows the count it was chosen by.
    if (typeof message === "object") for (const text of [...forms(message), ...forms(other)]) assert.match(text, /\{count\}/, `${key}: a form without {count}`);
  }
});

function named() {
  const keys = new Map();
  const add = (key, where) => keys.set(key, where);
  for (const name of readdirSync(join(root, "static", "pages"))) {
    const html = readFileSync(join(root, "static", "pages", name), "utf8");
    for (const m of html.matchAll(/data-i18n="([^"]+)"/g)) add(m[1], name);
    for (const m of html.matchAll(/data-i18n-attr="([^"]+)"/g)) for (const pair of m[1].split(";")) add(pair.split(":")[1].trim(), name);
  }
  const layout = readFileSync(join(root, "static", "layout.html"), "utf8");
  for (const m of layout.matchAll(/data-i18n-attr="([^"]+)"/g)) for (const pair of m[1].split(";")) add(pair.split(":")[1].trim(), "layout.html");
  for (const name of readdirSync(join(root, "static", "js"))) {
    const code = readFileSync(join(root, "static", "js", name), "utf8");
    for (const m of code.matchAll(/\b(?:t|tNodes)\("([^"]+)"/g)) add(m[1], name);
  }
  const rust = readFileSync(join(root, "src", "api", "pages.rs"), "utf8");
  for (const m of rust.matchAll(/"((?:title|nav)\.\w+)"/g)) add(m[1], "pages.rs");
  return keys;
}

test("every key the pages and scripts name is in the catalogues", () => {
  const keys = named();
  assert.ok(keys.size > 100, `only ${keys.size} keys found`);
  for (const [key, where] of keys) {
    assert.ok(key in en, `${where} names ${key}, which en.json lacks`);
    assert.ok(key in pt, `${where} names ${key}, which pt-BR.json lacks`);
  }
});
