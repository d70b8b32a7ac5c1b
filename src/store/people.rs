//! People (accounts), their enrollments in courses, rosters and memberships.

use super::StoreError;
use super::ids::{CourseId, PersonId, TeamId};
use crate::access::Role;
use std::time::Duration;

/// A stored person. The password hash is never part of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Person {
    pub id: PersonId,
    pub username: String,
    pub display_name: String,
    pub site_admin: bool,
    /// Whether a password was set (through a set-password link).
    pub has_password: bool,
    pub created_at: String,
}

/// One line of a course's roster.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosterEntry {
    pub person: Person,
    pub role: Role,
    /// A student's team, `(id, name)`.
    pub team: Option<(TeamId, String)>,
    pub enrolled_at: String,
}

/// One course a person is enrolled in.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Membership {
    pub course: CourseId,
    pub course_code: String,
    pub role: Role,
    pub team: Option<TeamId>,
    /// Whether the course's release instant has passed (as of the query).
    pub released: bool,
    pub show_team_names: bool,
}

/// Everything a person may act as: what the request's actor is made from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Memberships {
    pub person: PersonId,
    pub username: String,
    pub display_name: String,
    pub site_admin: bool,
    pub courses: Vec<Membership>,
}

/// A person to enroll in a course (created when the username is new), with the hash of
/// a set-password link for them.
#[derive(Debug, Clone)]
pub struct NewMember<'a> {
    pub username: &'a str,
    pub display_name: &'a str,
    pub role: Role,
    /// A student's team, created when the course has none of that name.
    pub team: Option<&'a str>,
    /// The SHA-256 hex of a set-password link, stored when the person has no password.
    pub link_hash: &'a str,
    pub link_lifetime: Duration,
}

impl<'a> NewMember<'a> {
    /// The member a roster line names, with the hash of its set-password link.
    #[must_use]
    pub fn of_roster(
        line: &'a crate::access::roster::RosterLine,
        link_hash: &'a str,
        link_lifetime: Duration,
    ) -> Self {
        Self {
            username: &line.username,
            display_name: &line.name,
            role: line.role,
            team: line.team.as_deref(),
            link_hash,
            link_lifetime,
        }
    }
}

pub(super) struct RosterRow {
    pub(super) person: Person,
    pub(super) role: Role,
    pub(super) team_id: Option<TeamId>,
    pub(super) team_name: Option<String>,
    pub(super) enrolled_at: String,
}

pub(super) struct MembershipRow {
    pub(super) course: CourseId,
    pub(super) course_code: String,
    pub(super) role: Role,
    pub(super) team: Option<TeamId>,
    pub(super) released: bool,
    pub(super) show_team_names: bool,
}

/// Refuses a team for staff: a team is a student's.
pub(super) fn check_team(role: Role, team: Option<&str>) -> Result<(), StoreError> {
    if role.is_staff() && team.is_some() {
        return Err(StoreError::Invalid(format!(
            "a {} belongs to no team",
            role.name()
        )));
    }
    Ok(())
}
