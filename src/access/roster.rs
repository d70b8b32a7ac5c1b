//! A course roster as CSV (`username,name,team,role`): read and checked whole before
//! anything is stored, so a bad line refuses the file and names its line.
//!
//! Cells are comma-separated; `"` quotes a cell (`""` inside is one quote); cells are
//! trimmed; a byte-order mark and blank lines are ignored; the header is case-insensitive.
//! Lines are numbered from 1, the header.

use super::Role;
use std::collections::HashMap;

/// Most characters of a username.
pub const MAX_USERNAME: usize = 64;

/// One person of a roster.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosterLine {
    pub username: String,
    pub name: String,
    /// A student's team (staff have none).
    pub team: Option<String>,
    pub role: Role,
}

/// Why a roster was refused: the line at fault (1 is the header) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct RosterError {
    pub line: usize,
    pub message: String,
}

/// A username: 1–64 of `A-Z a-z 0-9 . _ -`, starting with a letter or digit.
///
/// # Errors
/// What is wrong with it.
pub fn check_username(username: &str) -> Result<(), String> {
    let ok = !username.is_empty()
        && username.len() <= MAX_USERNAME
        && username.starts_with(|c: char| c.is_ascii_alphanumeric())
        && username
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "username {username:?}: 1 to {MAX_USERNAME} letters, digits, '.', '_' or '-', \
             starting with a letter or digit"
        ))
    }
}

/// A roster line's username, name and team against its role.
///
/// # Errors
/// What is wrong with it.
pub fn check_line(line: &RosterLine) -> Result<(), String> {
    check_username(&line.username)?;
    if line.name.trim().is_empty() {
        return Err(format!("{}: the name is empty", line.username));
    }
    if line.role.is_staff() && line.team.is_some() {
        return Err(format!(
            "{}: a {} belongs to no team",
            line.username,
            line.role.name()
        ));
    }
    Ok(())
}

/// The cells of one CSV line.
fn cells(line: &str) -> Result<Vec<String>, String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        let Some(cell) = cells.last_mut() else {
            break;
        };
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            ('"', true) => quoted = false,
            ('"', false) if cell.is_empty() => quoted = true,
            (',', false) => cells.push(String::new()),
            _ => cell.push(c),
        }
    }
    if quoted {
        return Err("a quote is not closed".into());
    }
    Ok(cells.into_iter().map(|c| c.trim().to_string()).collect())
}

fn line(text: &str) -> Result<RosterLine, String> {
    let [username, name, team, role] = <[String; 4]>::try_from(cells(text)?)
        .map_err(|c| format!("{} cells, not 4 (username,name,team,role)", c.len()))?;
    let role = Role::parse(&role.to_ascii_lowercase())
        .ok_or_else(|| format!("role {role:?}: one of student, ta, instructor"))?;
    let line = RosterLine {
        username,
        name,
        team: Some(team).filter(|t| !t.is_empty()),
        role,
    };
    check_line(&line)?;
    Ok(line)
}

/// Every person of a roster with the number of their line, or the first line at fault.
///
/// # Errors
/// A missing or wrong header, a line that is not four valid cells, or a username given
/// twice (in any case).
pub fn parse_roster(text: &str) -> Result<Vec<(usize, RosterLine)>, RosterError> {
    let mut lines = text.trim_start_matches('\u{feff}').lines().enumerate();
    let header = lines
        .next()
        .map(|(_, l)| cells(l))
        .transpose()
        .map_err(|message| RosterError { line: 1, message })?;
    let expected = ["username", "name", "team", "role"];
    let header_ok = header.is_some_and(|h| {
        h.len() == expected.len()
            && h.iter()
                .zip(expected)
                .all(|(cell, want)| cell.eq_ignore_ascii_case(want))
    });
    if !header_ok {
        return Err(RosterError {
            line: 1,
            message: "the header is `username,name,team,role`".into(),
        });
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut roster = Vec::new();
    for (i, text) in lines {
        let number = i + 1;
        if text.trim().is_empty() {
            continue;
        }
        let at = |message| RosterError {
            line: number,
            message,
        };
        let person = line(text).map_err(at)?;
        if let Some(first) = seen.insert(person.username.to_lowercase(), number) {
            return Err(at(format!("{} is on line {first} too", person.username)));
        }
        roster.push((number, person));
    }
    if roster.is_empty() {
        return Err(RosterError {
            line: 1,
            message: "the roster names no one".into(),
        });
    }
    Ok(roster)
}

/// The set-password links handed out for a roster, as CSV in `format`:
/// `username,name,team,link`, every cell defused for spreadsheets (an empty link: the
/// person already had a password).
#[must_use]
pub fn links_csv<'a>(
    rows: impl IntoIterator<Item = [&'a str; 4]>,
    format: crate::export::CsvFormat,
) -> String {
    let mut csv = crate::export::CsvWriter::new(format);
    csv.text_row(["username", "name", "team", "link"]);
    for row in rows {
        csv.text_row(row);
    }
    csv.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_roster_parses_or_names_its_first_bad_line() {
        let roster = parse_roster(
            "\u{feff}Username,Name,Team,Role\nana,\"Ana, P.\",A,student\n\nbo,Bo,,TA\n",
        )
        .expect("valid");
        assert_eq!(roster.len(), 2);
        assert_eq!(
            (roster[0].0, roster[1].0),
            (2, 4),
            "line numbers, blank lines counted"
        );
        let (ana, bo) = (&roster[0].1, &roster[1].1);
        assert_eq!(ana.name, "Ana, P.");
        assert_eq!(ana.team.as_deref(), Some("A"));
        assert_eq!(bo.role, Role::Ta);
        assert_eq!(bo.team, None);
        let bad = |text: &str| parse_roster(text).expect_err("refused");
        assert_eq!(bad("user,name\n").line, 1);
        assert_eq!(bad("username,name,team,role\n").line, 1, "no one");
        assert_eq!(
            bad("username,name,team,role\nana,Ana,A,student\nbo,Bo,A,boss\n").line,
            3
        );
        let twice = bad("username,name,team,role\nana,Ana,A,student\nANA,Ana,B,student\n");
        assert_eq!(twice.to_string(), "line 3: ANA is on line 2 too");
        assert_eq!(bad("username,name,team,role\nana,Ana,A\n").line, 2);
        assert_eq!(bad("username,name,team,role\nx y,Ana,A,student\n").line, 2);
        assert!(
            bad("username,name,team,role\nta1,T,A,ta\n")
                .message
                .contains("no team")
        );
        assert_eq!(
            bad("username,name,team,role\nana,\"Ana,A,student\n").line,
            2
        );
    }

    #[test]
    fn links_are_written_with_text_defused() {
        use crate::export::CsvFormat;
        let rows = [
            ["ana", "=cmd()", "A", "/x?link=s"],
            ["bo", "Bo; B.", "", ""],
        ];
        let csv = links_csv(rows, CsvFormat::DecimalPoint);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "username,name,team,link");
        assert!(!lines[1].contains(",=cmd"), "{}", lines[1]);
        assert_eq!(lines[2], "bo,Bo; B.,,");
        assert_eq!(lines.len(), 3);
        let csv = links_csv(rows, CsvFormat::DecimalComma);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "username;name;team;link");
        assert_eq!(lines[1], "ana;'=cmd();A;/x?link=s");
        assert_eq!(lines[2], "bo;\"Bo; B.\";;");
    }
}
