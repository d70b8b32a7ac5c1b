//! What the fuzz targets share: configurations that honour `PROPTEST_CASES`, a timer
//! that a busy machine can only slow down (never speed up), arbitrary JSON documents,
//! mutations of a valid document, and the checks every rejection must pass (a JSON
//! pointer that points into the body, a syntax position inside the text).

use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, RngSeed};
use quartercar::model::validation::ValidationError;
use quartercar::wire::JsonError;
use serde_json::{Map, Number, Value};
use std::time::{Duration, Instant};

/// The seed of the cases when `PROPTEST_RNG_SEED` names none: the same cases every run,
/// so that a verdict does not change from one CI run to the next. Explore others with
/// `PROPTEST_RNG_SEED=N` (and more cases with `PROPTEST_CASES`).
const SEED: u64 = 0x9a17_e5c0_2026;

/// A configuration of `cases` cases, unless `PROPTEST_CASES` says how many, from
/// [`SEED`] unless `PROPTEST_RNG_SEED` gives one. Failures are not written to files
/// beside the sources: a failure found becomes a plain `#[test]`.
pub fn config(cases: u32) -> Config {
    let default = Config::default();
    let cases = if std::env::var_os("PROPTEST_CASES").is_some() {
        default.cases
    } else {
        cases
    };
    let rng_seed = match default.rng_seed {
        RngSeed::Random => RngSeed::Fixed(SEED),
        given => given,
    };
    Config {
        cases,
        rng_seed,
        failure_persistence: None,
        ..default
    }
}

/// The shortest of `runs` timings of `f`: what `f` costs when nothing else interferes
/// (interference only ever adds time, so the minimum is the stable statistic).
pub fn fastest<T>(runs: usize, mut f: impl FnMut() -> T) -> Duration {
    (0..runs.max(1))
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(f());
            start.elapsed()
        })
        .min()
        .unwrap_or_default()
}

/// Whether `big` (the time of an input of `big_len` units) stays within `factor` times
/// the linear extrapolation of `small` (the time of `small_len` units), plus `allowance`.
pub fn linear(
    small: Duration,
    small_len: usize,
    big: Duration,
    big_len: usize,
    factor: f64,
    allowance: Duration,
) -> bool {
    let predicted = small.as_secs_f64() * big_len as f64 / small_len.max(1) as f64;
    big.as_secs_f64() <= factor * predicted + allowance.as_secs_f64()
}

/// Every field name of every request body, and a few that belong to none.
pub const KEYS: &[&str] = &[
    "name",
    "notes",
    "tags",
    "params",
    "m_s",
    "m_u",
    "k_s",
    "c_s",
    "k_t",
    "c_t",
    "f_c_s",
    "f_c_u",
    "lift_off",
    "bump_stop",
    "compression_m",
    "extension_m",
    "k_n_m",
    "excitation",
    "kind",
    "initial",
    "z_s",
    "z_u",
    "v_s",
    "v_u",
    "duration_s",
    "sample_rate_hz",
    "base",
    "vary",
    "metrics",
    "scale",
    "store_traces",
    "from",
    "to",
    "steps",
    "length_scale",
    "time_scaling",
    "mass_scale",
    "direction",
    "experiment",
    "channels",
    "model",
    "free",
    "bounds",
    "lift",
    "start",
    "offset",
    "offset_u",
    "t0",
    "z0",
    "compare_models",
    "runs",
    "channel",
    "reference",
    "align",
    "points",
    "f_min_hz",
    "f_max_hz",
    "target_f_hz",
    "target_zeta",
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
    "displacement_m",
    "from_height_m",
    "rest_height_m",
    "amplitude_m",
    "t0_s",
    "frequency_hz",
    "phase_deg",
    "lift_m",
    "f_start_hz",
    "f_end_hz",
    "sweep",
    "height_m",
    "length_m",
    "speed_m_s",
    "class",
    "seed",
    "t_s",
    "z_r_m",
    "username",
    "password",
    "link",
    "scopes",
    "expires_at",
    "results_release_at",
    "show_team_names",
    "team",
    "",
    "~",
    "a/b",
    "k_s~1",
    "K_S",
];

/// Strings a request may hold: every enum value of the wire, numbers and non-numbers
/// written as text, and awkward text.
pub const STRINGS: &[&str] = &[
    "none",
    "release",
    "step",
    "harmonic",
    "cam",
    "chirp",
    "bump",
    "road",
    "profile",
    "body",
    "bench",
    "linear",
    "log",
    "froude",
    "frequency",
    "to_full",
    "to_model",
    "auto",
    "free",
    "forced",
    "m",
    "cm",
    "mm",
    "A",
    "C",
    "H",
    "z_s",
    "z_u",
    "z_r",
    "t",
    "a_s",
    "travel",
    "body_f_hz",
    "body_zeta",
    "travel_rms_m",
    "a_s_wk_rms_m_s2",
    "lift_off_fraction",
    "k_s",
    "c_s",
    "offset",
    "offset_u",
    "t0",
    "z0",
    "student",
    "ta",
    "instructor",
    "runs:read runs:write",
    "2030-01-01T00:00:00Z",
    "NaN",
    "nan",
    "inf",
    "-Infinity",
    "1e400",
    "-0",
    "0",
    "1.6",
    "",
    " ",
    "\t",
    "~0~1/",
    "a:b",
    "é",
    "\u{feff}",
    "\0",
    "\u{10ffff}",
];

/// Numbers at and beyond every limit the wire checks, and the IEEE corner cases JSON can
/// carry.
pub const NUMBERS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    1.6,
    2.0,
    8.0,
    10.0,
    60.0,
    64.0,
    65.0,
    100.0,
    200.0,
    1000.0,
    1e4,
    1e5,
    100_001.0,
    1e6,
    1e9,
    1e12,
    1e13,
    2e9,
    4_294_967_296.0,
    1e20,
    1.797_693_134_862_315_7e308,
    -1.797_693_134_862_315_7e308,
    1e308,
    -1e308,
    1e-300,
    5e-324,
    -5e-324,
    f64::MIN_POSITIVE,
    1e-6,
    1e-7,
    1e-3,
    0.95,
    0.96,
    1.0 + f64::EPSILON,
];

/// A JSON number: arbitrary integers and finite doubles, or one of [`NUMBERS`].
pub fn number() -> impl Strategy<Value = Value> {
    prop_oneof![
        3 => prop::sample::select(NUMBERS).prop_map(float),
        1 => any::<i64>().prop_map(Value::from),
        1 => any::<u64>().prop_map(Value::from),
        1 => any::<f64>().prop_map(float),
        1 => (-1000i64..1000).prop_map(Value::from),
    ]
}

/// `v` as a JSON number; `null` for the non-finite values JSON cannot hold.
pub fn float(v: f64) -> Value {
    Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// A JSON string: one of [`STRINGS`], or arbitrary short text.
pub fn text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(STRINGS).prop_map(str::to_owned),
        1 => ".{0,12}",
        1 => (1usize..400).prop_map(|n| "x".repeat(n)),
    ]
}

/// An object key: mostly a field name of the wire.
pub fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::sample::select(KEYS).prop_map(str::to_owned),
        1 => ".{0,8}",
    ]
}

/// Any JSON document of bounded depth and size.
pub fn json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        number(),
        text().prop_map(Value::String),
    ];
    leaf.prop_recursive(5, 96, 8, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::vec((key(), inner), 0..8)
                .prop_map(|pairs| Value::Object(pairs.into_iter().collect())),
        ]
    })
}

/// A document nested `depth` levels deep in arrays or objects, around `inner`.
pub fn nested(depth: usize, objects: bool, inner: Value) -> Value {
    (0..depth).fold(inner, |v, _| {
        if objects {
            Value::Object(Map::from_iter([("excitation".to_string(), v)]))
        } else {
            Value::Array(vec![v])
        }
    })
}

/// One change to a document, at a node picked by `at` among all of its nodes.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Remove the node from its object or array.
    Remove(Index),
    /// Put another value in its place.
    Replace(Index, Value),
    /// Add a member to an object (or an element to an array).
    Insert(Index, String, Value),
    /// Repeat an array's first element until it has this many.
    Grow(Index, usize),
}

/// A mutation; `replacement` makes the values written in (extreme numbers, wrong types).
pub fn mutation() -> impl Strategy<Value = Mutation> {
    let replacement = prop_oneof![
        4 => number(),
        2 => text().prop_map(Value::String),
        1 => Just(Value::Null),
        1 => any::<bool>().prop_map(Value::Bool),
        1 => Just(Value::Array(Vec::new())),
        1 => Just(Value::Object(Map::new())),
        2 => json(),
    ];
    prop_oneof![
        2 => any::<Index>().prop_map(Mutation::Remove),
        5 => (any::<Index>(), replacement.clone()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        2 => (any::<Index>(), key(), replacement).prop_map(|(i, k, v)| Mutation::Insert(i, k, v)),
        1 => (any::<Index>(), prop_oneof![0usize..20, 2000usize..6000])
            .prop_map(|(i, n)| Mutation::Grow(i, n)),
    ]
}

/// The pointers of every node of `v`, root first.
fn pointers(v: &Value, at: &str, out: &mut Vec<String>) {
    out.push(at.to_string());
    match v {
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                pointers(item, &format!("{at}/{i}"), out);
            }
        }
        Value::Object(map) => {
            for (k, item) in map {
                let escaped = k.replace('~', "~0").replace('/', "~1");
                pointers(item, &format!("{at}/{escaped}"), out);
            }
        }
        _ => {}
    }
}

/// `pointer` split into its parent's pointer and its last (unescaped) token.
fn split_last(pointer: &str) -> Option<(&str, String)> {
    let at = pointer.rfind('/')?;
    let token = pointer[at + 1..].replace("~1", "/").replace("~0", "~");
    Some((&pointer[..at], token))
}

/// Applies `m` to `doc`.
pub fn apply(doc: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(doc, "", &mut all);
    let pick = |i: &Index| all[i.index(all.len())].clone();
    match m {
        Mutation::Remove(i) => {
            let target = pick(i);
            if let Some((parent, token)) = split_last(&target) {
                match doc.pointer_mut(parent) {
                    Some(Value::Object(map)) => {
                        map.remove(&token);
                    }
                    Some(Value::Array(items)) => {
                        if let Ok(n) = token.parse::<usize>() {
                            items.remove(n);
                        }
                    }
                    _ => {}
                }
            }
        }
        Mutation::Replace(i, v) => {
            if let Some(node) = doc.pointer_mut(&pick(i)) {
                *node = v.clone();
            }
        }
        Mutation::Insert(i, k, v) => match doc.pointer_mut(&pick(i)) {
            Some(Value::Object(map)) => {
                map.insert(k.clone(), v.clone());
            }
            Some(Value::Array(items)) => items.push(v.clone()),
            _ => {}
        },
        Mutation::Grow(i, n) => {
            if let Some(Value::Array(items)) = doc.pointer_mut(&pick(i))
                && let Some(first) = items.first().cloned()
            {
                items.resize(*n, first);
            }
        }
    }
}

/// `example` changed by 1 to 4 mutations.
pub fn mutated(examples: Vec<Value>) -> impl Strategy<Value = Value> {
    (
        prop::sample::select(examples),
        prop::collection::vec(mutation(), 1..5),
    )
        .prop_map(|(mut doc, ms)| {
            for m in &ms {
                apply(&mut doc, m);
            }
            doc
        })
}

/// The bytes of a request body, shown as text when a case fails.
#[derive(Clone)]
pub struct Body(pub Vec<u8>);

impl std::fmt::Debug for Body {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", String::from_utf8_lossy(&self.0))
    }
}

impl std::ops::Deref for Body {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        &self.0
    }
}

/// A body to send: an arbitrary document, a mutated example, or an example whose text was
/// damaged (a number JSON cannot hold, a truncation, a stray byte).
pub fn body(examples: Vec<Value>) -> impl Strategy<Value = Body> {
    let text_of = |v: Value| serde_json::to_vec(&v).expect("a Value always serialises");
    prop_oneof![
        2 => json().prop_map(move |v| Body(text_of(v))),
        5 => mutated(examples.clone()).prop_map(move |v| Body(text_of(v))),
        1 => (prop::sample::select(examples), any::<Index>(), prop::sample::select(DAMAGE))
            .prop_map(move |(doc, at, damage)| Body(damaged(&text_of(doc), at, damage))),
    ]
}

/// Text put into a body's text to break it.
const DAMAGE: &[&str] = &[
    "1e400",
    "-1e400",
    "NaN",
    "Infinity",
    "-",
    "00",
    "1.",
    ".5",
    "\"",
    "}",
    "]",
    ",",
    "\\u",
    "\\ud800\"",
    "\u{0}",
    "\u{feff}",
    "/*",
    "18446744073709551616",
    "-9223372036854775809",
];

/// `doc` with `damage` written over a number literal after `at` (or anywhere, when the
/// document has no number there).
fn damaged(doc: &[u8], at: Index, damage: &str) -> Vec<u8> {
    let from = at.index(doc.len().max(1));
    let start = doc[from.min(doc.len())..]
        .iter()
        .position(|b| b.is_ascii_digit())
        .map_or(from, |p| from + p);
    let end = doc[start.min(doc.len())..]
        .iter()
        .position(|b| !(b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'-' | b'+')))
        .map_or(doc.len(), |p| start + p);
    let mut out = doc[..start.min(doc.len())].to_vec();
    out.extend_from_slice(damage.as_bytes());
    out.extend_from_slice(&doc[end.min(doc.len())..]);
    out
}

/// Whether `pointer` names a node of `doc` or a member its parent could hold: every
/// pointer of a rejection must lead into the body that was sent.
pub fn points_into(doc: &Value, pointer: &str) -> bool {
    if pointer.is_empty() || doc.pointer(pointer).is_some() {
        return true;
    }
    split_last(pointer)
        .is_some_and(|(parent, _)| parent.is_empty() || doc.pointer(parent).is_some())
}

/// The checks of a refusal to read `body` (the document `doc`, when the text is JSON) as
/// JSON of the expected shape.
pub fn check_json_error(body: &[u8], doc: Option<&Value>, e: &JsonError) {
    match e {
        JsonError::Syntax { line, column, .. } => {
            let lines: Vec<&[u8]> = body.split(|&b| b == b'\n').collect();
            assert!(
                (1..=lines.len()).contains(line),
                "syntax error at line {line} of a {}-line body",
                lines.len()
            );
            assert!(
                *column <= lines[line - 1].len() + 1,
                "syntax error at column {column} of a line of {} bytes",
                lines[line - 1].len()
            );
        }
        JsonError::Data { pointer, message } => {
            assert!(!message.is_empty());
            assert!(
                pointer.is_empty() || pointer.starts_with('/'),
                "{pointer:?}"
            );
            // A shape error can come before a syntax error further on: then there is no
            // document to look the pointer up in.
            if let Some(doc) = doc {
                assert!(
                    points_into(doc, pointer),
                    "pointer {pointer:?} of {message:?} is not in the body"
                );
            }
        }
    }
}

/// The checks of a validation refusal of the document `doc`.
pub fn check_invalid(doc: &Value, e: &ValidationError) {
    assert!(!e.errors.is_empty(), "a validation error without fields");
    for f in &e.errors {
        assert!(!f.message.is_empty(), "an empty message at {}", f.pointer);
        assert!(
            points_into(doc, &f.pointer),
            "pointer {:?} ({}) is not in the body {doc}",
            f.pointer,
            f.message
        );
    }
}
