//! `quartercar admin import-roster`: a CSV roster (`username,name,team,role`) checked line
//! by line before anything is stored, then enrolled in one transaction, with the
//! set-password links written as CSV (`username,name,team,link`).

use super::admin::{Admin, LINK_LIFETIME};
use crate::access::Role;
use crate::auth::Secret;
use crate::export::csv_text_cell;
use crate::store::NewMember;
use anyhow::{Context, bail};
use std::collections::HashMap;
use std::path::Path;

/// Most characters of a username.
const MAX_USERNAME: usize = 64;

/// One person of a roster.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Line {
    pub username: String,
    pub name: String,
    pub team: Option<String>,
    pub role: Role,
}

impl Line {
    pub(super) fn member<'a>(&'a self, link_hash: &'a str) -> NewMember<'a> {
        NewMember {
            username: &self.username,
            display_name: &self.name,
            role: self.role,
            team: self.team.as_deref(),
            link_hash,
            link_lifetime: LINK_LIFETIME,
        }
    }
}

/// A username: 1–64 of `A-Z a-z 0-9 . _ -`, starting with a letter or digit.
pub(super) fn check_username(username: &str) -> anyhow::Result<()> {
    let ok = !username.is_empty()
        && username.len() <= MAX_USERNAME
        && username.starts_with(|c: char| c.is_ascii_alphanumeric())
        && username
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if !ok {
        bail!(
            "username {username:?}: 1 to {MAX_USERNAME} letters, digits, '.', '_' or '-', \
             starting with a letter or digit"
        );
    }
    Ok(())
}

pub(super) fn check_line(line: &Line) -> anyhow::Result<()> {
    check_username(&line.username)?;
    if line.name.trim().is_empty() {
        bail!("{}: the name is empty", line.username);
    }
    if line.role.is_staff() && line.team.is_some() {
        bail!(
            "{}: a {} belongs to no team",
            line.username,
            line.role.name()
        );
    }
    Ok(())
}

/// The cells of one CSV line: comma-separated, `"` quotes a cell (`""` is a quote).
fn cells(line: &str) -> anyhow::Result<Vec<String>> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        let cell = cells.last_mut().expect("one cell at least");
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
        bail!("a quote is not closed");
    }
    Ok(cells.into_iter().map(|c| c.trim().to_string()).collect())
}

/// Every line of a roster, or the first line at fault (numbered from 1, the header).
pub(super) fn parse(text: &str) -> anyhow::Result<Vec<Line>> {
    let mut lines = text.trim_start_matches('\u{feff}').lines().enumerate();
    let header = lines.next().map(|(_, l)| cells(l)).transpose()?;
    if header
        .as_deref()
        .map(|h| h.iter().map(|c| c.to_ascii_lowercase()).collect::<Vec<_>>())
        != Some(vec![
            "username".into(),
            "name".into(),
            "team".into(),
            "role".into(),
        ])
    {
        bail!("line 1: the header is `username,name,team,role`");
    }
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut roster = Vec::new();
    for (i, text) in lines {
        let number = i + 1;
        if text.trim().is_empty() {
            continue;
        }
        let line = (|| {
            let c = cells(text)?;
            let [username, name, team, role] = <[String; 4]>::try_from(c)
                .map_err(|c| anyhow::anyhow!("{} cells, not 4", c.len()))?;
            let role = Role::parse(&role.to_ascii_lowercase())
                .with_context(|| format!("role {role:?}: one of student, ta, instructor"))?;
            let line = Line {
                username,
                name,
                team: Some(team).filter(|t| !t.is_empty()),
                role,
            };
            check_line(&line)?;
            Ok::<_, anyhow::Error>(line)
        })()
        .with_context(|| format!("line {number}"))?;
        if let Some(first) = seen.insert(line.username.to_lowercase(), number) {
            bail!("line {number}: {} is on line {first} too", line.username);
        }
        roster.push(line);
    }
    Ok(roster)
}

pub(super) async fn import(
    admin: &Admin<'_>,
    code: &str,
    file: &Path,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let roster = parse(&text).with_context(|| format!("{}: nothing stored", file.display()))?;
    let course = admin.course(code).await?;
    let enrolled: HashMap<String, ()> = admin
        .store
        .roster(&course.id)
        .await?
        .into_iter()
        .map(|e| (e.person.username.to_lowercase(), ()))
        .collect();
    for (i, line) in roster.iter().enumerate() {
        if enrolled.contains_key(&line.username.to_lowercase()) {
            bail!(
                "{}: line {}: {} is already enrolled in {}: nothing stored",
                file.display(),
                i + 2,
                line.username,
                course.code
            );
        }
    }
    let links: Vec<Secret> = roster.iter().map(|_| Secret::generate()).collect();
    let hashes: Vec<String> = links.iter().map(Secret::sha256_hex).collect();
    let members: Vec<NewMember<'_>> = roster
        .iter()
        .zip(&hashes)
        .map(|(l, h)| l.member(h))
        .collect();
    let added = admin
        .store
        .add_members(&course.id, &members)
        .await
        .with_context(|| format!("{}: nothing stored", file.display()))?;
    let mut csv = String::from("username,name,team,link\n");
    for ((line, link), (person, stored)) in roster.iter().zip(&links).zip(&added) {
        let link = if *stored {
            admin.link(link)
        } else {
            String::new()
        };
        let cells = [
            &person.username,
            &line.name,
            line.team.as_deref().unwrap_or(""),
            &link,
        ];
        csv.push_str(
            &cells
                .iter()
                .map(|c| csv_text_cell(c))
                .collect::<Vec<_>>()
                .join(","),
        );
        csv.push('\n');
    }
    let detail = format!("{} people", added.len());
    admin
        .audit(Some(&course), "person_added", Some("roster"), Some(&detail))
        .await?;
    match out {
        Some(path) => {
            std::fs::write(path, csv).with_context(|| format!("writing {}", path.display()))?
        }
        None => print!("{csv}"),
    }
    eprintln!(
        "quartercar: {detail} enrolled in {}; each link is shown once",
        course.code
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_roster_parses_or_names_its_first_bad_line() {
        let roster = parse("username,name,team,role\nana,\"Ana, P.\",A,student\nbo,Bo,,TA\n")
            .expect("valid");
        assert_eq!(roster.len(), 2);
        assert_eq!(roster[0].name, "Ana, P.");
        assert_eq!(roster[1].role, Role::Ta);
        assert_eq!(roster[1].team, None);
        let bad = |text: &str| format!("{:#}", parse(text).expect_err("refused"));
        assert!(bad("user,name\n").contains("line 1"));
        assert!(
            bad("username,name,team,role\nana,Ana,A,student\nbo,Bo,A,boss\n").contains("line 3")
        );
        assert!(
            bad("username,name,team,role\nana,Ana,A,student\nANA,Ana,B,student\n")
                .contains("line 3: ANA is on line 2 too")
        );
        assert!(bad("username,name,team,role\nana,Ana,A\n").contains("line 2"));
        assert!(bad("username,name,team,role\nx y,Ana,A,student\n").contains("line 2"));
        assert!(bad("username,name,team,role\nta1,T,A,ta\n").contains("no team"));
    }
}
