//! Query strings read without a database, as their handlers read them: `GET /compare`
//! and the compare plots (runs, channel, reference, points, plot size), `?wait=` of the
//! job routes, the queries of the run, spectrum and sweep downloads, and the metadata of a
//! raw upload given as query parameters (`name`, `tag=KEY:VALUE`, `m_s`, `units`, …).
//!
//! A query is generated as name/value pairs over each route's parameter names with values
//! at and beyond every limit, percent-encoded as a browser would. Nothing may panic; a
//! refusal names a parameter of the route; what is accepted is within the documented
//! bounds.

use super::bodies::check_metadata;
use super::support::config;
use axum::extract::Query;
use axum::http::Uri;
use proptest::prelude::*;
use quartercar::api::plots::{ComparePlotQuery, RunPlotQuery};
use quartercar::api::runs::SamplesQuery;
use quartercar::api::simulations::{MAX_WAIT_S, WaitQuery, parse_wait};
use quartercar::api::spectrum::SpectrumQuery;
use quartercar::api::sweeps::SweepQuery;
use quartercar::service::plots::plot_size;
use quartercar::wire::compare::{
    CompareQuery, CompareRequest, CompareSpec, MAX_POINTS as MAX_COMPARE_POINTS, MAX_RUNS,
};
use quartercar::wire::experiment::metadata_from_fields;
use quartercar::wire::{JsonError, WireError};
use serde::de::DeserializeOwned;

/// Every parameter name of the routes above, and some no route has.
const NAMES: &[&str] = &[
    "runs",
    "channel",
    "reference",
    "align",
    "points",
    "domain",
    "residuals",
    "width",
    "height",
    "wait",
    "channels",
    "format",
    "decimal",
    "name",
    "notes",
    "tag",
    "tags",
    "test",
    "rpm",
    "lobes",
    "load_kg",
    "fps",
    "units",
    "tracks",
    "sprung",
    "unsprung",
    "copy",
    "force",
    "filename",
    "params",
    "metadata",
    "m_s",
    "m_u",
    "k_s",
    "c_s",
    "k_t",
    "c_t",
    "f_c_s",
    "lift_off",
    "bump_stop",
    "",
    "RUNS",
    "x",
];

/// Values at and beyond the limits, of the wrong type, or awkward to decode.
const VALUES: &[&str] = &[
    "",
    " ",
    "a,b",
    "a,b,c,d,e,f,g,h",
    "a,b,c,d,e,f,g,h,i",
    "a,,b",
    ",",
    "a, a",
    "z_s",
    "z_u",
    "z_r",
    "t",
    "travel",
    "a_s",
    "auto",
    "none",
    "time",
    "frequency",
    "true",
    "false",
    "1",
    "0",
    "yes",
    "on",
    "2",
    "9",
    "10",
    "100000",
    "100001",
    "199",
    "200",
    "4000",
    "4001",
    "-1",
    "60",
    "60.000001",
    "0.5",
    "-0",
    "1e400",
    "NaN",
    "inf",
    "4294967296",
    "18446744073709551616",
    "json",
    "csv",
    "point",
    "comma",
    "m",
    "cm",
    "mm",
    "free",
    "forced",
    "group:3",
    "nocolon",
    ":",
    "k:v:w",
    "{\"z_s\": 0.01}",
    "{}",
    "[1]",
    "{",
    "{\"sprung\": \"body\"}",
    "mass A",
    "é",
    "\u{0}",
    "%ZZ",
];

fn pairs() -> impl Strategy<Value = Vec<(String, String)>> {
    let name = prop_oneof![
        6 => prop::sample::select(NAMES).prop_map(str::to_owned),
        1 => ".{0,6}",
    ];
    let value = prop_oneof![
        6 => prop::sample::select(VALUES).prop_map(str::to_owned),
        1 => ".{0,16}",
        1 => (2usize..2000).prop_map(|n| (0..n).map(|i| format!("r{i}")).collect::<Vec<_>>().join(",")),
    ];
    prop::collection::vec((name, value), 0..12)
}

/// The pairs as a query string, percent-encoded.
fn query(pairs: &[(String, String)]) -> String {
    let mut s = form_urlencoded::Serializer::new(String::new());
    for (k, v) in pairs {
        s.append_pair(k, v);
    }
    s.finish()
}

/// The query read into `T` as axum reads it; a refusal is axum's, without a pointer.
fn read<T: DeserializeOwned>(q: &str) -> Option<T> {
    let uri = match format!("/api/v1/x?{q}").parse::<Uri>() {
        Ok(uri) => uri,
        // Past 64 kB no request line reaches a handler.
        Err(e) => {
            assert!(q.len() > 60_000, "an encoded query is a URI: {e}");
            return None;
        }
    };
    Query::<T>::try_from_uri(&uri).ok().map(|q| q.0)
}

const COMPARE_PARAMETERS: [&str; 5] = ["runs", "channel", "reference", "align", "points"];

fn compare(q: CompareQuery) {
    match CompareRequest::try_from(q).and_then(CompareSpec::try_from) {
        Ok(s) => {
            assert!((2..=MAX_RUNS).contains(&s.runs.len()));
            assert!(s.reference < s.runs.len());
            assert!((10..=MAX_COMPARE_POINTS).contains(&s.points));
            assert!(s.runs.iter().all(|r| !r.as_str().contains(',')));
        }
        Err(WireError::Parameter { parameter, .. }) => {
            assert!(COMPARE_PARAMETERS.contains(&parameter), "{parameter}");
        }
        Err(e) => panic!("a compare query refused without a parameter: {e}"),
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn compare_queries(p in pairs()) {
        let q = query(&p);
        if let Some(cq) = read::<CompareQuery>(&q) {
            compare(cq);
        }
        if let Some(pq) = read::<ComparePlotQuery>(&q) {
            match plot_size(pq.width, pq.height) {
                Ok((w, h)) => prop_assert!((200..=4000).contains(&w) && (200..=4000).contains(&h)),
                Err(e) => prop_assert!(["width", "height"].iter().any(|n| e.to_string().contains(n)), "{e}"),
            }
            compare(CompareQuery {
                runs: pq.runs,
                channel: pq.channel,
                reference: pq.reference,
                align: pq.align,
                points: pq.points,
            });
        }
        let _ = read::<RunPlotQuery>(&q);
    }

    #[test]
    fn wait_and_download_queries(p in pairs()) {
        let q = query(&p);
        if let Some(w) = read::<WaitQuery>(&q) {
            match parse_wait(w.wait) {
                Ok(Some(d)) => prop_assert!(d.as_secs_f64() > 0.0 && d.as_secs_f64() <= MAX_WAIT_S),
                Ok(None) => prop_assert!(w.wait.is_none_or(|v| v == 0.0)),
                Err(_) => prop_assert!(w.wait.is_some_and(|v| !(0.0..=MAX_WAIT_S).contains(&v))),
            }
        }
        let _ = read::<SamplesQuery>(&q);
        let _ = read::<SpectrumQuery>(&q);
        let _ = read::<SweepQuery>(&q);
    }

    #[test]
    fn upload_metadata_as_query_parameters(p in pairs()) {
        // What `POST /experiments` does with the query of a raw upload (and with the plain
        // fields of a multipart one).
        let q = query(&p);
        let fields: Vec<(String, String)> = form_urlencoded::parse(q.as_bytes())
            .map(|(k, v)| (k.into_owned(), v.into_owned()))
            .collect();
        match metadata_from_fields(&fields) {
            Ok(m) => check_metadata(m, None),
            Err(WireError::Parameter { parameter, .. }) => {
                prop_assert!(fields.iter().any(|(k, _)| k == parameter)
                    || ["copy", "force", "tag", "tracks", "params", "bump_stop"].contains(&parameter), "{}", parameter);
            }
            Err(WireError::Json(JsonError::Data { pointer, .. })) => {
                // The pointer names a field of the metadata, given by one of the pairs.
                let first = pointer.trim_start_matches('/').split('/').next().unwrap_or("");
                let first = first.replace("~1", "/").replace("~0", "~");
                let first = first.as_str();
                let nested = ["tags", "tracks", "params", "metadata"];
                // Or a field of the document a `metadata` pair holds, into which the
                // other pairs are merged.
                let in_document = fields.iter().filter(|(k, _)| k == "metadata").any(|(_, v)| {
                    serde_json::from_str::<serde_json::Value>(v)
                        .is_ok_and(|d| d.get(first).is_some())
                });
                prop_assert!(first.is_empty() || fields.iter().any(|(k, _)| k == first)
                    || nested.contains(&first) || in_document, "{}", pointer);
            }
            Err(_) => {}
        }
    }
}

/// Found by `upload_metadata_as_query_parameters`: a field of the document in the
/// `metadata` pair that the metadata has no place for is refused at its pointer inside
/// that document.
#[test]
fn an_unknown_field_inside_the_metadata_pair_is_refused_at_its_pointer() {
    let fields = vec![("metadata".to_string(), r#"{"z_s": 0.01}"#.to_string())];
    match metadata_from_fields(&fields) {
        Err(WireError::Json(JsonError::Data { pointer, .. })) => assert_eq!(pointer, "/z_s"),
        other => panic!("{other:?}"),
    }
}
