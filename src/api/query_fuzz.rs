//! Property-based fuzzing of the query strings the API reads by hand with
//! `form_urlencoded` (the runs list, the fits and sweeps lists, the aggregate selection,
//! the `format` and `decimal` of the class tables and the roster),
//! which are private to their modules; the queries read through axum's `Query` are fuzzed
//! in `tests/core/fuzz/queries.rs`.
//!
//! Nothing may panic; a refusal names the parameter at fault (one of the query's names,
//! or `query` for the query as a whole); what is accepted is within the documented
//! bounds. `PROPTEST_CASES` replaces the case count.

use super::aggregates::selection;
use super::class::{csv_query, decimal_query};
use super::error::ApiError;
use super::runs::{CSV_LIMIT, MAX_FILTERS, MAX_LIMIT, parse_list_query};
use super::studies::parse_study_query;
use crate::service::aggregates::{MAX_AGGREGATED_RUNS, Selection};
use proptest::prelude::*;
use proptest::test_runner::Config;

fn config(cases: u32) -> Config {
    let default = Config::default();
    Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            default.cases
        } else {
            cases
        },
        failure_persistence: None,
        ..default
    }
}

const NAMES: &[&str] = &[
    "kind", "name", "tag", "limit", "cursor", "param", "order", "format", "decimal", "status",
    "runs", "before", "", "x",
];

const VALUES: &[&str] = &[
    "",
    "simulation",
    "experiment",
    "a:b",
    "a:",
    ":b",
    "nocolon",
    "k:v:w",
    "0",
    "1",
    "500",
    "501",
    "10000",
    "10001",
    "-1",
    "9223372036854775808",
    "1e3",
    "s1",
    "s0",
    "s-1",
    "sff",
    "s7fffffffffffffff",
    "s8000000000000000",
    "x",
    "k_s:100:300",
    "c_s::10",
    "m_s::",
    "k_s:1e400:2",
    "k_s:NaN:",
    "k_s:1:2:3",
    "z0:1:2",
    "newest",
    "oldest",
    "json",
    "csv",
    "point",
    "comma",
    "queued",
    "running",
    "succeeded",
    "failed",
    "cancelled",
    "a,b",
    ",,",
    " a , b ",
];

fn query() -> impl Strategy<Value = String> {
    let name = prop_oneof![
        6 => prop::sample::select(NAMES).prop_map(str::to_owned),
        1 => ".{0,6}",
    ];
    let value = prop_oneof![
        6 => prop::sample::select(VALUES).prop_map(str::to_owned),
        1 => ".{0,16}",
        1 => (1usize..400).prop_map(|n| (0..n).map(|i| format!("r{i}")).collect::<Vec<_>>().join(",")),
    ];
    prop::collection::vec((name, value), 0..40).prop_map(|pairs| {
        let mut s = form_urlencoded::Serializer::new(String::new());
        for (k, v) in &pairs {
            s.append_pair(k, v);
        }
        s.finish()
    })
}

/// The names in `q`, decoded as the parsers decode them.
fn names(q: &str) -> Vec<String> {
    form_urlencoded::parse(q.as_bytes())
        .map(|(k, _)| k.into_owned())
        .collect()
}

/// A refusal names one of the query's parameters, one the route requires, or the query
/// itself.
fn refused(q: &str, required: &[&str], e: &ApiError) -> Result<(), TestCaseError> {
    prop_assert_eq!(e.code, "invalid_parameters");
    let parameter = e.extra.get("parameter").and_then(|p| p.as_str());
    prop_assert!(
        parameter.is_some_and(|p| p == "query"
            || required.contains(&p)
            || names(q).iter().any(|n| n == p)),
        "parameter {:?} of {:?} is not in {:?}",
        parameter,
        e.detail,
        q
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn runs_list_queries(q in query()) {
        match parse_list_query(Some(&q)) {
            Ok(r) => {
                let f = &r.filter;
                prop_assert!(f.limit >= 1 && f.limit <= MAX_LIMIT.max(CSV_LIMIT));
                prop_assert!(f.tags.len() <= MAX_FILTERS && f.param_ranges.len() <= MAX_FILTERS);
                for (_, lo, hi) in &f.param_ranges {
                    prop_assert!(lo.is_none_or(f64::is_finite) && hi.is_none_or(f64::is_finite));
                }
                prop_assert!(f.before_seq.is_none_or(|s| s > 0));
                prop_assert!(f.name.as_ref().is_none_or(|n| !n.is_empty()));
            }
            Err(e) => refused(&q, &[], &e)?,
        }
    }

    #[test]
    fn study_list_queries(q in query()) {
        match parse_study_query(Some(&q)) {
            Ok(f) => {
                prop_assert!((1..=MAX_LIMIT).contains(&f.limit));
                prop_assert!(f.before_seq.is_none_or(|s| s > 0));
            }
            Err(e) => refused(&q, &[], &e)?,
        }
    }

    #[test]
    fn aggregate_selections(q in query()) {
        match selection(Some(&q)) {
            Ok(Selection::Runs(ids)) => {
                prop_assert!((1..=MAX_AGGREGATED_RUNS).contains(&ids.len()));
                for id in &ids {
                    let id = id.as_str();
                    prop_assert!(!id.is_empty() && !id.contains(',') && id.trim() == id);
                }
            }
            Ok(Selection::Tags(tags)) => {
                prop_assert!((1..=MAX_FILTERS).contains(&tags.len()));
                prop_assert!(tags.iter().all(|(k, _)| !k.contains(':')));
            }
            // Neither `runs` nor `tag` given: the answer names `runs`.
            Err(e) => refused(&q, &["runs"], &e)?,
        }
    }
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn class_table_and_roster_format_queries(q in query()) {
        match csv_query(Some(&q)) {
            Ok(_) => prop_assert!(names(&q).iter().all(|n| n == "format" || n == "decimal")),
            Err(e) => refused(&q, &[], &e)?,
        }
        match decimal_query(Some(&q)) {
            Ok(_) => prop_assert!(names(&q).iter().all(|n| n == "decimal")),
            Err(e) => refused(&q, &[], &e)?,
        }
    }
}
