//! The roster CSV of `POST /courses/{id}/roster` (`username,name,team,role`), read by
//! `parse_roster`, under arbitrary text and near-valid rosters: quoted cells with commas
//! and doubled quotes, unclosed quotes, byte-order marks, CRLF, blank lines, usernames
//! repeated in another case, staff given a team, missing and extra cells.
//!
//! A refusal names a line of the file; an accepted roster holds valid, distinct people
//! on the lines they were read from. Its cost is linear: a roster of 32 times the people
//! costs about 32 times as much, and what it allocates is bounded by its size.

use super::support::{config, fastest, linear};
use crate::alloc::allocated_by;
use proptest::prelude::*;
use quartercar::access::Role;
use quartercar::access::roster::{check_username, parse_roster};
use std::time::Duration;

/// Lines of the text as the parser counts them.
fn line_count(text: &str) -> usize {
    text.trim_start_matches('\u{feff}').lines().count()
}

fn check(text: &str) {
    match parse_roster(text) {
        Ok(people) => {
            assert!(!people.is_empty());
            let lines = line_count(text);
            let mut seen = std::collections::HashSet::new();
            let mut previous = 1;
            for (line, p) in &people {
                assert!(*line > previous && *line <= lines, "line {line} of {lines}");
                previous = *line;
                check_username(&p.username).expect("a valid username");
                assert!(
                    seen.insert(p.username.to_lowercase()),
                    "{} twice",
                    p.username
                );
                assert!(!p.name.trim().is_empty());
                assert!(!p.role.is_staff() || p.team.is_none(), "{p:?}");
                assert_eq!(Role::parse(p.role.name()), Some(p.role));
                assert!(
                    p.team
                        .as_ref()
                        .is_none_or(|t| !t.is_empty() && t.trim() == t)
                );
            }
        }
        Err(e) => {
            let lines = line_count(text).max(1);
            assert!(
                (1..=lines).contains(&e.line),
                "line {} of {lines}: {}",
                e.line,
                e.message
            );
            assert!(!e.message.is_empty());
        }
    }
}

const USERNAMES: &[&str] = &[
    "ana",
    "ANA",
    "bo",
    "c.d",
    "e_f",
    "g-h",
    "1x",
    "_x",
    ".x",
    "x y",
    "é",
    "",
    "a,b",
    "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
    "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
];
const NAMES: &[&str] = &[
    "Ana P.",
    "\"Ana, P.\"",
    "\"Say \"\"hi\"\"\"",
    "\"open",
    "",
    " ",
    "Bo",
];
const TEAMS: &[&str] = &["A", "", " B ", "\"A,B\""];
const ROLES: &[&str] = &[
    "student",
    "STUDENT",
    "ta",
    "TA",
    "instructor",
    "boss",
    "",
    "admin",
];
const HEADERS: &[&str] = &[
    "username,name,team,role",
    "Username,Name,Team,Role",
    "\u{feff}username,name,team,role",
    "username,name,team",
    "username;name;team;role",
    "\"username\",\"name\",\"team\",\"role\"",
];

fn roster() -> impl Strategy<Value = String> {
    let cell = |pool: &'static [&'static str]| prop::sample::select(pool);
    let line = prop_oneof![
        8 => (cell(USERNAMES), cell(NAMES), cell(TEAMS), cell(ROLES))
            .prop_map(|(u, n, t, r)| format!("{u},{n},{t},{r}")),
        1 => Just(String::new()),
        1 => Just("   ".to_string()),
        1 => (cell(USERNAMES), cell(NAMES)).prop_map(|(u, n)| format!("{u},{n}")),
        1 => (cell(USERNAMES), cell(NAMES), cell(TEAMS), cell(ROLES))
            .prop_map(|(u, n, t, r)| format!("{u},{n},{t},{r},extra")),
    ];
    (
        cell(HEADERS),
        prop::collection::vec(line, 0..12),
        prop::sample::select(vec!["\n", "\r\n", "\r"]),
    )
        .prop_map(|(h, lines, eol)| {
            std::iter::once(h.to_string())
                .chain(lines)
                .collect::<Vec<_>>()
                .join(eol)
        })
}

/// A valid roster of `n` distinct people.
fn people(n: usize, quoted: bool) -> String {
    let mut text = String::from("username,name,team,role\n");
    for i in 0..n {
        let name = if quoted {
            format!("\"Student {i}, \"\"the\"\" {i}\"")
        } else {
            format!("Student {i}")
        };
        text.push_str(&format!("s{i},{name},T{},student\n", i % 7));
    }
    text
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn arbitrary_text_is_read_or_refused_at_a_line(text in ".{0,200}") {
        check(&text);
    }

    #[test]
    fn near_valid_rosters_are_read_or_refused_at_a_line(text in roster()) {
        check(&text);
        let (_, allocated) = allocated_by(|| parse_roster(&text));
        prop_assert!(allocated <= 64 * text.len() + (1 << 14), "{allocated} bytes for {}", text.len());
    }
}

proptest! {
    #![proptest_config(config(12))]

    #[test]
    fn a_roster_32_times_as_long_costs_about_32_times_as_much(n in 4usize..40, quoted in any::<bool>()) {
        let (small, big) = (people(n, quoted), people(32 * n, quoted));
        let t_small = fastest(7, || parse_roster(&small));
        let t_big = fastest(3, || parse_roster(&big));
        prop_assert!(parse_roster(&big).is_ok_and(|r| r.len() == 32 * n));
        prop_assert!(
            linear(t_small, small.len(), t_big, big.len(), 5.0, Duration::from_millis(15)),
            "{t_small:?} for {} bytes, {t_big:?} for {} bytes", small.len(), big.len()
        );
    }
}

#[test]
fn a_line_of_many_cells_is_refused_at_its_line() {
    let text = format!(
        "username,name,team,role\nana,Ana,A,student\n{}\n",
        ",".repeat(100_000)
    );
    let (result, allocated) = allocated_by(|| parse_roster(&text));
    let e = result.unwrap_err();
    assert_eq!(e.line, 3);
    assert!(e.message.starts_with("100001 cells"), "{}", e.message);
    assert!(allocated <= 64 * text.len(), "{allocated} bytes");
}
