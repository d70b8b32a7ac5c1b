//! A course as its staff see it: the course itself, its roster, its release date, its
//! team bench tokens and its audit log. Each use case asks the access policy first: a
//! course the caller is not in is `not_found`; TAs read the roster; the rest is the
//! instructors' (and site admins').

use super::{Actor, Service, ServiceError};
use crate::access::Scopes;
use crate::access::roster::{RosterError, RosterLine, parse_roster};
use crate::auth::{ApiToken, Secret};
use crate::store::{
    AuditEntry, Course, CourseId, NewAudit, NewMember, NewToken, Person, RosterEntry, StoreError,
    TokenId, TokenInfo, TokenOwner,
};

use super::accounts::{CreatedToken, PASSWORD_LINK_LIFETIME};

/// One person of an imported roster: the line, the stored person, and the secret of their
/// set-password link (shown once) unless they already had a password.
pub struct Imported {
    pub line: RosterLine,
    pub person: Person,
    pub link: Option<Secret>,
}

impl Service {
    /// Appends to the audit log of `course` (a failure to write it is logged).
    pub(super) async fn course_audit_entry(
        &self,
        actor: &Actor,
        course: &CourseId,
        action: &str,
        target: Option<&str>,
        detail: Option<&str>,
    ) {
        let label = actor.audit_label();
        let entry = NewAudit {
            actor: &label,
            course: Some(course),
            action,
            target,
            detail,
        };
        if let Err(e) = self.store.append_audit(&entry).await {
            tracing::error!(error = %e, action, "cannot write the audit log");
        }
    }

    /// A course the caller is in (or any, for a site admin).
    ///
    /// # Errors
    /// `not_found` for a course the caller is not in; storage errors.
    pub async fn course(&self, actor: &Actor, id: &CourseId) -> Result<Course, ServiceError> {
        if !actor.is_unlimited() && actor.membership(id).is_none() {
            return Err(ServiceError::NotFound {
                what: "course",
                id: None,
            });
        }
        self.store
            .get_course(id)
            .await
            .map_err(ServiceError::not_found("course"))
    }

    /// The people of a course with their roles and teams (staff).
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` for students.
    pub async fn roster(
        &self,
        actor: &Actor,
        id: &CourseId,
    ) -> Result<Vec<RosterEntry>, ServiceError> {
        actor
            .read_roster(id)
            .map_err(ServiceError::denied("course"))?;
        Ok(self.store.roster(id).await?)
    }

    /// Whether `actor` may manage the course (instructors), before a request's body is read.
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` below instructor.
    pub fn may_administer(&self, actor: &Actor, id: &CourseId) -> Result<(), ServiceError> {
        actor.administer(id).map_err(ServiceError::denied("course"))
    }

    /// Enrolls a roster (`username,name,team,role` CSV) in the course in one transaction,
    /// creating the people and teams it names, each new person with a set-password link
    /// (instructors). Nothing is stored unless every line is valid and new to the course.
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` below instructor; the roster's first
    /// line at fault, including a person already enrolled.
    pub async fn import_roster(
        &self,
        actor: &Actor,
        id: &CourseId,
        text: &str,
    ) -> Result<Vec<Imported>, ServiceError> {
        self.may_administer(actor, id)?;
        let roster = parse_roster(text)?;
        let enrolled: std::collections::HashSet<String> = self
            .store
            .roster(id)
            .await?
            .into_iter()
            .map(|e| e.person.username.to_lowercase())
            .collect();
        let line_of = |username: &str| {
            roster
                .iter()
                .find(|(_, l)| l.username.eq_ignore_ascii_case(username))
                .map_or(1, |(n, _)| *n)
        };
        if let Some((line, person)) = roster
            .iter()
            .find(|(_, l)| enrolled.contains(&l.username.to_lowercase()))
        {
            return Err(RosterError {
                line: *line,
                message: format!("{} is already enrolled in this course", person.username),
            }
            .into());
        }
        let links: Vec<Secret> = roster.iter().map(|_| Secret::generate()).collect();
        let hashes: Vec<String> = links.iter().map(Secret::sha256_hex).collect();
        let members: Vec<NewMember<'_>> = roster
            .iter()
            .zip(&hashes)
            .map(|((_, l), h)| NewMember::of_roster(l, h, PASSWORD_LINK_LIFETIME))
            .collect();
        let added = self
            .store
            .add_members(id, &members)
            .await
            .map_err(|e| match e {
                StoreError::Conflict(what) => {
                    let username = what.strip_prefix("enrollment of ").unwrap_or(&what);
                    ServiceError::from(RosterError {
                        line: line_of(username),
                        message: format!("{username} is already enrolled in this course"),
                    })
                }
                other => other.into(),
            })?;
        let detail = format!("{} people from a roster", added.len());
        self.course_audit_entry(actor, id, "person_added", Some("roster"), Some(&detail))
            .await;
        Ok(roster
            .into_iter()
            .zip(links)
            .zip(added)
            .map(|(((_, line), link), (person, stored))| Imported {
                line,
                person,
                link: stored.then_some(link),
            })
            .collect())
    }

    /// Sets when the course's results are released to every student (`None`: never),
    /// and whether team names show after release (instructors).
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` below instructor; `bad_parameter` for
    /// a time that is not RFC 3339.
    pub async fn set_release(
        &self,
        actor: &Actor,
        id: &CourseId,
        release_at: Option<&str>,
        show_team_names: bool,
    ) -> Result<Course, ServiceError> {
        actor
            .administer(id)
            .map_err(ServiceError::denied("course"))?;
        let course = self
            .store
            .set_release(id, release_at, show_team_names)
            .await
            .map_err(|e| match e {
                StoreError::Invalid(detail) => {
                    ServiceError::parameter("results_release_at", detail)
                }
                StoreError::NotFound => ServiceError::NotFound {
                    what: "course",
                    id: None,
                },
                other => other.into(),
            })?;
        let detail = format!(
            "release at {}, team names {}",
            course.results_release_at.as_deref().unwrap_or("never"),
            if show_team_names { "shown" } else { "hidden" }
        );
        self.course_audit_entry(actor, id, "release_changed", None, Some(&detail))
            .await;
        Ok(course)
    }

    /// The course's audit log, newest first (instructors).
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` below instructor.
    pub async fn audit_log(
        &self,
        actor: &Actor,
        id: &CourseId,
        before_seq: Option<i64>,
        limit: i64,
    ) -> Result<Vec<AuditEntry>, ServiceError> {
        actor
            .administer(id)
            .map_err(ServiceError::denied("course"))?;
        Ok(self.store.course_audit(id, before_seq, limit).await?)
    }

    /// Every token of the course, people's and teams' (instructors).
    ///
    /// # Errors
    /// `not_found` outside the course; `forbidden` below instructor.
    pub async fn course_tokens(
        &self,
        actor: &Actor,
        id: &CourseId,
    ) -> Result<Vec<TokenInfo>, ServiceError> {
        actor
            .administer(id)
            .map_err(ServiceError::denied("course"))?;
        Ok(self.store.list_tokens(Some(id)).await?)
    }

    /// A bench token for one team of the course (instructors): it reads and writes that
    /// team's runs, and expires with the term.
    ///
    /// # Errors
    /// `not_found` outside the course or for a team of another course; `forbidden` below
    /// instructor.
    pub async fn create_bench_token(
        &self,
        actor: &Actor,
        id: &CourseId,
        team_name: &str,
        name: &str,
    ) -> Result<CreatedToken, ServiceError> {
        actor
            .administer(id)
            .map_err(ServiceError::denied("course"))?;
        let team = self
            .store
            .team_by_name(id, team_name)
            .await
            .map_err(|e| match e {
                StoreError::NotFound => ServiceError::parameter(
                    "team",
                    format!("the course has no team named {team_name:?}"),
                ),
                other => other.into(),
            })?;
        let token = ApiToken::generate();
        let hash = token.sha256_hex();
        let creator = match actor {
            Actor::Person(p) => Some(&p.id),
            _ => None,
        };
        let info = self
            .store
            .create_token(&NewToken {
                name,
                lookup: token.lookup(),
                hash: &hash,
                owner: TokenOwner::Team(team.id.clone()),
                course: Some(id),
                scopes: Scopes::RUNS,
                expires_at: None,
                created_by: creator,
            })
            .await?;
        self.course_audit_entry(
            actor,
            id,
            "token_created",
            Some(info.id.as_str()),
            Some(&format!("bench token for team {}", team.name)),
        )
        .await;
        Ok(CreatedToken { token, info })
    }

    /// Revokes any token of the course (instructors).
    ///
    /// # Errors
    /// `not_found` for a token of another course; `forbidden` below instructor.
    pub async fn revoke_course_token(
        &self,
        actor: &Actor,
        id: &CourseId,
        token: &TokenId,
    ) -> Result<TokenInfo, ServiceError> {
        let tokens = self.course_tokens(actor, id).await?;
        if !tokens.iter().any(|t| &t.id == token) {
            return Err(ServiceError::NotFound {
                what: "token",
                id: None,
            });
        }
        let info = self.store.revoke_token(token).await?;
        self.tokens.forget(&info.id);
        self.course_audit_entry(actor, id, "token_revoked", Some(token.as_str()), None)
            .await;
        Ok(info)
    }
}
