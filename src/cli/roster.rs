//! `quartercar admin import-roster`: a CSV roster (`username,name,team,role`, read by
//! [`crate::access::roster`]) checked line by line before anything is stored, then
//! enrolled in one transaction, with the set-password links written as CSV
//! (`username,name,team,link`).

use super::admin::{Admin, LINK_LIFETIME};
use crate::access::roster::{links_csv, parse_roster};
use crate::auth::Secret;
use crate::store::NewMember;
use anyhow::{Context, bail};
use std::collections::HashSet;
use std::path::Path;

pub(super) async fn import(
    admin: &Admin<'_>,
    code: &str,
    file: &Path,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let text =
        std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let roster =
        parse_roster(&text).with_context(|| format!("{}: nothing stored", file.display()))?;
    let course = admin.course(code).await?;
    let enrolled: HashSet<String> = admin
        .store
        .roster(&course.id)
        .await?
        .into_iter()
        .map(|e| e.person.username.to_lowercase())
        .collect();
    if let Some((number, line)) = roster
        .iter()
        .find(|(_, l)| enrolled.contains(&l.username.to_lowercase()))
    {
        bail!(
            "{}: line {number}: {} is already enrolled in {}: nothing stored",
            file.display(),
            line.username,
            course.code
        );
    }
    let links: Vec<Secret> = roster.iter().map(|_| Secret::generate()).collect();
    let hashes: Vec<String> = links.iter().map(Secret::sha256_hex).collect();
    let members: Vec<NewMember<'_>> = roster
        .iter()
        .zip(&hashes)
        .map(|((_, l), h)| NewMember::of_roster(l, h, LINK_LIFETIME))
        .collect();
    let added = admin
        .store
        .add_members(&course.id, &members)
        .await
        .with_context(|| format!("{}: nothing stored", file.display()))?;
    let shown: Vec<String> = links
        .iter()
        .zip(&added)
        .map(|(link, (_, stored))| {
            if *stored {
                admin.link(link)
            } else {
                String::new()
            }
        })
        .collect();
    let csv = links_csv(
        roster
            .iter()
            .zip(&added)
            .zip(&shown)
            .map(|(((_, line), (person, _)), link)| {
                [
                    person.username.as_str(),
                    line.name.as_str(),
                    line.team.as_deref().unwrap_or(""),
                    link.as_str(),
                ]
            }),
        crate::export::CsvFormat::default(),
    );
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
