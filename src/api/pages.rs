//! The pages and their assets, embedded in the binary so it serves them offline from any
//! working directory.
//!
//! Every page is one layout, `static/layout.html` (the head, the navigation bar, the main
//! element), around the page's own body, `static/pages/NAME.html`, with its script
//! `static/js/NAME.js`. The pages are assembled once, when the router is built. None holds
//! an inline script, an inline style or an event-handler attribute, so a strict
//! Content-Security-Policy (`default-src 'self'`) fits all of them.
//!
//! The pages speak English and Brazilian Portuguese. The HTML is served in English, its
//! text marked with message keys (`data-i18n`, the title's and the navigation's too);
//! `common.js` picks the language in the browser (a stored choice, else the browser's
//! preferred languages), fetches that language's catalogue, `static/i18n/LANG.json`, and
//! puts the messages in before the page's own script runs.

use super::AppState;
use axum::Router;
use axum::body::Bytes;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

/// An embedded file: its URL path, media type and bytes.
struct Asset {
    path: &'static str,
    media_type: &'static str,
    body: &'static [u8],
}

/// A page: its URL path, the navigation link it belongs to, its title (in English, and
/// the key of its message), its script and its body.
struct Page {
    path: &'static str,
    section: &'static str,
    title: &'static str,
    title_key: &'static str,
    script: &'static str,
    body: &'static str,
    /// Whether the page draws charts, so its head loads uPlot.
    charts: bool,
}

/// Media types of the assets.
const HTML: &str = "text/html; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const TEXT: &str = "text/plain; charset=utf-8";
const SVG: &str = "image/svg+xml";
const JSON: &str = "application/json";

/// Declares an asset by its URL path and its file under `static/`.
macro_rules! asset {
    ($path:literal, $file:literal, $media:expr) => {
        Asset {
            path: $path,
            media_type: $media,
            body: include_bytes!(concat!("../../static/", $file)),
        }
    };
}

/// Declares a page by its URL path, navigation section, name (of its body and script),
/// title and the title's message key.
macro_rules! page {
    ($path:literal, $section:literal, $name:literal, $title:literal, $key:literal, charts: $charts:literal) => {
        Page {
            path: $path,
            section: $section,
            title: $title,
            title_key: $key,
            script: concat!("/static/js/", $name, ".js"),
            body: include_str!(concat!("../../static/pages/", $name, ".html")),
            charts: $charts,
        }
    };
}

const PAGES: &[Page] = &[
    page!("/", "/", "runs", "Runs", "title.runs", charts: false),
    page!("/run", "/", "run", "Run", "title.run", charts: true),
    page!("/compare", "/", "compare", "Compare runs", "title.compare", charts: true),
    page!("/simulate", "/simulate", "simulate", "Simulate the bench", "title.simulate", charts: true),
    page!("/upload", "/upload", "upload", "Upload a Tracker export", "title.upload", charts: false),
    page!("/docs", "/docs", "docs", "API reference", "title.docs", charts: false),
    page!("/docs/problems", "/docs", "docs", "API reference", "title.docs", charts: false),
    page!("/login", "/account", "login", "Sign in", "title.login", charts: false),
    page!("/account", "/account", "account", "Account", "title.account", charts: false),
    page!("/account/password", "/account", "account", "Set your password", "title.setPassword", charts: false),
    page!("/course", "/course", "course", "Course", "title.course", charts: false),
];

/// Who a navigation link is for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Shown {
    /// Everyone, in both modes.
    Always,
    /// In class mode only: served hidden, shown by `common.js` once `GET /api/v1/session`
    /// says so (the account link to everyone, the course link to staff).
    InClass(&'static str),
}

/// The navigation bar: address, label (in English), its message key and audience of each
/// link.
const NAV: &[(&str, &str, &str, Shown)] = &[
    ("/", "Runs", "nav.runs", Shown::Always),
    ("/simulate", "Simulate", "nav.simulate", Shown::Always),
    ("/upload", "Upload", "nav.upload", Shown::Always),
    ("/docs", "API", "nav.api", Shown::Always),
    ("/course", "Course", "nav.course", Shown::InClass("course")),
    (
        "/account",
        "Account",
        "nav.account",
        Shown::InClass("account"),
    ),
];

const LAYOUT: &str = include_str!("../../static/layout.html");
/// What a page with charts adds to its head.
const CHARTS_HEAD: &str = include_str!("../../static/charts.html");

const ASSETS: &[Asset] = &[
    asset!("/favicon.ico", "favicon.svg", SVG),
    asset!("/static/app.css", "app.css", CSS),
    asset!("/static/js/common.js", "js/common.js", JS),
    asset!("/static/js/charts.js", "js/charts.js", JS),
    asset!("/static/js/analysis.js", "js/analysis.js", JS),
    asset!("/static/js/runs.js", "js/runs.js", JS),
    asset!("/static/js/run.js", "js/run.js", JS),
    asset!("/static/js/compare.js", "js/compare.js", JS),
    asset!("/static/js/simulate.js", "js/simulate.js", JS),
    asset!("/static/js/upload.js", "js/upload.js", JS),
    asset!("/static/js/docs.js", "js/docs.js", JS),
    asset!("/static/js/login.js", "js/login.js", JS),
    asset!("/static/js/account.js", "js/account.js", JS),
    asset!("/static/js/course.js", "js/course.js", JS),
    asset!("/static/i18n/en.json", "i18n/en.json", JSON),
    asset!("/static/i18n/pt-BR.json", "i18n/pt-BR.json", JSON),
    asset!(
        "/static/vendor/uplot/uPlot.iife.min.js",
        "vendor/uplot/uPlot.iife.min.js",
        JS
    ),
    asset!(
        "/static/vendor/uplot/uPlot.min.css",
        "vendor/uplot/uPlot.min.css",
        CSS
    ),
    asset!("/static/vendor/uplot/LICENSE", "vendor/uplot/LICENSE", TEXT),
];

/// The page's HTML: the layout filled in, the body last so that nothing in it is taken
/// for a placeholder.
fn render(page: &Page) -> String {
    let nav: String = NAV
        .iter()
        .map(|(href, label, key, shown)| {
            let current = if *href == page.section {
                r#" aria-current="page""#
            } else {
                ""
            };
            let hidden = match shown {
                Shown::Always => String::new(),
                Shown::InClass(name) => format!(r#" data-nav="{name}" hidden"#),
            };
            format!(r#"<a href="{href}"{current}{hidden} data-i18n="{key}">{label}</a>"#)
        })
        .collect();
    LAYOUT
        .replace("{{title_key}}", page.title_key)
        .replace("{{title}}", page.title)
        .replace("{{charts}}", if page.charts { CHARTS_HEAD } else { "" })
        .replace("{{script}}", page.script)
        .replace("{{nav}}", &nav)
        .replace("{{body}}", page.body)
}

fn serve(media_type: &'static str, body: impl Into<Bytes>) -> Response {
    (
        StatusCode::OK,
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(media_type)),
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        ],
        body.into(),
    )
        .into_response()
}

/// Whether `path` is one of the pages or embedded assets (all public: what they show
/// comes from the API, which checks the caller).
#[must_use]
pub fn is_page(path: &str) -> bool {
    PAGES.iter().any(|p| p.path == path) || ASSETS.iter().any(|a| a.path == path)
}

/// Routes for every page and embedded asset; `/` is the runs list.
pub fn router() -> Router<AppState> {
    let mut router = Router::new();
    for page in PAGES {
        let html = Bytes::from(render(page));
        router = router.route(page.path, get(move || async move { serve(HTML, html) }));
    }
    for asset in ASSETS {
        router = router.route(
            asset.path,
            get(move || async move { serve(asset.media_type, asset.body) }),
        );
    }
    router
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_page_is_filled_in_and_its_script_is_served() {
        for page in PAGES {
            let html = render(page);
            assert!(!html.contains("{{"), "{} keeps a placeholder", page.path);
            assert_eq!(html.matches("<head>").count(), 1, "{}", page.path);
            assert!(
                ASSETS.iter().any(|a| a.path == page.script),
                "{} loads {}, which is not served",
                page.path,
                page.script
            );
        }
    }

    #[test]
    fn class_links_are_served_hidden_and_marked_for_common_js() {
        let login = PAGES.iter().find(|p| p.path == "/login").map(render);
        let login = login.expect("the sign-in page is served");
        assert!(login.contains(
            r#"<a href="/account" aria-current="page" data-nav="account" hidden data-i18n="nav.account">Account</a>"#
        ));
        assert!(login.contains(
            r#"<a href="/course" data-nav="course" hidden data-i18n="nav.course">Course</a>"#
        ));
        assert!(login.contains(r#"<a href="/upload" data-i18n="nav.upload">Upload</a>"#));
        for path in ["/account", "/account/password", "/course"] {
            assert!(is_page(path), "{path} is a page");
        }
    }

    #[test]
    fn both_message_catalogues_are_served_and_every_title_and_link_has_a_key() {
        for lang in ["en", "pt-BR"] {
            let path = format!("/static/i18n/{lang}.json");
            let asset = ASSETS.iter().find(|a| a.path == path);
            let asset = asset.unwrap_or_else(|| panic!("{path} is not served"));
            let catalogue: serde_json::Map<String, serde_json::Value> =
                serde_json::from_slice(asset.body).expect("a catalogue is a JSON object");
            let keys = PAGES.iter().map(|p| p.title_key);
            for key in keys.chain(NAV.iter().map(|(_, _, key, _)| *key)) {
                assert!(catalogue.contains_key(key), "{path} has no message {key}");
            }
        }
        let runs = PAGES.iter().find(|p| p.path == "/").map(render);
        assert!(
            runs.expect("the runs list is served")
                .contains(r#"<title data-i18n="title.runs">Runs · quartercar</title>"#)
        );
    }
}
